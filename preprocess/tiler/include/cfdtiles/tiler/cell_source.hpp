#pragma once
// What the LoD builder reads: cells (centre + values of the requested quantities), piece by
// piece, in chunks. The OpenFOAM adapter (foam_source.hpp) implements it over the streaming
// reader; tests implement it over cells held in memory. Nothing here holds a whole case.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <glm/vec3.hpp>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace cfdtiles::build {

struct QuantitySpec {
  std::string name;
  int components = 1;              // 1 (scalar) or 3 (vector)
  std::vector<double> dimensions;  // 7 SI exponents (may be empty when unknown)
  std::string units;
};

// One chunk of consecutive cells of a piece: centres[i] and, for each quantity q,
// values[q][i*components .. +components); weights[i] the cell's volume when the source gives
// them (CellSource::weights()). A values-only chunk (CellSource::open_values) has no centres
// (nor weights); its size is then that of the values.
struct CellChunk {
  std::vector<glm::dvec3> centres;
  std::vector<std::vector<double>> values;
  std::vector<double> weights;
  size_t size() const { return centres.size(); }
};

class PieceReader {
 public:
  virtual ~PieceReader() = default;
  // Fills `chunk` with the next cells (at most max_cells); false at the end of the piece.
  virtual bool next(CellChunk& chunk, size_t max_cells) = 0;
};

// Which of a source's pieces a build opens (their indices); nullopt: every piece.
using PieceSelection = std::optional<std::vector<size_t>>;

// What CellSource::prepare_time passed over: that many of the source's pieces, of that many cells.
struct PreparedWork {
  int64_t pieces = 0, cells = 0;
};

// A source may hold several times of the same cells (a transient result): the first time is
// read with the centres, the others as values only, in the same cell order, so the builder
// locates each cell once.
class CellSource {
 public:
  virtual ~CellSource() = default;
  virtual const std::vector<QuantitySpec>& quantities() const = 0;
  virtual int64_t cell_count() const = 0;  // all pieces together (for progress)
  virtual size_t piece_count() const = 0;
  virtual size_t time_count() const { return 1; }
  // Whether open_piece() chunks carry the cells' volumes (CellChunk::weights).
  virtual bool weights() const { return false; }
  // Whether its readers compute while they read (derived quantities on the mesh): they then get
  // a larger share of the memory budget (memory_plan.hpp).
  virtual bool computes() const { return false; }
  // Work a time needs before its cells are read (derived quantities: passes over the mesh),
  // done here for the pieces `pieces` (the only ones then opened); called by the build once per
  // time, before open_piece()/open_values() of that time. `memory` and `threads` are the
  // build's; progress(done, total) reports it.
  virtual PreparedWork prepare_time(size_t /*time*/, uint64_t /*memory*/, unsigned /*threads*/,
                                    const std::filesystem::path& /*scratch*/,
                                    const std::function<void(int64_t, int64_t)>& /*progress*/,
                                    const PieceSelection& /*pieces*/) const {
    return {};
  }
  // Centres and values of the first time. Safe to call from several threads for different
  // pieces. reader_memory: what the reader may spend on its own buffers, reader_threads: the
  // threads it may use for one piece (both from the build's memory plan; the output must not
  // depend on them).
  virtual std::unique_ptr<PieceReader> open_piece(size_t piece, uint64_t reader_memory,
                                                  unsigned reader_threads) const = 0;
  // Values of time `time` (1 <= time < time_count()): chunks with `centres` empty, cells in
  // the order open_piece() gives them; a field with more or fewer values than the piece has
  // cells is an error.
  virtual std::unique_ptr<PieceReader> open_values(size_t piece, size_t time, uint64_t reader_memory,
                                                   unsigned reader_threads) const;
};

// Wall faces for geometry.glb: polygons (point coordinates in order) tagged by patch.
class GeometrySource {
 public:
  virtual ~GeometrySource() = default;
  virtual const std::vector<std::string>& patch_names() const = 0;
  // Calls `face(patch_index, points)` for every face; patch_index indexes patch_names().
  virtual void for_each_face(const std::function<void(size_t, std::span<const glm::dvec3>)>& face) const = 0;
};

}  // namespace cfdtiles::build
