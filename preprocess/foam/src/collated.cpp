#include "collated.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <string_view>
#include <vector>

#include "cfdtiles/foam/case.hpp"
#include "dict.hpp"
#include "scanner.hpp"

namespace cfdtiles::foam {
namespace {

std::optional<int> leading_number(std::string_view& s) {
  int v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p == s.data() || v < 0) return std::nullopt;
  s.remove_prefix(static_cast<size_t>(p - s.data()));
  return v;
}

// "processor12" -> 12.
std::optional<int> processor_folder(const std::string& name) {
  std::string_view s(name);
  if (s.substr(0, 9) != "processor") return std::nullopt;
  s.remove_prefix(9);
  auto k = leading_number(s);
  if (!k || !s.empty()) return std::nullopt;
  return k;
}

struct Block {
  uint64_t offset = 0;
  uint64_t size = 0;
  int has_header = -1;  // -1: not looked at yet
};

// One version of a container file: where its blocks are, and what its header says.
struct Index {
  uintmax_t file_size = 0;
  std::filesystem::file_time_type mtime;
  std::vector<Block> blocks;
  std::string synthesized_header;           // from data.class / data.format (v2106+), or empty
  std::optional<std::string> first_header;  // from processor 0's header, once read
};

std::string processor_name(int processor) { return "processor " + std::to_string(processor); }

// A FoamFile header of what OpenFOAM takes from processor 0's block (or from the container's
// data.* entries) for the blocks without one: version, format, class, arch and object. Never
// its note: processor 0's "nCells:..." is not the other processors' count.
std::string inherited_header(const std::string& format, const std::string& cls, const std::optional<std::string>& arch,
                             const std::string& object) {
  std::string h = "FoamFile\n{\n    version 2.0;\n    format " + format + ";\n    class " + cls + ";\n";
  if (arch) h += "    arch \"" + *arch + "\";\n";
  return h + "    object " + object + ";\n}\n";
}

Index build_index(const std::filesystem::path& file, int first_processor) {
  Index ix;
  std::error_code ec;
  const uintmax_t size = std::filesystem::file_size(file, ec);
  Scanner sc(file, 1 << 16);
  sc.limit_fills(4096);  // between two seeks only a count and a comment are read
  const bool gz = [&] {
    // Sizes of a gzip container are of its decompressed bytes: no bound from the file size.
    std::FILE* f = std::fopen(file.c_str(), "rb");
    unsigned char m[2] = {0, 0};
    const bool z = f && std::fread(m, 1, 2, f) == 2 && m[0] == 0x1f && m[1] == 0x8b;
    if (f) std::fclose(f);
    return z;
  }();
  Token first = sc.next();
  if (!first.is_word("FoamFile"))
    throw FoamError(file.string() +
                    ": expected a collated file (a FoamFile header of class decomposedBlockData), found " +
                    first.describe());
  sc.expect('{', "opening the FoamFile header");
  Dict d;
  if (parse_entries(sc, d) != DictEnd::close_brace) sc.fail("'}' closing the FoamFile header");
  const std::string cls = d.word("class").value_or("");
  if (cls != "decomposedBlockData")
    throw FoamError(file.string() + ": class '" + cls +
                    "', expected decomposedBlockData (every file of a processors<N> folder is collated)");
  if (auto data_class = d.word("data.class"))
    ix.synthesized_header = inherited_header(d.word("data.format").value_or("ascii"), *data_class, d.word("arch"),
                                             d.word("object").value_or(file.filename().string()));
  for (;;) {
    if (sc.peek() < 0) break;
    const std::string who = "the block of " + processor_name(first_processor + static_cast<int>(ix.blocks.size()));
    Token t = sc.next();
    if (t.kind == Token::word && t.text.rfind("processor", 0) == 0) t = sc.next();  // dictionary form: its name
    if (t.is_word("List<char>")) t = sc.next();
    if (t.kind != Token::number || t.value < 0 || t.value != std::trunc(t.value) || t.value > 9.0e18)
      sc.fail("the byte count of " + who + ", found " + t.describe());
    const auto n = static_cast<uint64_t>(t.value);
    Block b;
    if (sc.peek() == '(') {
      char open = 0;
      sc.read_raw(&open, 1, "block");
      b.offset = sc.offset();
      b.size = n;
      if (!gz && b.offset + n + 1 > size)
        throw FoamError(file.string() + ": " + who + " (" + std::to_string(n) + " bytes from byte offset " +
                        std::to_string(b.offset) + ") runs past the end of the file (" + std::to_string(size) +
                        " bytes): the file is truncated");
      sc.skip_raw(n, "block");
      char close = 0;
      sc.read_raw(&close, 1, "block");
      if (close != ')')
        throw FoamError(file.string() + ": byte offset " + std::to_string(sc.offset() - 1) + ": expected ')' closing " +
                        who + " after its " + std::to_string(n) + " bytes (a wrong byte count?)");
    } else if (n == 0) {
      b.offset = sc.offset();  // v2106+ writes an empty block as a bare 0
    } else {
      sc.fail("'(' opening " + who);
    }
    if (sc.peek() == ';') sc.next();
    ix.blocks.push_back(b);
  }
  ix.file_size = size;
  ix.mtime = std::filesystem::last_write_time(file, ec);
  return ix;
}

bool block_has_header(const std::filesystem::path& file, Block& b, int processor) {
  if (b.has_header < 0) {
    Scanner s(file, file, Scanner::Range{b.offset, b.size, "", "the block of " + processor_name(processor)}, 1 << 16);
    s.limit_fills(4096);
    b.has_header = s.next().is_word("FoamFile") ? 1 : 0;
  }
  return b.has_header == 1;
}

std::string first_block_header(const std::filesystem::path& file, const Block& b, int processor) {
  Scanner s(file, file, Scanner::Range{b.offset, b.size, "", "the block of " + processor_name(processor)}, 1 << 16);
  s.limit_fills(4096);
  s.next();  // FoamFile
  s.expect('{', "opening the FoamFile header");
  Dict d;
  if (parse_entries(s, d) != DictEnd::close_brace) s.fail("'}' closing the FoamFile header");
  return inherited_header(d.word("format").value_or("ascii"), d.word("class").value_or(""), d.word("arch"),
                          d.word("object").value_or(file.filename().string()));
}

std::mutex index_mutex;
std::map<std::string, Index> indexes;

}  // namespace

std::optional<CollatedFolder> parse_collated_folder(const std::string& name) {
  std::string_view s(name);
  if (s.substr(0, 10) != "processors") return std::nullopt;
  s.remove_prefix(10);
  CollatedFolder f;
  auto n = leading_number(s);
  if (!n || *n == 0) return std::nullopt;
  f.processors = *n;
  f.last = *n - 1;
  if (s.empty()) return f;
  if (s[0] != '_') return std::nullopt;
  s.remove_prefix(1);
  auto lo = leading_number(s);
  if (!lo || s.empty() || s[0] != '-') return std::nullopt;
  s.remove_prefix(1);
  auto hi = leading_number(s);
  if (!hi || !s.empty() || *lo > *hi || *hi >= *n) return std::nullopt;
  f.first = *lo;
  f.last = *hi;
  return f;
}

std::optional<CollatedRef> collated_ref(const std::filesystem::path& p) {
  std::vector<std::filesystem::path> parts(p.begin(), p.end());
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    auto folder = parse_collated_folder(parts[i].string());
    if (!folder) continue;
    auto k = processor_folder(parts[i + 1].string());
    if (!k || *k < folder->first || *k > folder->last) continue;
    std::error_code ec;
    if (std::filesystem::exists(p, ec)) return std::nullopt;
    CollatedRef ref;
    for (size_t j = 0; j < parts.size(); ++j)
      if (j != i + 1) ref.container /= parts[j];
    ref.block = *k - folder->first;
    ref.processor = *k;
    return ref;
  }
  return std::nullopt;
}

std::filesystem::path on_disk_path(const std::filesystem::path& p) {
  auto ref = collated_ref(p);
  return ref ? ref->container : p;
}

void forget_block_indexes(const std::filesystem::path& dir) {
  const std::string prefix = (dir / "").string();
  std::lock_guard lock(index_mutex);
  for (auto it = indexes.begin(); it != indexes.end();)
    it = it->first.compare(0, prefix.size(), prefix) == 0 ? indexes.erase(it) : std::next(it);
}

BlockSpan locate_block(const std::filesystem::path& file, int block, int processor) {
  std::lock_guard lock(index_mutex);
  std::error_code ec;
  const uintmax_t size = std::filesystem::file_size(file, ec);
  const auto mtime = std::filesystem::last_write_time(file, ec);
  auto it = indexes.find(file.string());
  if (it == indexes.end() || it->second.file_size != size || it->second.mtime != mtime) {
    Index ix = build_index(file, processor - block);
    it = indexes.insert_or_assign(file.string(), std::move(ix)).first;
  }
  Index& ix = it->second;
  if (block < 0 || static_cast<size_t>(block) >= ix.blocks.size())
    throw FoamError(file.string() + ": holds the blocks of " + std::to_string(ix.blocks.size()) +
                    " processors, expected one for " + processor_name(processor) +
                    " (the file is truncated, or from another decomposition)");
  Block& b = ix.blocks[static_cast<size_t>(block)];
  BlockSpan span{b.offset, b.size, {}};
  if (block_has_header(file, b, processor)) return span;
  const int first = processor - block;
  Block& b0 = ix.blocks.front();
  if (block > 0 && block_has_header(file, b0, first)) {
    if (!ix.first_header) ix.first_header = first_block_header(file, b0, first);
    span.header = *ix.first_header;
  } else {
    span.header = ix.synthesized_header;
  }
  return span;
}

}  // namespace cfdtiles::foam
