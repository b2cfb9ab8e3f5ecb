#include "lists.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "cfdtiles/foam/case.hpp"

namespace cfdtiles::foam {
namespace {

// Written as `(c0 c1 ...)` in ascii (OpenFOAM's VectorSpace types; a sphericalTensor too).
bool parenthesised(Elem e) { return e != Elem::label && e != Elem::scalar; }

// True when the byte `bytes` past `start` in the file is `close` (the end of a payload).
bool closes_at(const std::filesystem::path& path, uint64_t start, uint64_t bytes, char close) {
  Scanner probe(path, 1 << 16);
  probe.seek(start + bytes);
  return probe.peek_raw() == close;
}

}  // namespace

int components(Elem e) {
  switch (e) {
    case Elem::vector:
      return 3;
    case Elem::symm_tensor:
      return 6;
    case Elem::tensor:
      return 9;
    default:
      return 1;
  }
}

const char* elem_name(Elem e) {
  switch (e) {
    case Elem::label:
      return "label";
    case Elem::scalar:
      return "scalar";
    case Elem::vector:
      return "vector";
    case Elem::sph_tensor:
      return "sphericalTensor";
    case Elem::symm_tensor:
      return "symmTensor";
    case Elem::tensor:
      return "tensor";
  }
  return "value";
}

int element_bytes(const Format& f, Elem e) { return e == Elem::label ? f.label_bytes : f.scalar_bytes * components(e); }

ListReader::ListReader(Scanner& sc, const FoamHeader& header, Elem elem, const char* what, std::optional<int64_t> count)
    : sc_(sc), elem_(elem), what_(what) {
  fmt_.binary = header.binary;
  fmt_.label_bytes = header.label_bytes ? header.label_bytes : 4;
  fmt_.scalar_bytes = header.scalar_bytes ? header.scalar_bytes : 8;
  if (count) {
    size_ = *count;
  } else {
    size_ = sc_.read_int((std::string("the size of the ") + what).c_str());
  }
  if (size_ < 0) sc_.fail(std::string("a non-negative size of the ") + what + ", found " + std::to_string(size_));
  int c = sc_.peek();
  if (c == '{') {
    uniform_ = true;
  } else if (c != '(') {
    Token t = sc_.next();
    sc_.fail(std::string("'(' or '{' opening the ") + what + " of " + std::to_string(size_) + " " + elem_name(elem) +
             "s, found " + t.describe());
  }
  sc_.next();  // the opener
  if (!fmt_.binary) return;
  // Binary: when the header does not give the width, infer it from where ')' / '}' lies.
  bool known = elem == Elem::label ? header.label_bytes != 0 : header.scalar_bytes != 0;
  if (known) return;
  uint64_t n = uniform_ ? 1 : static_cast<uint64_t>(size_);
  char close = uniform_ ? '}' : ')';
  int& width = elem == Elem::label ? fmt_.label_bytes : fmt_.scalar_bytes;
  const int order[2] = {width, width == 4 ? 8 : 4};
  uint64_t start = sc_.offset();
  for (int w : order) {
    if (closes_at(sc_.path(), start, n * static_cast<uint64_t>(w * components(elem)), close)) {
      width = w;
      return;
    }
  }
  sc_.fail_binary(std::string("a binary ") + what + " of " + std::to_string(size_) + " " + elem_name(elem) +
                  "s of 32 or 64 bits (the header has no arch, and no width makes the list end with '" + close + "')");
}

void ListReader::fail_elem(int64_t index, const char* expected) {
  Token t = sc_.next();
  std::string msg = std::string(expected) + " (" + elem_name(elem_) + " " + std::to_string(index) + " of " +
                    std::to_string(size_) + " in the " + what_ + "), found " + t.describe();
  if (t.is(')')) msg += " (the list is shorter than its count)";
  if (t.kind == Token::eof) msg += " (the file is truncated)";
  sc_.fail(msg);
}

void ListReader::read_binary(void* dst, size_t bytes) { sc_.read_raw(dst, bytes, what_); }

void ListReader::read_uniform_value() {
  uniform_read_ = true;
  if (fmt_.binary) {
    unsigned char raw[72];
    int w = element_bytes(fmt_, elem_);
    read_binary(raw, static_cast<size_t>(w));
    if (elem_ == Elem::label) {
      if (fmt_.label_bytes == 4) {
        int32_t v;
        std::memcpy(&v, raw, 4);
        ulabel_ = v;
      } else {
        std::memcpy(&ulabel_, raw, 8);
      }
      return;
    }
    for (int k = 0; k < components(elem_); ++k) {
      if (fmt_.scalar_bytes == 4) {
        float f;
        std::memcpy(&f, raw + 4 * k, 4);
        uvalue_[k] = f;
      } else {
        std::memcpy(&uvalue_[k], raw + 8 * k, 8);
      }
    }
    return;
  }
  if (elem_ == Elem::label) {
    if (!sc_.try_int(ulabel_)) fail_elem(0, "an integer");
    return;
  }
  if (parenthesised(elem_)) sc_.expect('(', "opening the uniform value");
  for (int k = 0; k < components(elem_); ++k)
    if (!sc_.try_double(uvalue_[k])) fail_elem(0, "a number");
  if (parenthesised(elem_)) sc_.expect(')', "closing the uniform value");
}

void ListReader::read_labels(int64_t* out, size_t n, int64_t lo, int64_t hi) {
  if (static_cast<int64_t>(n) > remaining()) sc_.fail(std::string("no more than the list's count in ") + what_);
  auto check = [&](int64_t v, int64_t index) {
    if (v < lo || v >= hi) {
      std::string msg = std::string(what_) + " entry " + std::to_string(index) + " is " + std::to_string(v) +
                        ", expected a label in [" + std::to_string(lo) + ", " + std::to_string(hi) + ")";
      if (fmt_.binary)
        throw FoamError(sc_.path().string() + ": byte offset " + std::to_string(sc_.offset()) + ": " + msg);
      throw FoamError(sc_.where() + ": " + msg);
    }
  };
  if (uniform_) {
    if (!uniform_read_) read_uniform_value();
    check(ulabel_, done_);
    std::fill(out, out + n, ulabel_);
  } else if (fmt_.binary) {
    if (fmt_.label_bytes == 8) {
      read_binary(out, n * 8);
    } else {
      scratch_.resize(n * 4);
      read_binary(scratch_.data(), n * 4);
      const unsigned char* s = scratch_.data();
      for (size_t i = 0; i < n; ++i) {
        int32_t v;
        std::memcpy(&v, s + 4 * i, 4);
        out[i] = v;
      }
    }
    for (size_t i = 0; i < n; ++i) {
      if (out[i] < lo || out[i] >= hi) check(out[i], done_ + static_cast<int64_t>(i));
    }
  } else {
    for (size_t i = 0; i < n; ++i) {
      if (!sc_.try_int(out[i])) fail_elem(done_ + static_cast<int64_t>(i), "an integer");
      if (out[i] < lo || out[i] >= hi) check(out[i], done_ + static_cast<int64_t>(i));
    }
  }
  done_ += static_cast<int64_t>(n);
}

void ListReader::read_scalars(double* out, size_t n) {
  if (static_cast<int64_t>(n) > remaining()) sc_.fail(std::string("no more than the list's count in ") + what_);
  const int comps = components(elem_);
  const size_t values = n * static_cast<size_t>(comps);
  if (uniform_) {
    if (!uniform_read_) read_uniform_value();
    for (size_t i = 0; i < n; ++i)
      for (int k = 0; k < comps; ++k) out[i * comps + k] = uvalue_[k];
  } else if (fmt_.binary) {
    if (fmt_.scalar_bytes == 8) {
      read_binary(out, values * 8);
    } else {
      scratch_.resize(values * 4);
      read_binary(scratch_.data(), values * 4);
      for (size_t i = 0; i < values; ++i) {
        float f;
        std::memcpy(&f, scratch_.data() + 4 * i, 4);
        out[i] = f;
      }
    }
  } else if (!parenthesised(elem_)) {
    for (size_t i = 0; i < n; ++i)
      if (!sc_.try_double(out[i])) fail_elem(done_ + static_cast<int64_t>(i), "a number");
  } else {
    const std::string open = std::string("opening a ") + elem_name(elem_), close = std::string("closing a ") + elem_name(elem_);
    for (size_t i = 0; i < n; ++i) {
      sc_.expect('(', open.c_str());
      for (int k = 0; k < comps; ++k)
        if (!sc_.try_double(out[i * comps + k])) fail_elem(done_ + static_cast<int64_t>(i), "a number");
      sc_.expect(')', close.c_str());
    }
  }
  done_ += static_cast<int64_t>(n);
}

void ListReader::skip(size_t n) {
  if (static_cast<int64_t>(n) > remaining()) sc_.fail(std::string("no more than the list's count in ") + what_);
  if (uniform_ || n == 0) {
    done_ += static_cast<int64_t>(n);
    return;
  }
  if (fmt_.binary) {
    sc_.skip_raw(static_cast<uint64_t>(n) * static_cast<uint64_t>(element_bytes(fmt_, elem_)), what_);
    done_ += static_cast<int64_t>(n);
    return;
  }
  // Text: every element is parsed (and so checked) all the same, a block at a time.
  constexpr size_t kBlock = 4096;
  std::vector<int64_t> labels(elem_ == Elem::label ? std::min(n, kBlock) : 0);
  std::vector<double> values(elem_ == Elem::label ? 0 : std::min(n, kBlock) * static_cast<size_t>(components(elem_)));
  for (size_t done = 0; done < n;) {
    size_t m = std::min(n - done, kBlock);
    if (elem_ == Elem::label) {
      read_labels(labels.data(), m, INT64_MIN, INT64_MAX);
    } else {
      read_scalars(values.data(), m);
    }
    done += m;
  }
}

void ListReader::finish() {
  if (remaining() != 0) sc_.fail(std::string("all elements of the ") + what_ + " to be read");
  if (uniform_ && !uniform_read_) read_uniform_value();
  char close = uniform_ ? '}' : ')';
  int c = fmt_.binary && !uniform_ ? sc_.peek_raw() : sc_.peek();
  if (c != close) {
    Token t = sc_.next();
    std::string msg = std::string("'") + close + "' closing the " + what_ + " of " + std::to_string(size_) + " " +
                      elem_name(elem_) + "s, found " + t.describe();
    if (t.kind == Token::number || t.is('(')) msg += " (the list holds more elements than its count)";
    if (fmt_.binary) sc_.fail_binary(msg);
    sc_.fail(msg);
  }
  sc_.next();
}

}  // namespace cfdtiles::foam
