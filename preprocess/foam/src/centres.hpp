#pragma once
// Cell centres of one piece, with bounded memory.
//
// General stream (any face order). Face pass: the faces, owner and neighbour files are
// streamed together in chunks; each face's centre and area vector (OpenFOAM's formula,
// geometry.hpp) is computed from the point store and emitted as one record per adjacent cell
// into the bucket of that cell's range. Finalise: the buckets are taken one cell range at a
// time, in cell order: the records give cEst (the mean of the face centres) and then the
// pyramid-weighted centre of every cell.
//
// Memory bound: points (24 B each; spilled to an mmapped temp file beyond budget/4) + one
// chunk of each input file (1 MiB scanner buffers) + the records of one cell range (56 B per
// face side; ranges are sized so that they fit in half the budget, with a 1.5x margin for
// uneven faces per cell) + bucket write buffers (half the budget in all). A mesh whose records
// fit in one range keeps them in memory; larger ones spill every range to a temp file.
// CentreMethod::vertex_average follows the same scheme with (cell, point label) records.
#include <filesystem>
#include <memory>

#include "cfdtiles/foam/case.hpp"
#include "point_store.hpp"

namespace cfdtiles::foam {

// The points of the piece for a centre stream, checked against the mesh's point count.
std::unique_ptr<PointStore> open_points(const std::filesystem::path& mesh_dir, const MeshInfo& mesh,
                                        const ReadOptions& opt);

// Thrown by the ordered stream when the internal faces are not in upper-triangular order (not
// an error: make_centre_stream's stream then restarts with the general one).
struct OrderViolation {};

class SharedFaces;


// centres_ordered.cpp: for binary faceCompactList meshes in OpenFOAM's face order; one pass,
// nothing spilled for a banded mesh. Hands its faces on to `share` (if given) once that is
// enabled.
std::unique_ptr<CentreStream> make_ordered_centre_stream(const std::filesystem::path& mesh_dir, const MeshInfo& mesh,
                                                         const ReadOptions& opt, SharedFaces* share = nullptr);

// The ordered stream where the faces file allows it, falling back to the general stream
// (centres.cpp) if the mesh turns out not to be ordered. `share` is attached to the ordered
// stream only (shared_faces.hpp: available() says whether it was); once it is enabled, a mesh
// out of order is an error instead of a fallback (its consumer relies on the order).
std::unique_ptr<CentreStream> make_centre_stream(const std::filesystem::path& mesh_dir, const MeshInfo& mesh,
                                                 const ReadOptions& opt, SharedFaces* share = nullptr);

}  // namespace cfdtiles::foam
