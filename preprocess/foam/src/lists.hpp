#pragma once
// Chunked reading of one OpenFOAM list: `N ( ... )` in ascii or binary, or the uniform form
// `N{value}`. The caller pulls elements in chunks of its choosing; only the chunk is in memory.
// Binary payloads are read by length with the label/scalar widths of the header's arch (or
// inferred from where the closing ')' lies when the header has no arch).
#include <cstdint>
#include <vector>

#include "dict.hpp"
#include "scanner.hpp"

namespace cfdtiles::foam {

struct Format {
  bool binary = false;
  int label_bytes = 4;
  int scalar_bytes = 8;
};

// Element types of the lists the reader knows: labels, and the value types of OpenFOAM fields
// (components per element: scalar 1, vector 3, sphericalTensor 1, symmTensor 6, tensor 9;
// written as `(...)` in ascii except scalars and labels).
enum class Elem { label, scalar, vector, sph_tensor, symm_tensor, tensor };
int components(Elem e);
const char* elem_name(Elem e);  // "scalar", "vector", "symmTensor", ...

class ListReader {
 public:
  // Reads the count and the opening '(' or '{'. With `count` given the count was already read
  // (e.g. after `List<scalar>`). `what` names the list in messages ("owner", "faces offsets").
  ListReader(Scanner& sc, const FoamHeader& header, Elem elem, const char* what,
             std::optional<int64_t> count = std::nullopt);

  int64_t size() const { return size_; }
  int64_t remaining() const { return size_ - done_; }
  bool uniform() const { return uniform_; }
  const Format& format() const { return fmt_; }

  // Next n labels, each checked to lie in [lo, hi).
  void read_labels(int64_t* out, size_t n, int64_t lo, int64_t hi);
  // Next n elements of a value type: n * components(elem) doubles.
  void read_scalars(double* out, size_t n);
  // Moves past the next n elements: binary payloads by length (a seek), text by parsing them.
  void skip(size_t n);
  // Expects the closing ')' or '}' once every element was read.
  void finish();

  Scanner& scanner() { return sc_; }

 private:
  void begin_payload();
  void read_uniform_value();
  [[noreturn]] void fail_elem(int64_t index, const char* expected);
  void read_binary(void* dst, size_t bytes);

  Scanner& sc_;
  Format fmt_;
  Elem elem_;
  const char* what_;
  int64_t size_ = 0;
  int64_t done_ = 0;
  bool uniform_ = false;
  bool uniform_read_ = false;
  double uvalue_[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  int64_t ulabel_ = 0;
  std::vector<unsigned char> scratch_;
};

// Element width in bytes in a binary payload.
int element_bytes(const Format& f, Elem e);

}  // namespace cfdtiles::foam
