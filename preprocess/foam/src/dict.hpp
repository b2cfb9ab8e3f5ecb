#pragma once
// OpenFOAM dictionaries: the FoamFile header, the entries before a field's internalField,
// and the patch dictionaries of polyMesh/boundary. Entries are `key value...;` or
// `key { ... }`. `$var` (looked up through the enclosing scopes, also as a whole entry that
// copies a sub-dictionary) and `#include "relative/file"` / `#includeIfPresent` are expanded;
// any other directive (#includeEtc, #calc, #codeStream, ...) is skipped with a warning that
// names it and the place it is used.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scanner.hpp"

namespace cfdtiles::foam {

struct Dict;

struct DictEntry {
  std::string key;
  std::vector<Token> value;    // the tokens before ';' (empty for a sub-dictionary)
  std::unique_ptr<Dict> dict;  // set for `key { ... }`
};

struct Dict {
  std::vector<DictEntry> entries;
  const Dict* parent = nullptr;  // valid while parsing (for $var look-up)

  const DictEntry* find(const std::string& key) const;    // this scope only
  const DictEntry* lookup(const std::string& key) const;  // this scope, then the enclosing ones
  // The first token of `key`'s value as a word/string, if present.
  std::optional<std::string> word(const std::string& key) const;
  std::optional<double> number(const std::string& key) const;
  void set(DictEntry e);  // replaces an entry with the same key
};

// What parse_entries stopped at.
enum class DictEnd { close_brace, close_paren, eof, stop_key };

// Parses entries into `into` until `}` / `)` / end of file (whichever comes first; the caller
// checks that it was the one expected) or, if `stop_key` is given, until an entry with that key
// starts (its key is consumed, its value is left for the caller). `depth` guards #include loops.
DictEnd parse_entries(Scanner& sc, Dict& into, const char* stop_key = nullptr, int depth = 0);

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
