// Time directories (analytic p and U, uniform 0/) and the system/ dictionaries.
#include <cmath>
#include <limits>
#include <string>

#include "analytic.hpp"
#include "case_files.hpp"

namespace cfdtiles::synth {
namespace {

// Physical coordinate of a fine lattice position given twice (odd = halfway between two lattice points).
double coordinate(const Grid& g, int axis, int twice) {
  const std::vector<double>& f = g.fine[axis];
  return twice % 2 == 0 ? f[twice / 2] : 0.5 * (f[twice / 2] + f[twice / 2 + 1]);
}

std::array<double, 3> face_centre(const Grid& g, const Face& f) {
  return {coordinate(g, 0, f.centre2[0]), coordinate(g, 1, f.centre2[1]), coordinate(g, 2, f.centre2[2])};
}

// Opens a field file and writes everything up to the internal field's list.
void field_head(OutFile& out, const std::string& cls, const std::string& time, const std::string& name,
                const char* dims) {
  write_header(out, cls, time, name);
  out.put(std::string("dimensions      ") + dims + ";\n\n");
}

// boundaryField: zeroGradient on the physical patches; processor patches carry values, from value(face).
template <class Value>
void boundary_field(OutFile& out, const SubMesh& m, const char* list_type, Value&& value) {
  out.put("boundaryField\n{\n");
  for (const Patch& p : m.patches()) {
    out.put("    " + p.name + "\n    {\n");
    if (p.type == "processor") {
      out.put("        type            processor;\n        value           nonuniform List<");
      out.put(list_type);
      out.put("> \n");
      out.begin_list(static_cast<int64_t>(p.faces.size()));
      for (const Face& f : p.faces) value(f);
      out.end_list();
      out.put(";\n");
    } else {
      out.put("        type            zeroGradient;\n");
    }
    out.put("    }\n");
  }
  out.put("}\n");
}

template <class F>
void for_each_centre(const SubMesh& m, F&& f) {
  const Grid& g = m.grid();
  m.for_each_cell([&](const std::array<int, 3>& lo, const std::array<int, 3>& hi, const std::array<int, 3>& base) {
    f(0.5 * (g.fine[0][lo[0]] + g.fine[0][hi[0]]), 0.5 * (g.fine[1][lo[1]] + g.fine[1][hi[1]]),
      0.5 * (g.fine[2][lo[2]] + g.fine[2][hi[2]]), lo, base);
  });
}

}  // namespace

uint64_t write_pressure(const SubMesh& m, const fs::path& time_dir, const std::string& time, int k,
                        const FoamFormat& fmt, const std::unordered_set<int64_t>& nan_base) {
  const Grid& g = m.grid();
  OutFile out(time_dir / "p", fmt);
  field_head(out, "volScalarField", time, "p", "[0 2 -2 0 0 0 0]");
  out.put("internalField   nonuniform List<scalar> \n");
  out.begin_list(m.cells());
  for_each_centre(m, [&](double x, double y, double z, const std::array<int, 3>& lo, const std::array<int, 3>& b) {
    const bool first_child = lo[0] == 2 * b[0] && lo[1] == 2 * b[1] && lo[2] == 2 * b[2];
    if (!nan_base.empty() && first_child && nan_base.count(m.global_base_index(b[0], b[1], b[2]))) {
      out.scalar(std::numeric_limits<double>::quiet_NaN());
    } else {
      out.scalar(analytic::pressure(g.domain, x, y, z, k));
    }
  });
  out.end_list();
  out.put(";\n\n");
  boundary_field(out, m, "scalar", [&](const Face& f) {
    const auto c = face_centre(g, f);
    out.scalar(analytic::pressure(g.domain, c[0], c[1], c[2], k));
  });
  write_footer(out);
  return out.close();
}

uint64_t write_velocity(const SubMesh& m, const fs::path& time_dir, const std::string& time, int k,
                        const FoamFormat& fmt) {
  const Grid& g = m.grid();
  OutFile out(time_dir / "U", fmt);
  field_head(out, "volVectorField", time, "U", "[0 1 -1 0 0 0 0]");
  out.put("internalField   nonuniform List<vector> \n");
  out.begin_list(m.cells());
  for_each_centre(m, [&](double x, double y, double z, const std::array<int, 3>&, const std::array<int, 3>&) {
    const auto u = analytic::velocity(g.domain, x, y, z, k);
    out.vector(u[0], u[1], u[2]);
  });
  out.end_list();
  out.put(";\n\n");
  boundary_field(out, m, "vector", [&](const Face& f) {
    const auto c = face_centre(g, f);
    const auto u = analytic::velocity(g.domain, c[0], c[1], c[2], k);
    out.vector(u[0], u[1], u[2]);
  });
  write_footer(out);
  return out.close();
}

uint64_t write_uniform_fields(const SubMesh& m, const fs::path& zero_dir, const FoamFormat& fmt) {
  uint64_t bytes = 0;
  const struct {
    const char* name;
    const char* cls;
    const char* dims;
    const char* value;
  } fields[] = {{"p", "volScalarField", "[0 2 -2 0 0 0 0]", "0"},
                {"U", "volVectorField", "[0 1 -1 0 0 0 0]", "(0 0 0)"}};
  for (const auto& f : fields) {
    OutFile out(zero_dir / f.name, fmt);
    field_head(out, f.cls, "0", f.name, f.dims);
    out.put(std::string("internalField   uniform ") + f.value + ";\n\nboundaryField\n{\n");
    for (const Patch& p : m.patches()) {
      out.put("    " + p.name + "\n    {\n");
      if (p.type == "processor")
        out.put(std::string("        type            processor;\n        value           uniform ") + f.value + ";\n");
      else
        out.put("        type            zeroGradient;\n");
      out.put("    }\n");
    }
    out.put("}\n");
    write_footer(out);
    bytes += out.close();
  }
  return bytes;
}

uint64_t write_system(const fs::path& case_dir, const FoamFormat& fmt, const std::string& end_time, int nprocs,
                      int axis) {
  // Dictionaries stay plain ASCII text whatever the data format, as OpenFOAM cases have them.
  FoamFormat text = fmt;
  text.binary = false;
  text.gzip = false;
  uint64_t bytes = 0;
  auto dict = [&](const char* object, const std::string& body) {
    OutFile out(case_dir / "system" / object, text);
    write_header(out, "dictionary", "system", object);
    out.put(body);
    write_footer(out);
    bytes += out.close();
  };
  dict("controlDict",
       "application     simpleFoam;\n\nstartFrom       latestTime;\n\nstartTime       0;\n\n"
       "stopAt          endTime;\n\nendTime         " +
           end_time +
           ";\n\ndeltaT          1;\n\nwriteControl    timeStep;\n\nwriteInterval   1;\n\n"
           "purgeWrite      0;\n\nwriteFormat     " +
           std::string(fmt.binary ? "binary" : "ascii") + ";\n\nwritePrecision  " +
           std::to_string(fmt.precision > 0 ? fmt.precision : 17) + ";\n\nwriteCompression " +
           // OpenFOAM ignores (and warns about) compression of binary output.
           std::string(fmt.gzip && !fmt.binary ? "on" : "off") +
           ";\n\ntimeFormat      general;\n\ntimePrecision   6;\n\nrunTimeModifiable false;\n");
  dict("fvSchemes",
       "ddtSchemes\n{\n    default         steadyState;\n}\n\ngradSchemes\n{\n    default         Gauss linear;\n}\n\n"
       "divSchemes\n{\n    default         none;\n}\n\nlaplacianSchemes\n{\n    default         Gauss linear "
       "corrected;\n}"
       "\n\ninterpolationSchemes\n{\n    default         linear;\n}\n\nsnGradSchemes\n{\n    default         "
       "corrected;\n}\n");
  dict("fvSolution", "solvers\n{\n}\n\nSIMPLE\n{\n    nNonOrthogonalCorrectors 0;\n}\n");
  if (nprocs > 1) {
    std::string n[3] = {"1", "1", "1"};
    n[axis] = std::to_string(nprocs);
    dict("decomposeParDict", "numberOfSubdomains " + std::to_string(nprocs) +
                                 ";\n\nmethod          simple;\n\ncoeffs\n{\n    n               (" + n[0] + " " +
                                 n[1] + " " + n[2] + ");\n}\n");
  }
  return bytes;
}

}  // namespace cfdtiles::synth
