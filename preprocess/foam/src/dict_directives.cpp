// The parts of dictionary parsing that are not entries: variable look-up (plain and scoped),
// keyword patterns, and the directives (#include, #includeEtc, #remove, skipped ones).
#include <cstdlib>
#include <regex>

#include "cfdtiles/foam/case.hpp"
#include "dict_parse.hpp"

namespace cfdtiles::foam {
namespace {

// A pattern longer than this is not a keyword (and std::regex recursion grows with it).
constexpr size_t kMaxPattern = 512;

const Dict& top_of(const Dict& d) {
  const Dict* p = &d;
  while (p->parent) p = p->parent;
  return *p;
}

const DictEntry* find_in(const Dict& d, const std::string& key, bool recursive) {
  return recursive ? d.lookup(key) : d.find(key);
}

// OpenFOAM's dot-scoped search (dictionary::csearchDotScoped): "a.b" is `b` in the dictionary
// `a`, ".a" is `a` here, "..a" one scope up; a key that itself holds dots ("a.b" written as a
// key) is found when no dictionary `a` is.
const DictEntry* dot_scoped(const Dict& d, const std::string& key, bool recursive) {
  size_t pos = key.find('.');
  if (pos == std::string::npos) return find_in(d, key, recursive);
  if (pos == 0) {
    const Dict* at = &d;
    size_t i = 1;
    for (; i < key.size() && key[i] == '.'; ++i) {
      if (!at->parent) return nullptr;
      at = at->parent;
    }
    return dot_scoped(*at, key.substr(i), false);
  }
  const DictEntry* first = find_in(d, key.substr(0, pos), recursive);
  while (!first || !first->dict) {
    pos = key.find('.', pos + 1);
    const DictEntry* longer = find_in(d, key.substr(0, pos), recursive);
    if (pos == std::string::npos) return longer;
    if (longer) first = longer;
    if (first && !first->dict) first = nullptr;
  }
  return dot_scoped(*first->dict, key.substr(pos), false);
}

// One of the places OpenFOAM's findEtcFile looks, if its variable is set.
std::vector<std::filesystem::path> etc_dirs() {
  std::vector<std::filesystem::path> out;
  auto env = [](const char* name) -> std::string {
    const char* v = std::getenv(name);
    return v ? std::string(v) : std::string();
  };
  if (const std::string home = env("HOME"); !home.empty()) out.emplace_back(std::filesystem::path(home) / ".OpenFOAM");
  if (const std::string site = env("WM_PROJECT_SITE"); !site.empty()) out.emplace_back(site);
  if (const std::string etc = env("FOAM_ETC"); !etc.empty()) out.emplace_back(etc);
  if (const std::string dir = env("WM_PROJECT_DIR"); !dir.empty()) out.emplace_back(std::filesystem::path(dir) / "etc");
  return out;
}

void parse_file_into(Scanner& sc, Dict& into, const std::filesystem::path& p, int depth) {
  if (depth >= kMaxIncludeDepth) sc.fail("#include nested at most 16 deep (include loop?)");
  Scanner inc(p, 1 << 16);
  DictEnd end = parse_entries(inc, into, nullptr, depth + 1);
  if (end != DictEnd::eof) inc.fail("end of the included file, found a closing bracket");
}

void include_file(Scanner& sc, Dict& into, const Token& directive, int depth) {
  Token arg = sc.next();
  if (arg.kind != Token::string && arg.kind != Token::word) sc.fail("a file name after " + directive.text);
  std::error_code ec;
  if (directive.text == "#includeEtc") {
    const auto dirs = etc_dirs();
    for (const auto& d : dirs)
      if (std::filesystem::is_regular_file(d / arg.text, ec)) return parse_file_into(sc, into, d / arg.text, depth);
    std::string where;
    for (const auto& d : dirs) where += (where.empty() ? "" : ", ") + d.string();
    warn(sc.path().string() + ":" + std::to_string(directive.line) + ": #includeEtc \"" + arg.text +
         "\" not found (looked in " + (where.empty() ? "no folder: set FOAM_ETC or WM_PROJECT_DIR" : where) +
         "); skipped");
    return;
  }
  std::filesystem::path p(arg.text);
  if (p.is_relative()) p = sc.path().parent_path() / p;
  if (!std::filesystem::is_regular_file(p, ec)) {
    if (directive.text == "#includeIfPresent") return;
    sc.fail("the included file '" + p.string() + "' to exist");
  }
  parse_file_into(sc, into, p, depth);
}

// `#remove key`, `#remove "pattern"`, `#remove (a b "c.*")`.
void remove_entries(Scanner& sc, Dict& into) {
  std::vector<Token> keys;
  Token t = sc.next();
  if (t.is('(')) {
    for (;;) {
      Token k = sc.next();
      if (k.is(')')) break;
      if (k.kind != Token::word && k.kind != Token::string) sc.fail("a key in #remove ( ... ), found " + k.describe());
      keys.push_back(std::move(k));
    }
  } else if (t.kind == Token::word || t.kind == Token::string) {
    keys.push_back(std::move(t));
  } else {
    sc.fail("a key or a list of keys after #remove, found " + t.describe());
  }
  auto removed = [&](const DictEntry& e) {
    for (const Token& k : keys)
      if (e.key == k.text || (k.kind == Token::string && pattern_matches(k.text, e.key))) return true;
    return false;
  };
  std::erase_if(into.entries, removed);
}

}  // namespace

bool pattern_matches(const std::string& pattern, const std::string& text) {
  if (pattern.size() > kMaxPattern) return false;
  try {
    return std::regex_match(text, std::regex(pattern, std::regex::ECMAScript));
  } catch (const std::regex_error&) {
    return false;
  }
}

const DictEntry* lookup_variable(const Dict& scope, const std::string& name) {
  if (name.empty()) return nullptr;
  if (name[0] == ':') return dot_scoped(top_of(scope), name.substr(1), false);
  // A key written with dots is found as it is before it is read as a scope.
  if (const DictEntry* e = scope.lookup(name)) return e;
  return dot_scoped(scope, name, true);
}

void skip_verbatim(Scanner& sc) {
  // `#{ ... #}`: the tokenizer splits "#}" into the word "#" and '}'.
  Token prev;
  for (;;) {
    Token t = sc.next();
    if (t.kind == Token::eof) sc.fail("'#}' closing the verbatim block");
    if (t.is('}') && prev.is_word("#")) return;
    prev = std::move(t);
  }
}

void skip_argument(Scanner& sc) {
  Token t = sc.next();
  if (!t.is('(') && !t.is('{')) return;
  int depth = 1;
  while (depth > 0) {
    Token u = sc.next();
    if (u.kind == Token::eof) sc.fail("the end of the directive's block");
    if (u.is_word("#") && sc.peek() == '{') {
      sc.next();
      skip_verbatim(sc);
      continue;
    }
    if (u.is('(') || u.is('{')) ++depth;
    if (u.is(')') || u.is('}')) --depth;
  }
}

bool needs_openfoam(const std::string& directive) {
  return directive == "#calc" || directive == "#codeStream" || directive == "#eval";
}

void handle_directive(Scanner& sc, Dict& into, const Token& t, int depth) {
  if (t.text == "#include" || t.text == "#includeIfPresent" || t.text == "#includeEtc")
    return include_file(sc, into, t, depth);
  if (t.text == "#remove") return remove_entries(sc, into);
  if (t.text == "#") {
    Token n = sc.next();
    if (n.is('{')) return skip_verbatim(sc);
    sc.push_back(std::move(n));
    return;
  }
  warn(sc.path().string() + ":" + std::to_string(t.line) + ": directive " + t.text +
       " is not supported by cfdtiles; skipped");
  skip_argument(sc);
}

}  // namespace cfdtiles::foam
