#pragma once
// Internals shared by the dictionary parser's two files (dict.cpp: entries and values;
// dict_directives.cpp: variables, patterns and directives).
#include "dict.hpp"

namespace cfdtiles::foam {

inline constexpr int kMaxIncludeDepth = 16;  // #include inside #include ...
inline constexpr int kMaxNesting = 64;       // sub-dictionaries and includes together (bounds the recursion)

// A directive at the place of an entry (`#include "file"`, `#remove key`, `#{ ... #}`, others
// skipped with a warning).
void handle_directive(Scanner& sc, Dict& into, const Token& directive, int depth);
// Skips a directive's argument: one token, or a balanced (...) / {...} group (verbatim
// `#{ ... #}` blocks inside it are skipped whole).
void skip_argument(Scanner& sc);
void skip_verbatim(Scanner& sc);
// #calc, #codeStream, #eval: values only OpenFOAM can compute.
bool needs_openfoam(const std::string& directive);

}  // namespace cfdtiles::foam
