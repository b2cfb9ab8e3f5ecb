#include "dict.hpp"

#include <iostream>

#include "cfdtiles/foam/case.hpp"

namespace cfdtiles::foam {
namespace {

constexpr int kMaxIncludeDepth = 16;         // #include inside #include ...
constexpr int kMaxNesting = 64;              // sub-dictionaries and includes together (bounds the recursion)
constexpr size_t kMaxValueTokens = 1 << 20;  // a dictionary value this long is not a header

WarningHandler& handler() {
  static WarningHandler h = [](const std::string& m) { std::cerr << "warning: " << m << "\n"; };
  return h;
}

std::unique_ptr<Dict> copy_dict(const Dict& d, const Dict* parent) {
  auto out = std::make_unique<Dict>();
  out->parent = parent;
  for (const auto& e : d.entries) {
    DictEntry c;
    c.key = e.key;
    c.value = e.value;
    if (e.dict) c.dict = copy_dict(*e.dict, out.get());
    out->entries.push_back(std::move(c));
  }
  return out;
}

// `$name` or `${name}`; scoped forms (`$:a.b`, `$../x`) are not supported and report so.
const DictEntry& resolve_var(Scanner& sc, const Dict& scope, const Token& t) {
  std::string name = t.text.substr(1);
  if (name.size() >= 2 && name.front() == '{' && name.back() == '}') name = name.substr(1, name.size() - 2);
  const DictEntry* e = scope.lookup(name);
  if (!e) sc.fail("a definition of variable '$" + name + "' (line " + std::to_string(t.line) + ") before its use");
  return *e;
}

// Skips a directive's argument: one token, or a balanced (...) / {...} group.
void skip_argument(Scanner& sc) {
  Token t = sc.next();
  if (!t.is('(') && !t.is('{')) return;
  int depth = 1;
  while (depth > 0) {
    Token u = sc.next();
    if (u.kind == Token::eof) sc.fail("the end of the directive's block");
    if (u.is('(') || u.is('{')) ++depth;
    if (u.is(')') || u.is('}')) --depth;
  }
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

void include_file(Scanner& sc, Dict& into, const Token& directive, int depth) {
  Token arg = sc.next();
  if (arg.kind != Token::string && arg.kind != Token::word) sc.fail("a file name after " + directive.text);
  std::filesystem::path p(arg.text);
  if (p.is_relative()) p = sc.path().parent_path() / p;
  if (!std::filesystem::exists(p)) {
    if (directive.text == "#includeIfPresent") return;
    sc.fail("the included file '" + p.string() + "' to exist");
  }
  if (depth >= kMaxIncludeDepth) sc.fail("#include nested at most 16 deep (include loop?)");
  Scanner inc(p, 1 << 16);
  DictEnd end = parse_entries(inc, into, nullptr, depth + 1);
  if (end != DictEnd::eof) inc.fail("end of the included file, found a closing bracket");
}

void handle_directive(Scanner& sc, Dict& into, const Token& t, int depth) {
  if (t.text == "#include" || t.text == "#includeIfPresent") return include_file(sc, into, t, depth);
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

void read_value(Scanner& sc, const Dict& scope, std::vector<Token>& out) {
  int depth = 0;
  for (;;) {
    Token t = sc.next();
    if (t.kind == Token::eof) sc.fail("';' ending the entry");
    if (depth == 0 && t.is(';')) return;
    if (t.is('(') || t.is('[') || t.is('{')) ++depth;
    if (t.is(')') || t.is(']') || t.is('}')) {
      if (--depth < 0) sc.fail("';' ending the entry, found " + t.describe());
    }
    if (t.kind == Token::word && t.text.size() > 1 && t.text[0] == '$') {
      const DictEntry& e = resolve_var(sc, scope, t);
      if (e.dict) sc.fail("a variable with a value, '" + t.text + "' is a dictionary");
      out.insert(out.end(), e.value.begin(), e.value.end());
      continue;
    }
    if (t.kind == Token::word && t.text.size() > 1 && t.text[0] == '#') {
      warn(sc.path().string() + ":" + std::to_string(t.line) + ": directive " + t.text +
           " inside a value is not supported by cfdtiles; skipped");
      continue;
    }
    out.push_back(std::move(t));
    if (out.size() > kMaxValueTokens) sc.fail("a dictionary value of fewer than 2^20 tokens");
  }
}

}  // namespace

void warn(const std::string& message) {
  if (handler()) handler()(message);
}

void set_warning_handler(WarningHandler h) { handler() = std::move(h); }

const DictEntry* Dict::find(const std::string& key) const {
  for (auto it = entries.rbegin(); it != entries.rend(); ++it)
    if (it->key == key) return &*it;
  return nullptr;
}

const DictEntry* Dict::lookup(const std::string& key) const {
  for (const Dict* d = this; d; d = d->parent)
    if (const DictEntry* e = d->find(key)) return e;
  return nullptr;
}

std::optional<std::string> Dict::word(const std::string& key) const {
  const DictEntry* e = find(key);
  if (!e || e->value.empty()) return std::nullopt;
  return e->value[0].text;
}

std::optional<double> Dict::number(const std::string& key) const {
  const DictEntry* e = find(key);
  if (!e || e->value.empty() || e->value[0].kind != Token::number) return std::nullopt;
  return e->value[0].value;
}

void Dict::set(DictEntry e) {
  for (auto& old : entries)
    if (old.key == e.key) {
      old = std::move(e);
      return;
    }
  entries.push_back(std::move(e));
}

DictEnd parse_entries(Scanner& sc, Dict& into, const char* stop_key, int depth) {
  for (;;) {
    Token t = sc.next();
    switch (t.kind) {
      case Token::eof:
        return DictEnd::eof;
      case Token::punct:
        if (t.is('}')) return DictEnd::close_brace;
        if (t.is(')')) return DictEnd::close_paren;
        if (t.is(';')) continue;
        sc.fail("an entry name, found " + t.describe());
      case Token::number:
        sc.fail("an entry name, found " + t.describe());
      case Token::word:
      case Token::string:
        break;
    }
    if (t.kind == Token::word && t.text[0] == '#') {
      handle_directive(sc, into, t, depth);
      continue;
    }
    if (t.kind == Token::word && t.text.size() > 1 && t.text[0] == '$') {
      // `$dict` as an entry merges a copy of that dictionary's entries.
      const DictEntry& e = resolve_var(sc, into, t);
      if (!e.dict) sc.fail("a dictionary for the entry '" + t.text + "'");
      auto copy = copy_dict(*e.dict, &into);
      for (auto& c : copy->entries) into.set(std::move(c));
      if (sc.peek() == ';') sc.next();
      continue;
    }
    if (stop_key && t.text == stop_key) return DictEnd::stop_key;
    DictEntry entry;
    entry.key = t.text;
    if (sc.peek() == '{') {
      sc.next();
      entry.dict = std::make_unique<Dict>();
      entry.dict->parent = &into;
      if (depth >= kMaxNesting) sc.fail("dictionaries nested at most 64 deep");
      if (parse_entries(sc, *entry.dict, nullptr, depth + 1) != DictEnd::close_brace)
        sc.fail("'}' closing the dictionary '" + entry.key + "' (line " + std::to_string(t.line) + ")");
    } else {
      read_value(sc, into, entry.value);
    }
    into.set(std::move(entry));
  }
}

FoamHeader read_header(Scanner& sc) {
  FoamHeader h;
  Token first = sc.next();
  if (!first.is_word("FoamFile")) {
    sc.push_back(std::move(first));
    return h;
  }
  h.present = true;
  sc.expect('{', "opening the FoamFile header");
  Dict d;
  if (parse_entries(sc, d) != DictEnd::close_brace) sc.fail("'}' closing the FoamFile header");
  std::string format = d.word("format").value_or("ascii");
  if (format == "binary") {
    h.binary = true;
  } else if (format != "ascii") {
    sc.fail("format ascii or binary in the FoamFile header, found '" + format + "'");
  }
  h.cls = d.word("class").value_or("");
  h.object = d.word("object").value_or("");
  h.note = d.word("note").value_or("");
  if (auto arch = d.word("arch")) {
    // e.g. "LSB;label=32;scalar=64"
    const std::string& a = *arch;
    if (a.find("MSB") != std::string::npos) sc.fail("a little-endian (LSB) arch, found \"" + a + "\"");
    auto bits = [&](const char* key) -> int {
      size_t p = a.find(key);
      if (p == std::string::npos) return 0;
      p += std::char_traits<char>::length(key);
      int b = std::atoi(a.c_str() + p);
      if (b != 32 && b != 64) sc.fail(std::string(key) + "32 or 64 in arch, found \"" + a + "\"");
      return b / 8;
    };
    h.label_bytes = bits("label=");
    h.scalar_bytes = bits("scalar=");
  }
  return h;
}

}  // namespace cfdtiles::foam
