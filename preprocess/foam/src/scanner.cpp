#include "scanner.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <mutex>
#include <utility>
#include <vector>

#include "cfdtiles/fd_io.hpp"
#include "cfdtiles/foam/case.hpp"
#include "collated.hpp"

namespace cfdtiles::foam {
namespace {

// Longest text token we accept; a longer run is corrupt data, not a number or a word.
constexpr size_t kMaxToken = 1 << 16;
// Numbers are parsed in place once this many bytes are buffered (or the file ends).
constexpr size_t kNumberWindow = 128;
// The first read of a file (see ensure()).
constexpr size_t kFirstFill = 64u << 10;

bool is_space(char c) { return c == ' ' || c == '\n' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }
bool is_delim(char c) {
  return is_space(c) || c == '(' || c == ')' || c == '{' || c == '}' || c == '[' || c == ']' || c == ';' || c == '"' ||
         c == ',';
}

// Buffers of closed scanners, kept for the next ones: a case is read through a dozen scanners
// opened one after the other, and every fresh 1 MiB buffer costs 256 page faults (expensive in
// a VM) the first time read() fills it. At most kPoolBuffers are kept (a few MiB).
constexpr size_t kPoolBuffers = 8;
std::mutex pool_mutex;
std::vector<std::pair<size_t, std::unique_ptr<char[]>>> buffer_pool;

std::unique_ptr<char[]> take_buffer(size_t cap) {
  std::lock_guard lock(pool_mutex);
  for (auto it = buffer_pool.begin(); it != buffer_pool.end(); ++it)
    if (it->first == cap) {
      auto b = std::move(it->second);
      buffer_pool.erase(it);
      return b;
    }
  return std::unique_ptr<char[]>(new char[cap]);
}

void give_buffer(size_t cap, std::unique_ptr<char[]> b) {
  std::lock_guard lock(pool_mutex);
  if (buffer_pool.size() < kPoolBuffers) buffer_pool.emplace_back(cap, std::move(b));
}

}  // namespace

std::string Token::describe() const {
  switch (kind) {
    case eof:
      return "end of file";
    case punct:
      return "'" + text + "'";
    case string:
      return "string \"" + text + "\"";
    case number:
      return "number " + text;
    case word:
      break;
  }
  return "word '" + text + "'";
}

Scanner::Scanner(const std::filesystem::path& path, size_t chunk_bytes) : path_(path), file_(path) {
  if (auto ref = collated_ref(path)) {
    file_ = ref->container;
    BlockSpan span = locate_block(ref->container, ref->block, ref->processor);
    range_.offset = span.offset;
    range_.size = span.size;
    range_.prefix = std::move(span.header);
    range_.label = "the block of processor " + std::to_string(ref->processor);
  }
  open_file(file_);
  cap_ = std::max<size_t>(chunk_bytes, 2 * kMaxToken);
  buf_ = take_buffer(cap_);
  cur_ = end_ = buf_.get();
}

Scanner::Scanner(const std::filesystem::path& shown, const std::filesystem::path& file, Range range,
                 size_t chunk_bytes)
    : path_(shown), file_(file), range_(std::move(range)) {
  open_file(file_);
  cap_ = std::max<size_t>(chunk_bytes, 2 * kMaxToken);
  buf_ = take_buffer(cap_);
  cur_ = end_ = buf_.get();
}

void Scanner::open_file(const std::filesystem::path& file) {
  fd_ = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw FoamError(file.string() + ": cannot open: " + std::strerror(errno));
  unsigned char magic[2] = {0, 0};
  ssize_t got = ::pread(fd_, magic, 2, 0);
  if (got == 2 && magic[0] == 0x1f && magic[1] == 0x8b) {
    int dup_fd = ::dup(fd_);
    gzFile gz = dup_fd >= 0 ? gzdopen(dup_fd, "rb") : nullptr;
    if (!gz) {
      if (dup_fd >= 0) ::close(dup_fd);
      ::close(fd_);
      throw FoamError(file.string() + ": cannot open as gzip");
    }
    gzbuffer(gz, 1 << 18);
    gz_ = gz;
  }
  // Lines count from the block's first byte, not from the header put before it.
  line_ = 1 - std::count(range_.prefix.begin(), range_.prefix.end(), '\n');
  if (range_.offset != 0 || !range_.prefix.empty() || range_.size != UINT64_MAX) {
    try {
      position_file(0);
    } catch (...) {
      if (gz_) gzclose(static_cast<gzFile>(gz_));
      ::close(fd_);
      throw;
    }
  }
}

void Scanner::position_file(uint64_t abs_offset) {
  const uint64_t in_prefix = std::min<uint64_t>(abs_offset, range_.prefix.size());
  const uint64_t in_range = abs_offset - in_prefix;
  prefix_pos_ = static_cast<size_t>(in_prefix);
  left_ = range_.size == UINT64_MAX ? UINT64_MAX : range_.size - std::min(in_range, range_.size);
  const uint64_t at = range_.offset + std::min(in_range, range_.size);
  if (gz_) {
    if (gzseek(static_cast<gzFile>(gz_), static_cast<z_off_t>(at), SEEK_SET) < 0)
      throw FoamError(source_name() + ": cannot seek to byte " + std::to_string(at) + " of the gzip stream");
  } else if (::lseek(fd_, static_cast<off_t>(at), SEEK_SET) < 0) {
    throw FoamError(source_name() + ": cannot seek to byte " + std::to_string(at) + ": " + std::strerror(errno));
  }
}

std::string Scanner::source_name() const {
  return range_.label.empty() ? path_.string() : file_.string() + " (" + range_.label + ")";
}

Scanner::~Scanner() {
  give_buffer(cap_, std::move(buf_));
  if (gz_) gzclose(static_cast<gzFile>(gz_));
  if (fd_ >= 0) ::close(fd_);
}

size_t Scanner::read_some(char* dst, size_t n) {
  if (prefix_pos_ < range_.prefix.size()) {
    const size_t take = std::min(n, range_.prefix.size() - prefix_pos_);
    std::memcpy(dst, range_.prefix.data() + prefix_pos_, take);
    prefix_pos_ += take;
    return take;
  }
  n = static_cast<size_t>(std::min<uint64_t>(n, left_));
  if (n == 0) return 0;
  size_t got = 0;
  if (gz_) {
    int r = gzread(static_cast<gzFile>(gz_), dst, static_cast<unsigned>(std::min<size_t>(n, 1u << 30)));
    if (r < 0) {
      int err = 0;
      const char* msg = gzerror(static_cast<gzFile>(gz_), &err);
      throw FoamError(source_name() + ": gzip error near byte " + std::to_string(offset()) + ": " + msg);
    }
    got = static_cast<size_t>(r);
  } else {
    const fd_io::IoResult r = fd_io::read_some(fd_, dst, n);
    if (!r.ok()) throw FoamError(source_name() + ": read error: " + std::strerror(r.error));
    got = r.bytes;
  }
  if (left_ != UINT64_MAX) left_ -= got;
  return got;
}

size_t Scanner::ensure(size_t n) {
  size_t have = static_cast<size_t>(end_ - cur_);
  if (have >= n || eof_) return have;
  // Move the unread tail to the front and fill the rest of the buffer.
  size_t consumed = static_cast<size_t>(cur_ - buf_.get());
  if (have) std::memmove(buf_.get(), cur_, have);
  base_offset_ += consumed;
  cur_ = buf_.get();
  end_ = cur_ + have;
  while (static_cast<size_t>(end_ - cur_) < n && !eof_) {
    size_t room = cap_ - static_cast<size_t>(end_ - buf_.get());
    if (room == 0) break;
    // The first fill is small: most scanners read a header and a count, then either stop or
    // read the payload straight into the caller's memory (read_raw); a full 1 MiB first read
    // copied a megabyte per file opened (six files to open a case). A block's first fill is
    // the first one after the header put before it.
    if (base_offset_ + static_cast<uint64_t>(end_ - buf_.get()) <= range_.prefix.size())
      room = std::min(room, kFirstFill);
    if (fill_limit_ > 0) room = std::min(room, fill_limit_);
    size_t got = read_some(end_, room);
    if (got == 0) eof_ = true;
    end_ += got;
  }
  return static_cast<size_t>(end_ - cur_);
}

void Scanner::skip_ws() {
  for (;;) {
    while (cur_ < end_ && is_space(*cur_)) {
      if (*cur_ == '\n') ++line_;
      ++cur_;
    }
    if (cur_ == end_) {
      if (ensure(1) == 0) return;
      continue;
    }
    if (*cur_ != '/') return;
    if (ensure(2) < 2) return;
    if (cur_[1] == '/') {
      for (;;) {
        while (cur_ < end_ && *cur_ != '\n') ++cur_;
        if (cur_ < end_ || ensure(1) == 0) break;
      }
    } else if (cur_[1] == '*') {
      int64_t start_line = line_;
      cur_ += 2;
      for (;;) {
        if (ensure(2) < 2) {
          line_ = start_line;
          fail("'*/' closing the comment opened here");
        }
        if (cur_[0] == '*' && cur_[1] == '/') {
          cur_ += 2;
          break;
        }
        if (*cur_ == '\n') ++line_;
        ++cur_;
      }
    } else {
      return;
    }
  }
}

int Scanner::peek() {
  if (has_pushed_) return pushed_.kind == Token::eof ? -1 : (pushed_.kind == Token::punct ? pushed_.text[0] : 0);
  skip_ws();
  return cur_ < end_ ? static_cast<unsigned char>(*cur_) : -1;
}

void Scanner::push_back(Token t) {
  pushed_ = std::move(t);
  has_pushed_ = true;
}

Token Scanner::next() {
  if (has_pushed_) {
    has_pushed_ = false;
    return std::move(pushed_);
  }
  skip_ws();
  Token t;
  t.line = line_;
  if (cur_ == end_) return t;
  char c = *cur_;
  if (c == '(' || c == ')' || c == '{' || c == '}' || c == '[' || c == ']' || c == ';' || c == ',') {
    t.kind = Token::punct;
    t.text.assign(1, c);
    ++cur_;
    return t;
  }
  if (c == '"') {
    t.kind = Token::string;
    ++cur_;
    for (;;) {
      if (cur_ == end_ && ensure(1) == 0) fail("closing '\"' of the string");
      char d = *cur_++;
      if (d == '"') break;
      if (d == '\\' && (cur_ < end_ || ensure(1))) d = *cur_++;
      if (d == '\n') ++line_;
      t.text.push_back(d);
      if (t.text.size() > kMaxToken) fail("a string shorter than 64 KiB");
    }
    return t;
  }
  // A word or a number: everything up to the next delimiter. A word may hold balanced
  // parentheses and commas inside them, as OpenFOAM reads keywords like grad(U) and div(phi,U).
  const bool wordy = !((c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.');
  int depth = 0;
  for (;;) {
    if (cur_ == end_ && ensure(1) == 0) break;
    const char d = *cur_;
    if (wordy && d == '(') {
      ++depth;
    } else if (wordy && d == ')') {
      if (depth == 0) break;
      --depth;
    } else if (!(wordy && d == ',' && depth > 0) && is_delim(d)) {
      break;
    }
    t.text.push_back(*cur_++);
    if (t.text.size() > kMaxToken) fail("a token shorter than 64 KiB");
  }
  t.kind = Token::word;
  char f = t.text[0];
  if ((f >= '0' && f <= '9') || f == '-' || f == '+' || f == '.') {
    const char* b = t.text.data() + (f == '+' ? 1 : 0);
    const char* e = t.text.data() + t.text.size();
    auto [p, ec] = std::from_chars(b, e, t.value);
    if (ec == std::errc() && p == e) t.kind = Token::number;
  }
  return t;
}

void Scanner::expect(char c, const char* what) {
  if (has_pushed_) {
    Token t = next();
    if (!t.is(c)) fail(std::string("'") + c + "' " + what + ", found " + t.describe());
    return;
  }
  skip_ws();
  if (cur_ == end_ || *cur_ != c) {
    Token t = next();
    fail(std::string("'") + c + "' " + what + ", found " + t.describe());
  }
  ++cur_;
}

bool Scanner::try_int(int64_t& v) {
  if (has_pushed_) return false;
  skip_ws();
  ensure(kNumberWindow);
  const char* b = cur_ + (cur_ < end_ && *cur_ == '+' ? 1 : 0);
  auto [p, ec] = std::from_chars(b, static_cast<const char*>(end_), v);
  if (ec != std::errc() || (p < end_ && !is_delim(*p))) return false;
  cur_ = const_cast<char*>(p);
  return true;
}

bool Scanner::try_double(double& v) {
  if (has_pushed_) return false;
  skip_ws();
  ensure(kNumberWindow);
  const char* b = cur_ + (cur_ < end_ && *cur_ == '+' ? 1 : 0);
  auto [p, ec] = std::from_chars(b, static_cast<const char*>(end_), v);
  if (ec == std::errc::result_out_of_range && p != b) {
    // Denormals and overflows (OpenFOAM does write e.g. 1e-320): take strtod's rounding.
    v = std::strtod(std::string(b, p).c_str(), nullptr);
  } else if (ec != std::errc()) {
    return false;
  }
  if (p < end_ && !is_delim(*p)) return false;
  cur_ = const_cast<char*>(p);
  return true;
}

int64_t Scanner::read_int(const char* what) {
  int64_t v = 0;
  if (try_int(v)) return v;
  Token t = next();
  // A whole number written as a double ("12.0", "1e3") is accepted; one outside int64 is not
  // (casting it would be undefined: found by fuzz_foam with 5.6e50 as a list count).
  constexpr double kInt64End = 9223372036854775808.0;  // 2^63
  if (t.kind == Token::number && t.value >= -kInt64End && t.value < kInt64End &&
      t.value == std::trunc(t.value))
    return static_cast<int64_t>(t.value);
  fail(std::string("an integer (") + what + "), found " + t.describe());
}

double Scanner::read_double(const char* what) {
  double v = 0;
  if (try_double(v)) return v;
  Token t = next();
  if (t.kind == Token::number) return t.value;
  fail(std::string("a number (") + what + "), found " + t.describe());
}

void Scanner::read_raw(void* dst, size_t n, const char* what) {
  char* out = static_cast<char*>(dst);
  // Large payloads go straight from the file into dst once the buffer is drained: no copy
  // through the buffer (binary points/faces/owner are most of the bytes of a case).
  constexpr size_t kDirect = 64u << 10;
  while (n > 0) {
    size_t have = static_cast<size_t>(end_ - cur_);
    if (have == 0 && n >= kDirect && !eof_) {
      base_offset_ += static_cast<uint64_t>(cur_ - buf_.get());
      cur_ = end_ = buf_.get();
      size_t got = read_some(out, n);
      if (got == 0) eof_ = true;
      base_offset_ += got;
      out += got;
      n -= got;
      continue;
    }
    if (have == 0) {
      have = ensure(std::min(n, cap_));
      if (have == 0) fail_binary(std::to_string(n) + " more bytes of binary " + what + " (the file is truncated)");
    }
    size_t take = std::min(have, n);
    std::memcpy(out, cur_, take);
    cur_ += take;
    out += take;
    n -= take;
  }
}

void Scanner::skip_raw(uint64_t n, const char* what) {
  uint64_t have = static_cast<uint64_t>(end_ - cur_);
  if (n <= have) {
    cur_ += n;
    return;
  }
  uint64_t target = offset() + n;
  seek(target);
  if (ensure(1) == 0) {
    // Past the end: report where the data stops.
    fail_binary(std::to_string(n) + " bytes of binary " + what + " (the file is truncated)");
  }
}

void Scanner::seek(uint64_t abs_offset) {
  position_file(abs_offset);
  base_offset_ = abs_offset;
  cur_ = end_ = buf_.get();
  eof_ = false;
  has_pushed_ = false;
  lines_known_ = false;
}

std::string Scanner::where() const { return place(!lines_known_); }

std::string Scanner::place(bool by_byte) const {
  if (range_.label.empty()) {
    if (by_byte) return path_.string() + ": byte offset " + std::to_string(offset());
    return path_.string() + ":" + std::to_string(line_);
  }
  // A block: the container file, the block, and the place as a byte of the container file.
  const uint64_t at = offset();
  const std::string in_file = at < range_.prefix.size()
                                  ? "in the header it takes from the block of processor 0"
                                  : "byte offset " + std::to_string(range_.offset + at - range_.prefix.size());
  if (by_byte) return file_.string() + ": " + in_file + " (" + range_.label + ")";
  return file_.string() + ": " + range_.label + ", line " + std::to_string(line_) + " of the block";
}

void Scanner::fail(const std::string& expected) const { throw FoamError(where() + ": expected " + expected); }

void Scanner::fail_binary(const std::string& expected) const {
  if (!range_.label.empty()) throw FoamError(place(true) + ": expected " + expected);
  throw FoamError(path_.string() + ": byte offset " + std::to_string(offset()) + ": expected " + expected);
}

}  // namespace cfdtiles::foam
