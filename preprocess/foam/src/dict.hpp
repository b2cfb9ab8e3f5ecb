#pragma once
// OpenFOAM dictionaries: the FoamFile header, the entries before a field's internalField, the
// patch dictionaries of polyMesh/boundary and system/fvSchemes. Entries are `key value...;` or
// `key { ... }`; a quoted key is a regular expression ("grad(.*)", "(inlet|outlet)").
// Expanded while parsing, as OpenFOAM does:
//   $var, ${var}          the entry `var`, looked up in this scope and then the enclosing ones;
//                         also as a whole entry, which copies a sub-dictionary's entries
//   $a.b, $:a.b, $..a     scoped: `b` inside the dictionary `a`; from the top level; one
//                         scope up (each further '.' one more)
//   #include "file"       relative to the including file; #includeIfPresent
//   #includeEtc "file"    from the OpenFOAM installation ($FOAM_ETC, $WM_PROJECT_DIR/etc, the
//                         user's ~/.OpenFOAM); skipped with a warning when there is none
//   #remove key           also `#remove (a "b.*")`: removes entries of this scope
// #calc, #codeStream and #eval in a value need OpenFOAM's compiler: the entry keeps no value and
// is marked (DictEntry::unevaluated), so only a use of it fails. Any other directive is skipped
// with a warning that names it and the place it is used.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scanner.hpp"

namespace cfdtiles::foam {

struct Dict;

struct DictEntry {
  std::string key;
  bool pattern = false;        // the key was quoted: a regular expression
  std::vector<Token> value;    // the tokens before ';' (empty for a sub-dictionary)
  std::unique_ptr<Dict> dict;  // set for `key { ... }`
  // Non-empty when the value came from a directive only OpenFOAM can evaluate: which one and
  // where ("#codeStream at /case/0/T:21").
  std::string unevaluated;
};

struct Dict {
  std::vector<DictEntry> entries;
  const Dict* parent = nullptr;  // valid while parsing (for $var look-up)

  const DictEntry* find(const std::string& key) const;    // this scope only, exact key
  const DictEntry* lookup(const std::string& key) const;  // this scope, then the enclosing ones
  // OpenFOAM's keyword match in this scope: the exact key, else the last pattern that matches.
  const DictEntry* match(const std::string& key) const;
  // The first token of `key`'s value as a word/string, if present.
  std::optional<std::string> word(const std::string& key) const;
  std::optional<double> number(const std::string& key) const;
  void set(DictEntry e);  // replaces an entry with the same key
};

// `$name` lookup (name without the '$'), scoped forms included; nullptr when there is none.
const DictEntry* lookup_variable(const Dict& scope, const std::string& name);

// True when `pattern` (an OpenFOAM keyword regular expression) matches all of `text`. A pattern
// that is not a valid expression matches nothing.
bool pattern_matches(const std::string& pattern, const std::string& text);

// Called by parse_entries for an entry whose value starts with `nonuniform` (the word already
// read): it reads the value up to and including its ';' and may fill entry.value. Lists of
// boundary values can be far larger than a dictionary value should hold as tokens.
using NonuniformHook = std::function<void(Scanner& sc, DictEntry& entry)>;

// What parse_entries stopped at.
enum class DictEnd { close_brace, close_paren, eof, stop_key };

// Parses entries into `into` until `}` / `)` / end of file (whichever comes first; the caller
// checks that it was the one expected) or, if `stop_key` is given, until an entry with that key
// starts (its key is consumed, its value is left for the caller). `depth` guards #include loops.
DictEnd parse_entries(Scanner& sc, Dict& into, const char* stop_key = nullptr, int depth = 0,
                      const NonuniformHook* hook = nullptr);

// Reads the tokens of a value up to its ';' (consumed), with $var expanded from `scope` and
// directives handled as in parse_entries; `unevaluated` is set as DictEntry::unevaluated.
void read_value(Scanner& sc, const Dict& scope, std::vector<Token>& out, std::string& unevaluated);

// The FoamFile header and what it says about the data that follows.
struct FoamHeader {
  bool present = false;
  bool binary = false;
  std::string cls;  // class
  std::string object;
  std::string note;
  int label_bytes = 0;   // 0: not in the header (infer)
  int scalar_bytes = 0;  // 0: not in the header (infer)
};

// Reads the header if the file starts with one (otherwise nothing is consumed and the format
// is ascii). Throws on an unknown format or a malformed arch string.
FoamHeader read_header(Scanner& sc);

// Warnings go here (default: stderr). Used for skipped directives.
void warn(const std::string& message);

}  // namespace cfdtiles::foam
