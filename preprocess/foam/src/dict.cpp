#include "dict.hpp"

#include <iostream>

#include "cfdtiles/foam/case.hpp"
#include "dict_parse.hpp"

namespace cfdtiles::foam {
namespace {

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
    c.pattern = e.pattern;
    c.value = e.value;
    c.unevaluated = e.unevaluated;
    if (e.dict) c.dict = copy_dict(*e.dict, out.get());
    out->entries.push_back(std::move(c));
  }
  return out;
}

// The variable a `$...` word names: `$name`, `$a.b`, `$:a.b`, or `${name}` (which the tokenizer
// splits into "$", '{', name, '}').
std::string variable_name(Scanner& sc, const Token& t) {
  if (t.text != "$") return t.text.substr(1);
  if (sc.peek() != '{') sc.fail("a variable name after '$'");
  sc.next();
  Token name = sc.next();
  if (name.kind != Token::word) sc.fail("a variable name in ${...}, found " + name.describe());
  sc.expect('}', "closing ${...}");
  return name.text;
}

const DictEntry& resolve_var(Scanner& sc, const Dict& scope, const Token& t) {
  const std::string name = variable_name(sc, t);
  const DictEntry* e = lookup_variable(scope, name);
  if (!e) sc.fail("a definition of variable '$" + name + "' (line " + std::to_string(t.line) + ") before its use");
  return *e;
}

bool is_variable(const Token& t) { return t.kind == Token::word && !t.text.empty() && t.text[0] == '$'; }

}  // namespace

void read_value(Scanner& sc, const Dict& scope, std::vector<Token>& out, std::string& unevaluated) {
  int nesting = 0;
  for (;;) {
    Token t = sc.next();
    if (t.kind == Token::eof) sc.fail("';' ending the entry");
    if (nesting == 0 && t.is(';')) return;
    if (t.is('(') || t.is('[') || t.is('{')) ++nesting;
    if (t.is(')') || t.is(']') || t.is('}')) {
      if (--nesting < 0) sc.fail("';' ending the entry, found " + t.describe());
    }
    if (is_variable(t)) {
      const DictEntry& e = resolve_var(sc, scope, t);
      if (e.dict) sc.fail("a variable with a value, '" + t.text + "' is a dictionary");
      if (!e.unevaluated.empty() && unevaluated.empty()) unevaluated = e.unevaluated;
      out.insert(out.end(), e.value.begin(), e.value.end());
      if (out.size() > kMaxValueTokens) sc.fail("a dictionary value of fewer than 2^20 tokens");
      continue;
    }
    if (t.kind == Token::word && t.text.size() > 1 && t.text[0] == '#') {
      if (needs_openfoam(t.text)) {
        if (unevaluated.empty()) unevaluated = t.text + " at " + sc.path().string() + ":" + std::to_string(t.line);
      } else {
        warn(sc.path().string() + ":" + std::to_string(t.line) + ": directive " + t.text +
             " inside a value is not supported by cfdtiles; skipped");
      }
      skip_argument(sc);
      continue;
    }
    out.push_back(std::move(t));
    if (out.size() > kMaxValueTokens) sc.fail("a dictionary value of fewer than 2^20 tokens");
  }
}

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

const DictEntry* Dict::match(const std::string& key) const {
  if (const DictEntry* e = find(key)) return e;
  for (auto it = entries.rbegin(); it != entries.rend(); ++it)
    if (it->pattern && pattern_matches(it->key, key)) return &*it;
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

DictEnd parse_entries(Scanner& sc, Dict& into, const char* stop_key, int depth, const NonuniformHook* hook) {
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
    if (is_variable(t)) {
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
    entry.pattern = t.kind == Token::string;
    if (sc.peek() == '{') {
      sc.next();
      entry.dict = std::make_unique<Dict>();
      entry.dict->parent = &into;
      if (depth >= kMaxNesting) sc.fail("dictionaries nested at most 64 deep");
      if (parse_entries(sc, *entry.dict, nullptr, depth + 1, hook) != DictEnd::close_brace)
        sc.fail("'}' closing the dictionary '" + entry.key + "' (line " + std::to_string(t.line) + ")");
    } else if (Token v = sc.next(); hook && v.is_word("nonuniform")) {
      (*hook)(sc, entry);
    } else {
      sc.push_back(std::move(v));
      read_value(sc, into, entry.value, entry.unevaluated);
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
