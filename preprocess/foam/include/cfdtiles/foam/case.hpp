#pragma once
// The public face of the streaming OpenFOAM reader (library cfdtiles_foam).
//
// This is the contract the LoD builder, the accuracy tool, `inspect` and the tests use.
// Nothing here needs the whole case in memory: lists are read in chunks and handed out
// through pull-style streams; only per-patch metadata and per-piece sizes are kept.
//
// A case is a set of *pieces*: the reconstructed case is one piece; a decomposed case
// (processor0/, processor1/, ...) is one piece per processor folder, each with its own
// local cell numbering. A collated case (processors<N>/, written with `-fileHandler collated`)
// is one piece per processor too: its root is <case>/processors<N>/processor<k>, a folder that
// is not on disk, whose files are processor k's blocks of the container files in
// processors<N>/ (on_disk() gives the real path). Every stream below is per piece and yields cells in the piece's
// cell order, so a centre stream and field streams of the same piece can be zipped.
//
// Errors: every problem in the data throws FoamError, whose message names the file, the
// line or byte offset, and what was expected.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <glm/vec3.hpp>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cfdtiles::foam {

struct FoamError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Bounds {
  glm::dvec3 min{0.0};
  glm::dvec3 max{0.0};
  bool empty() const { return !(min.x <= max.x && min.y <= max.y && min.z <= max.z); }
};

struct Patch {
  std::string name;
  std::string type;  // "wall", "patch", "symmetryPlane", "empty", "processor", ...
  int64_t start_face = 0;
  int64_t n_faces = 0;
  std::vector<std::string> groups;  // inGroups (a constraint type, e.g. "processor", is its own group)
  int my_processor = -1;            // processor patches: myProcNo and neighbProcNo
  int neighbour_processor = -1;
};

struct MeshInfo {
  int64_t n_points = 0;
  int64_t n_faces = 0;
  int64_t n_internal_faces = 0;
  int64_t n_cells = 0;
  std::vector<Patch> patches;
  std::string format;  // "ascii" or "binary" (of the faces file)
  int label_bits = 32;
  int scalar_bits = 64;
};

// A field file of a time folder: any OpenFOAM field class, cell values (vol*Field) or not
// (point*Field, surface*Field).
struct FieldInfo {
  std::string name;
  std::string cls;                 // as written: volScalarField, volSymmTensorField, pointVectorField, ...
  int components = 1;              // of its value type: scalar 1, vector 3, symmTensor 6, tensor 9, sphericalTensor 1
  std::vector<double> dimensions;  // 7 SI exponents [kg m s K mol A cd] (may be fractional)
  bool uniform = false;            // internalField uniform ...
  std::filesystem::path file;      // the file it came from (maybe .gz)
  // Why its cell values cannot be read, or empty: not a cell field ("values on the mesh
  // points"), or an internalField only OpenFOAM can evaluate (#codeStream, #calc).
  std::string unreadable;
  bool readable() const { return unreadable.empty(); }
};

enum class CentreMethod {
  openfoam,        // face centres/areas by triangle fan, pyramid-volume weighting (default)
  vertex_average,  // the thesis' method: mean of the cell's unique points
};

// Cell centres of one piece, in cell order. next() fills `out` with the next chunk
// (at most max_cells) and returns false at the end. first_cell() is the index of out[0].
class CentreStream {
 public:
  virtual ~CentreStream() = default;
  virtual bool next(std::vector<glm::dvec3>& out, size_t max_cells) = 0;
  virtual int64_t first_cell() const = 0;
  // The volumes of the last chunk's cells, as OpenFOAM computes them (the pyramids of the
  // centre computation; mesh.V()). Empty for CentreMethod::vertex_average.
  virtual const std::vector<double>& volumes() const = 0;
};

// Values of one field of one piece, in cell order, components interleaved per cell
// (out.size() == cells * components). Same chunking contract as CentreStream.
class FieldStream {
 public:
  virtual ~FieldStream() = default;
  virtual bool next(std::vector<double>& out, size_t max_cells) = 0;
  virtual int64_t first_cell() const = 0;
  virtual const FieldInfo& info() const = 0;
};

// Faces of the patches selected, as polygons of point coordinates (for the GLB writer).
// next() returns false at the end; `points` holds the current face's vertices in order.
class PatchFaceStream {
 public:
  virtual ~PatchFaceStream() = default;
  virtual bool next(std::vector<glm::dvec3>& points, size_t& patch_index) = 0;
};

// Memory bound of centres() (the only step that needs more than a chunk): the points of the
// piece (24 B each, in memory up to budget/4, beyond that in an mmapped temp file of which at
// most ~budget/8 stays resident), one 1 MiB read buffer per open file, and per-face records
// (56 B: face centre, area vector, the two cells) grouped by cell range. Two streams:
// - ordered (binary faceCompactList in OpenFOAM's upper-triangular face order, i.e. every mesh
//   OpenFOAM writes): boundary faces first, then the internal faces in one pass; a cell range
//   is finished as soon as the owners have passed it, so only the records of the ranges the
//   current faces reach are held (a banded mesh spills nothing; boundary records beyond
//   budget/16 and open-range records beyond budget/2 spill, farthest range first);
// - general (ascii, faceList, or a mesh that breaks the order, detected while reading): all
//   records are binned by cell range first; when they fit 90% of the budget they stay in
//   memory, otherwise ranges are sized to 80% of the budget and spill to anonymous temp files
//   in temp_dir (disk ~56 B per face), read back one range at a time.
// Both give OpenFOAM's centres (to rounding order). Fields and patch faces stream in chunks.
struct ReadOptions {
  // Memory the reader may use for its own buffers (cell-centre computation spills to temp
  // files beyond it). Default 256 MiB.
  uint64_t memory_budget = 256ull << 20;
  std::filesystem::path temp_dir;  // empty: std::filesystem::temp_directory_path()
  CentreMethod centres = CentreMethod::openfoam;
  // Threads that compute face geometry (0: one per core). The output does not depend on it.
  unsigned threads = 0;
};

class Piece {
 public:
  virtual ~Piece() = default;
  // The case dir, a processorN dir, or <case>/processors<N>/processor<k> (collated: not on disk).
  virtual const std::filesystem::path& root() const = 0;
  virtual const MeshInfo& mesh() const = 0;               // sizes + patches (cheap: headers + boundary)
  virtual Bounds point_bounds() const = 0;                // streams the points once
  virtual std::vector<FieldInfo> fields(const std::string& time) const = 0;
  virtual std::unique_ptr<CentreStream> centres(const ReadOptions& opt = {}) const = 0;
  virtual std::unique_ptr<FieldStream> field(const std::string& time, const std::string& name) const = 0;
  // patch_indices index mesh().patches.
  virtual std::unique_ptr<PatchFaceStream> patch_faces(const std::vector<size_t>& patch_indices) const = 0;
};

class Case {
 public:
  // Opens a case directory: detects the layout (reconstructed, processorN/ folders, or the
  // collated processors<N>/ or processors<N>_<first>-<last>/ folders; processorN/ wins when a
  // case has both), lists time directories.
  static Case open(const std::filesystem::path& dir);

  const std::filesystem::path& dir() const { return dir_; }
  bool decomposed() const { return decomposed_; }
  // The pieces are processors of a collated case (decomposed() is true as well).
  bool collated() const { return collated_; }
  // Time directory names sorted numerically ("0", "1e-05", "0.005", "400"); includes "0".
  const std::vector<std::string>& times() const { return times_; }
  // The time to read: `wanted` if given (must exist, else FoamError listing the times),
  // otherwise the latest time that has fields.
  std::string resolve_time(const std::optional<std::string>& wanted) const;
  // The times a selection names, in numeric order, each once:
  //   "all"        every time that has fields
  //   "latest"     resolve_time(nullopt)
  //   "T1,T2,..."  these times (each must exist, matched as resolve_time does)
  //   "FROM:TO"    the times with fields whose value lies in [FROM, TO]; either end may be
  //                left out ("0.5:", ":2")
  // A name that does not exist, a malformed range or a selection that matches nothing is a
  // FoamError naming the case's times.
  std::vector<std::string> select_times(const std::string& selection) const;
  // The first polyMesh folder inside a time folder of any piece, among the times up to
  // `last` (numerically): the sign of a moving or changing mesh. nullopt for a static mesh.
  std::optional<std::filesystem::path> time_mesh(const std::string& last) const;
  // Time names for messages: all of them, or the first and last few of a long list.
  static std::string list_text(const std::vector<std::string>& times);

  size_t piece_count() const { return pieces_.size(); }
  const Piece& piece(size_t i) const { return *pieces_.at(i); }

  // Totals over all pieces (sum of cells etc.; patches merged by name).
  MeshInfo mesh_totals() const;
  // The mesh the pieces make together: cells summed; a face between two pieces (a processor
  // patch face on each side) and a point in several pieces counted once; the processor patches
  // left out of `mesh.patches` and summed up here. The same as mesh_totals() for one piece.
  struct WholeMesh {
    MeshInfo mesh;
    int64_t processor_patches = 0;  // patches of type processor, over all pieces
    int64_t shared_faces = 0;       // faces between two pieces (each once)
    // How shared points were found: "pointProcAddressing" (every piece has it: exact) or
    // "processor patches" (points of the faces between pieces, matched by their coordinates).
    std::string shared_points_from;
  };
  WholeMesh whole_mesh() const;
  Bounds point_bounds() const;
  // Field list of a time (from the first piece; all pieces must agree).
  std::vector<FieldInfo> fields(const std::string& time) const;

 private:
  std::filesystem::path dir_;
  bool decomposed_ = false;
  bool collated_ = false;
  std::vector<std::string> times_;
  std::vector<std::shared_ptr<Piece>> pieces_;
};

// The real folder or file behind a path of a piece: for a collated piece, the container in
// processors<N>/ that holds its blocks (<case>/processors4/processor2/0.5/U ->
// <case>/processors4/0.5/U); any other path as it is. For file-system checks on piece paths.
std::filesystem::path on_disk(const std::filesystem::path& p);
// The bytes a path of a piece takes on disk: a file's size or the sum of the sizes of a folder's
// files; for a collated piece, the sizes of its blocks. 0 for what is not there.
uint64_t stored_bytes(const std::filesystem::path& p);

// Human-readable unit string from SI exponents, e.g. [0 2 -2 0 0 0 0] -> "m^2 s^-2".
std::string units_from_dimensions(const std::vector<double>& dims);

// Non-fatal problems (e.g. a dictionary directive the reader skips) are reported here.
// The default handler prints "warning: ..." to stderr. Not thread-safe to change while reading.
using WarningHandler = std::function<void(const std::string&)>;
void set_warning_handler(WarningHandler handler);

}  // namespace cfdtiles::foam
