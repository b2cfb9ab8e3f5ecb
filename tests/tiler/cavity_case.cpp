#include "cavity_case.hpp"

#include <cstdlib>
#include <fstream>

#include "cfdtiles/foam/case.hpp"
#include "run_program.hpp"

namespace cfdtiles::build::testing {
namespace fs = std::filesystem;
namespace {

const char* kTools[] = {"/usr/bin/blockMesh", "/usr/bin/icoFoam", "/usr/bin/postProcess", "/usr/bin/decomposePar"};

std::string header(const std::string& cls, const std::string& object) {
  return "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class " + cls + ";\n    object " + object +
         ";\n}\n";
}

void write(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

// Runs an OpenFOAM tool on the case; empty on success, else what it printed.
std::string tool(const std::string& name, const fs::path& dir, std::vector<std::string> args) {
  ::setenv("WM_PROJECT_DIR", "/usr/share/openfoam", 1);
  ::setenv("FOAM_ETC", "/usr/share/openfoam/etc", 1);
  args.insert(args.begin(), {"/usr/bin/" + name, "-case", dir.string()});
  const Outcome r = run(args, dir);
  if (r.status == 0) return {};
  return name + " failed (status " + std::to_string(r.status) + "):\n" + r.out + r.err;
}

void write_cavity(const fs::path& dir, const std::string& end_time, const std::string& write_format) {
  write(dir / "system" / "blockMeshDict", header("dictionary", "blockMeshDict") + R"(
scale 0.1;
vertices ((0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 1) (1 0 1) (1 1 1) (0 1 1));
blocks (hex (0 1 2 3 4 5 6 7) (10 10 10) simpleGrading (1 1 1));
edges ();
boundary
(
    movingWall { type wall; faces ((3 7 6 2)); }
    fixedWalls { type wall; faces ((0 4 7 3) (2 6 5 1) (1 5 4 0) (0 3 2 1) (4 5 6 7)); }
);
mergePatchPairs ();
)");
  write(dir / "system" / "controlDict", header("dictionary", "controlDict") + R"(
application icoFoam;
startFrom latestTime;
startTime 0;
stopAt endTime;
endTime )" + end_time + R"(;
deltaT 0.002;
writeControl timeStep;
writeInterval 5;
purgeWrite 0;
writeFormat )" + write_format + R"(;
writePrecision 12;
writeCompression off;
timeFormat general;
timePrecision 6;
runTimeModifiable false;
)");
  write(dir / "system" / "fvSchemes", header("dictionary", "fvSchemes") + R"(
ddtSchemes { default Euler; }
gradSchemes { default Gauss linear; }
divSchemes { default none; div(phi,U) Gauss linear; }
laplacianSchemes { default Gauss linear orthogonal; }
interpolationSchemes { default linear; }
snGradSchemes { default orthogonal; }
)");
  write(dir / "system" / "fvSolution", header("dictionary", "fvSolution") + R"(
solvers
{
    p { solver PCG; preconditioner DIC; tolerance 1e-06; relTol 0.05; }
    pFinal { $p; relTol 0; }
    U { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-05; relTol 0; }
}
PISO { nCorrectors 2; nNonOrthogonalCorrectors 0; pRefCell 0; pRefValue 0; }
)");
  write(dir / "system" / "decomposeParDict", header("dictionary", "decomposeParDict") + R"(
numberOfSubdomains 2;
method simple;
coeffs { n (2 1 1); }
)");
  write(dir / "constant" / "transportProperties", header("dictionary", "transportProperties") + "nu 0.01;\n");
  write(dir / "0" / "U", header("volVectorField", "U") + R"(
dimensions [0 1 -1 0 0 0 0];
internalField uniform (0 0 0);
boundaryField
{
    movingWall { type fixedValue; value uniform (1 0 0); }
    fixedWalls { type noSlip; }
}
)");
  write(dir / "0" / "p", header("volScalarField", "p") + R"(
dimensions [0 2 -2 0 0 0 0];
internalField uniform 0;
boundaryField
{
    movingWall { type zeroGradient; }
    fixedWalls { type zeroGradient; }
}
)");
}

}  // namespace

bool have_openfoam() {
  for (const char* t : kTools)
    if (::access(t, X_OK) != 0) return false;
  return true;
}

std::string run_cavity(const fs::path& dir, const std::string& end_time, const std::string& write_format) {
  const bool fresh = !fs::exists(dir / "constant" / "polyMesh");
  write_cavity(dir, end_time, write_format);  // rewrites controlDict with the new end time
  if (fresh)
    if (std::string e = tool("blockMesh", dir, {}); !e.empty()) return e;
  return tool("icoFoam", dir, {});
}

std::string decompose_cavity(const fs::path& dir, int n) {
  std::string text = header("dictionary", "decomposeParDict") + "numberOfSubdomains " + std::to_string(n) +
                     ";\nmethod simple;\ncoeffs { n (" + std::to_string(n) + " 1 1); }\n";
  write(dir / "system" / "decomposeParDict", text);
  return tool("decomposePar", dir, {"-force", "-time", "0:"});
}

std::string decompose_hierarchical(const fs::path& dir, int n, bool collated, const std::string& io_ranks) {
  const std::string split = n == 4 ? "2 2 1" : std::to_string(n) + " 1 1";
  write(dir / "system" / "decomposeParDict", header("dictionary", "decomposeParDict") + "numberOfSubdomains " +
                                                 std::to_string(n) + ";\nmethod hierarchical;\ncoeffs { n (" + split +
                                                 "); order xyz; }\n");
  std::vector<std::string> args{"-force", "-fileHandler", collated ? "collated" : "uncollated", "-time", "0:"};
  if (!io_ranks.empty()) args.insert(args.end(), {"-ioRanks", io_ranks});
  return tool("decomposePar", dir, args);
}

std::vector<glm::dvec3> openfoam_centres(const fs::path& dir, const fs::path& work, std::string& error) {
  const fs::path ref = work / "centres-case";
  fs::remove_all(ref);
  fs::create_directories(ref / "0");
  fs::copy(dir / "constant", ref / "constant", fs::copy_options::recursive);
  fs::copy(dir / "system", ref / "system", fs::copy_options::recursive);
  error = tool("postProcess", ref, {"-func", "writeCellCentres", "-time", "0"});
  if (!error.empty()) return {};
  try {
    const foam::Case c = foam::Case::open(ref);
    auto stream = c.piece(0).field("0", "C");
    std::vector<double> v, all;
    while (stream->next(v, 4096)) all.insert(all.end(), v.begin(), v.end());
    std::vector<glm::dvec3> out(all.size() / 3);
    for (size_t i = 0; i < out.size(); ++i) out[i] = {all[3 * i], all[3 * i + 1], all[3 * i + 2]};
    return out;
  } catch (const std::exception& e) {
    error = e.what();
    return {};
  }
}

}  // namespace cfdtiles::build::testing
