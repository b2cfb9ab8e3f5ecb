// gradSchemes: which of OpenFOAM's gradient schemes a derived quantity uses.
#include <sstream>

#include "cfdtiles/foam/derive.hpp"
#include "dict.hpp"
#include "mesh_files.hpp"

namespace cfdtiles::foam {
namespace {

std::vector<std::string> words_of(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

std::string text_of(const std::vector<Token>& value) {
  std::string out;
  for (const Token& t : value) out += (out.empty() ? "" : " ") + t.text;
  return out;
}

}  // namespace

std::optional<GradScheme> parse_grad_scheme(const std::string& text) {
  const auto w = words_of(text);
  GradScheme s;
  s.text = text;
  if (w.size() == 2 && w[0] == "Gauss" && w[1] == "linear") return s;
  if (w.size() == 4 && w[0] == "cellLimited" && w[1] == "Gauss" && w[2] == "linear") {
    size_t used = 0;
    double k = 0;
    try {
      k = std::stod(w[3], &used);
    } catch (const std::exception&) {
      return std::nullopt;
    }
    if (used != w[3].size() || !(k >= 0 && k <= 1)) return std::nullopt;
    s.limited = true;
    s.k = k;
    // OpenFOAM returns the plain gradient for k below SMALL.
    if (k < 1e-15) s.limited = false;
    return s;
  }
  return std::nullopt;
}

GradScheme case_grad_scheme(const Case& c, const std::string& key) {
  const auto file = try_find_file(c.dir() / "system", "fvSchemes");
  if (!file)
    throw FoamError((c.dir() / "system" / "fvSchemes").string() +
                    ": missing; it gives the gradient scheme of " + key + " (or pass --grad-scheme)");
  Scanner sc(*file);
  read_header(sc);
  Dict d;
  if (parse_entries(sc, d) != DictEnd::eof) sc.fail("the end of the file");
  const DictEntry* grads = d.find("gradSchemes");
  if (!grads || !grads->dict) throw FoamError(file->string() + ": no gradSchemes dictionary");
  const DictEntry* e = grads->dict->match(key);
  std::string which = "gradSchemes " + key;
  if (!e) {
    e = grads->dict->find("default");
    which = "gradSchemes default (for " + key + ")";
  }
  if (!e || e->dict) throw FoamError(file->string() + ": " + which + ": no scheme given");
  if (!e->unevaluated.empty()) throw FoamError(file->string() + ": " + which + " is " + e->unevaluated);
  const std::string text = text_of(e->value);
  if (auto s = parse_grad_scheme(text)) return *s;
  if (text == "none") throw FoamError(file->string() + ": gradSchemes has no entry for " + key + " (and default none)");
  throw FoamError(file->string() + ": " + which + " is '" + text +
                  "'; cfdtiles computes Gauss linear and cellLimited Gauss linear k (pass --grad-scheme "
                  "\"Gauss linear\" to use one of those)");
}

}  // namespace cfdtiles::foam
