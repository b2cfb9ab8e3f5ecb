#pragma once
// A real transient OpenFOAM result made by the test itself: a 3D lid-driven cavity of
// 10 x 10 x 10 cells (0.1 m cube, lid moving at 1 m/s in x), meshed by Debian's blockMesh
// and run by icoFoam, writing a time every 0.01 s (binary fields, time 0 ASCII uniform).
// Also OpenFOAM's own cell centres (postProcess -func writeCellCentres) for references, and
// decomposePar. Each tool runs as a child with WM_PROJECT_DIR/FOAM_ETC set; a failure
// returns its output.
#include <filesystem>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace cfdtiles::build::testing {

// blockMesh, icoFoam, postProcess and decomposePar are installed (Debian's openfoam).
bool have_openfoam();

// Writes the case (if `dir` does not hold it yet) and runs icoFoam from its latest time to
// `end_time`, writing in `write_format` ("binary" or "ascii": mesh and fields). Empty on
// success, else the failing tool's output.
std::string run_cavity(const std::filesystem::path& dir, const std::string& end_time,
                       const std::string& write_format = "binary");

// decomposePar -time '0:' into `n` processor folders (split along x). Empty on success.
std::string decompose_cavity(const std::filesystem::path& dir, int n);

// decomposePar -time '0:' (method hierarchical, n (2 2 1) for 4, else (n 1 1)) of this case or
// any other: into processors<n>/ with -fileHandler collated (with `io_ranks`, e.g. "(0 2)",
// into the processors<n>_<first>-<last>/ folders of those I/O ranks), else into
// processor0..n-1/. Empty on success.
std::string decompose_hierarchical(const std::filesystem::path& dir, int n, bool collated,
                                   const std::string& io_ranks = "");

// OpenFOAM's cell centres of the case's mesh, in cell order, computed by postProcess
// -func writeCellCentres in a copy of the mesh under `work`. Empty vector + `error` on failure.
std::vector<glm::dvec3> openfoam_centres(const std::filesystem::path& dir, const std::filesystem::path& work,
                                         std::string& error);

}  // namespace cfdtiles::build::testing
