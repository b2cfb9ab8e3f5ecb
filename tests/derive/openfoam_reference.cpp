#include "openfoam_reference.hpp"

#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "cfdtiles/foam/case.hpp"
#include "cfdtiles/foam/quantities.hpp"
#include "subprocess.hpp"

namespace cfdtiles::test {
namespace fs = std::filesystem;

bool have_postprocess() { return ::access("/usr/bin/postProcess", X_OK) == 0 && ::access("/usr/bin/mpirun", X_OK) == 0; }

int shell(const std::string& command, const fs::path& log) {
  const std::string cmd = "WM_PROJECT_DIR=/usr/share/openfoam FOAM_ETC=/usr/share/openfoam/etc OMPI_MCA_btl=self,vader " +
                          command + " > '" + log.string() + "' 2>&1";
  return cfdtiles::testing::run_shell(cmd).status;
}

namespace {

std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void copy_case(const fs::path& from, const fs::path& to, const std::string& time) {
  fs::create_directories(to);
  for (const auto& e : fs::directory_iterator(from)) {
    const std::string name = e.path().filename().string();
    if (name == "system" || name == "constant" || name == time || name.rfind("processor", 0) == 0)
      fs::copy(e.path(), to / name, fs::copy_options::recursive | fs::copy_options::copy_symlinks);
  }
  // Full precision, uncompressed ASCII results (a later entry overrides the case's).
  std::ofstream(to / "system" / "controlDict", std::ios::app)
      << "\nwritePrecision 17;\nwriteFormat ascii;\nwriteCompression off;\n";
}

std::vector<double> read_all(const foam::Case& c, const std::string& time, const std::string& name) {
  std::vector<double> all, v;
  for (size_t p = 0; p < c.piece_count(); ++p) {
    auto s = c.piece(p).field(time, name);
    while (s->next(v, 4096)) all.insert(all.end(), v.begin(), v.end());
  }
  return all;
}

}  // namespace

std::vector<std::vector<double>> openfoam_fields(const fs::path& dir, const fs::path& work, const std::string& time,
                                                 const std::vector<std::string>& funcs,
                                                 const std::vector<std::string>& results) {
  const fs::path ref = work / "openfoam";
  fs::remove_all(ref);
  copy_case(dir, ref, time);
  const foam::Case original = foam::Case::open(dir);
  std::string cmd = "/usr/bin/postProcess";
  if (original.decomposed())
    cmd = "/usr/bin/mpirun --allow-run-as-root --oversubscribe -np " + std::to_string(original.piece_count()) +
          " /usr/bin/postProcess -parallel";
  for (const std::string& f : funcs) {
    std::string tag = f;
    std::erase_if(tag, [](char ch) { return !std::isalnum(static_cast<unsigned char>(ch)); });
    const fs::path log = work / ("postProcess-" + tag + ".log");
    if (shell(cmd + " -case '" + ref.string() + "' -func \"" + f + "\" -time " + time, log) != 0)
      throw std::runtime_error("postProcess -func " + f + " failed:\n" + slurp(log));
    // postProcess skips a function object whose fields it cannot read and still succeeds.
    if (slurp(log).find("FOAM Warning") != std::string::npos || slurp(log).find("ERROR") != std::string::npos)
      throw std::runtime_error("postProcess -func " + f + " warned:\n" + slurp(log));
  }
  const foam::Case c = foam::Case::open(ref);
  std::vector<std::vector<double>> out;
  for (const std::string& r : results) out.push_back(read_all(c, time, r));
  return out;
}

std::vector<std::vector<double>> our_fields(const fs::path& dir, const std::string& time,
                                            const std::vector<std::string>& names, const foam::DeriveOptions& opt,
                                            const std::string& grad_scheme) {
  const foam::Case c = foam::Case::open(dir);
  foam::QuantityOptions qo;
  if (!grad_scheme.empty()) qo.grad_scheme = grad_scheme;
  foam::Quantities q(c, time, names, qo);
  q.prepare(time, opt);
  std::vector<std::vector<double>> out(names.size());
  for (size_t p = 0; p < c.piece_count(); ++p) {
    // The derived quantities of a piece are read in step (one computation).
    std::vector<std::unique_ptr<foam::FieldStream>> streams;
    for (size_t i = 0; i < names.size(); ++i) streams.push_back(q.open(p, time, i, opt));
    std::vector<double> v;
    for (bool more = true; more;) {
      more = false;
      for (size_t i = 0; i < names.size(); ++i)
        if (streams[i]->next(v, 1000)) {
          out[i].insert(out[i].end(), v.begin(), v.end());
          more = true;
        }
    }
  }
  return out;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

double relative_max_error(const std::vector<double>& ours, const std::vector<double>& reference) {
  if (ours.size() != reference.size() || reference.empty()) return std::numeric_limits<double>::infinity();
  double e = 0;
  for (size_t i = 0; i < ours.size(); ++i) {
    const double d = std::abs(ours[i] - reference[i]);
    if (!(d <= e)) e = std::isnan(d) ? std::numeric_limits<double>::infinity() : d;
  }
  const double m = max_abs(reference);
  return m > 0 ? e / m : e;
}

}  // namespace cfdtiles::test
