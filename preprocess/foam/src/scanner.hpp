#pragma once
// Scanner: a buffered, chunked reader over one OpenFOAM file (plain or gzip, detected by the
// magic bytes) with a small tokenizer on top. It keeps one chunk (1 MiB by default) in memory,
// counts lines while it skips whitespace and comments, and knows the absolute byte offset of
// the cursor, so every error can name the file and the line (text) or byte offset (binary).
//
// Numbers are parsed straight out of the buffer with std::from_chars; binary payloads are
// copied by length (read_raw) and never scanned as text.
//
// A scanner may also read one byte range of a file behind a prefix held in memory: a block of
// a collated container (collated.hpp) behind the header it inherits. Opening a path of a
// collated piece does that by itself; offsets then count from the start of the prefix and
// messages name the container and the block.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace cfdtiles::foam {

struct Token {
  enum Kind { eof, punct, word, string, number } kind = eof;
  std::string text;  // punct: the character; string: without the quotes
  double value = 0;  // number
  int64_t line = 0;
  bool is(char c) const { return kind == punct && text.size() == 1 && text[0] == c; }
  bool is_word(const char* w) const { return kind == word && text == w; }
  std::string describe() const;  // for messages: "word 'abc'", "end of file", ...
};

class Scanner {
 public:
  explicit Scanner(const std::filesystem::path& path, size_t chunk_bytes = 1u << 20);
  // The bytes [offset, offset + size) of `file` after `prefix`; `label` names the range in
  // messages ("the block of processor 2"). path() is `shown`.
  struct Range {
    uint64_t offset = 0;
    uint64_t size = UINT64_MAX;
    std::string prefix;
    std::string label;
  };
  Scanner(const std::filesystem::path& shown, const std::filesystem::path& file, Range range,
          size_t chunk_bytes = 1u << 20);
  ~Scanner();
  Scanner(const Scanner&) = delete;
  Scanner& operator=(const Scanner&) = delete;

  const std::filesystem::path& path() const { return path_; }
  int64_t line() const { return line_; }
  uint64_t offset() const { return base_offset_ + static_cast<uint64_t>(cur_ - buf_.get()); }

  // Skips whitespace, // and /* */ comments. Returns the next byte, or -1 at the end.
  int peek();
  Token next();
  void push_back(Token t);  // one token of look-ahead

  // Typed reads (skip whitespace first); they throw FoamError naming `what` on mismatch.
  void expect(char c, const char* what);
  int64_t read_int(const char* what);
  // Fast paths for long lists: false (nothing consumed) when the next token is not a number.
  bool try_int(int64_t& v);
  bool try_double(double& v);
  double read_double(const char* what);
  // Binary payload: exactly n bytes from the cursor (no whitespace skipping).
  void read_raw(void* dst, size_t n, const char* what);
  void skip_raw(uint64_t n, const char* what);
  // Repositions to an absolute byte offset (line numbers are unknown afterwards).
  void seek(uint64_t abs_offset);
  // Reads at most `bytes` per refill (0: the whole buffer): for a scanner that seeks past most
  // of a file and reads a few bytes at each stop (the block counts of a collated container).
  void limit_fills(size_t bytes) { fill_limit_ = bytes; }
  // The byte at the cursor without skipping anything; -1 at the end.
  int peek_raw() { return ensure(1) ? static_cast<unsigned char>(*cur_) : -1; }

  [[noreturn]] void fail(const std::string& expected) const;         // at the line
  [[noreturn]] void fail_binary(const std::string& expected) const;  // at the byte offset
  std::string where() const;

 private:
  // Makes at least n bytes available from the cursor unless the file ends first; returns the
  // number available (may be < n only at the end of the file).
  size_t ensure(size_t n);
  void skip_ws();
  size_t read_some(char* dst, size_t n);
  void open_file(const std::filesystem::path& file);
  void position_file(uint64_t abs_offset);  // the file at this offset of the scanner's bytes
  std::string source_name() const;          // the file, or the container and the block
  std::string place(bool by_byte) const;    // where(): at the line or at the byte offset

  std::filesystem::path path_;
  std::filesystem::path file_;  // what is read: path_, or the container of a block
  Range range_;                 // all of the file unless a block
  size_t prefix_pos_ = 0;       // bytes of range_.prefix handed out
  uint64_t left_ = UINT64_MAX;  // bytes of the range not yet read from the file
  size_t fill_limit_ = 0;
  int fd_ = -1;
  void* gz_ = nullptr;           // gzFile when the file is gzip
  std::unique_ptr<char[]> buf_;  // not zero-filled: only the bytes read are touched
  size_t cap_ = 0;
  char* cur_ = nullptr;
  char* end_ = nullptr;
  uint64_t base_offset_ = 0;  // absolute offset of buf_[0]
  bool eof_ = false;
  bool lines_known_ = true;
  int64_t line_ = 1;
  bool has_pushed_ = false;
  Token pushed_;
};

}  // namespace cfdtiles::foam
