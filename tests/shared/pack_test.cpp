// tiles.pack + tiles.idx: a round trip with tiles added from two threads, and damaged or
// truncated files refused with a message naming the file and the problem.
#include "cfdtiles/pack.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <thread>

#include "cfdtiles/hash.hpp"
#include "temp_dir.hpp"

namespace {

using namespace cfdtiles;
using cfdtiles::test::TempDir;
namespace fs = std::filesystem;

std::vector<float> tile_values(const TileKey& k) {
  std::vector<float> v(static_cast<size_t>(50 + (k.region * 7 + k.lod * 13) % 400));
  for (size_t i = 0; i < v.size(); ++i) v[i] = static_cast<float>(k.region) + 0.01f * i + k.quantity;
  return v;
}

// Regions [0, n_regions) x quantities 2 x lods 3, added by two threads in opposite orders.
void write_dataset(const fs::path& dir, uint32_t n_regions) {
  PackWriter w(dir);
  std::vector<TileKey> keys;
  for (uint32_t r = 0; r < n_regions; ++r)
    for (uint16_t q = 0; q < 2; ++q)
      for (uint8_t lod = 0; lod < 3; ++lod) keys.push_back({0, r, q, lod});
  // Thread A adds the even keys front to back, thread B the odd keys back to front.
  auto worker = [&](bool odd) {
    for (size_t step = 0; step < keys.size(); ++step) {
      const size_t j = odd ? keys.size() - 1 - step : step;
      if ((j % 2 == 1) != odd) continue;
      const TileKey& k = keys[j];
      const Encoding e = k.quantity ? Encoding::q16 : Encoding::f32;
      w.add(k, e, encode_tile(tile_values(k), e, true, 1));
    }
  };
  std::thread a(worker, false), b(worker, true);
  a.join();
  b.join();
  EXPECT_EQ(w.finish(), fs::file_size(dir / "tiles.pack"));
}

std::string open_error(const fs::path& dir) {
  std::string error;
  auto r = PackReader::open(dir, error);
  if (r) return "";
  EXPECT_FALSE(error.empty());
  return error;
}

std::vector<uint8_t> slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}
void spit(const fs::path& p, const std::vector<uint8_t>& b) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// Edits the index entries and re-seals the header checksum, so the later checks are reached.
void edit_entries(const fs::path& dir, const std::function<void(std::vector<IndexEntry>&)>& edit) {
  auto bytes = slurp(dir / "tiles.idx");
  IndexHeader h;
  std::memcpy(&h, bytes.data(), sizeof h);
  std::vector<IndexEntry> entries(h.entry_count);
  std::memcpy(entries.data(), bytes.data() + 64, entries.size() * 64);
  edit(entries);
  h.entries_hash = xxh64({reinterpret_cast<const uint8_t*>(entries.data()), entries.size() * 64});
  std::memcpy(bytes.data(), &h, sizeof h);
  std::memcpy(bytes.data() + 64, entries.data(), entries.size() * 64);
  spit(dir / "tiles.idx", bytes);
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(Pack, RoundTripFromTwoThreads) {
  TempDir tmp("pack");
  write_dataset(tmp.path(), 200);
  std::string error;
  auto r = PackReader::open(tmp.path(), error);
  ASSERT_TRUE(r) << error;
  ASSERT_EQ(r->entries().size(), 200u * 2 * 3);
  for (size_t i = 1; i < r->entries().size(); ++i) ASSERT_LT(r->entries()[i - 1].key(), r->entries()[i].key());
  std::vector<uint8_t> frame;
  std::vector<float> values;
  for (uint32_t reg = 0; reg < 200; ++reg)
    for (uint16_t q = 0; q < 2; ++q)
      for (uint8_t lod = 0; lod < 3; ++lod) {
        const TileKey k{0, reg, q, lod};
        const IndexEntry* e = r->find(k);
        ASSERT_NE(e, nullptr);
        ASSERT_EQ(r->read(*e, frame), std::errc{});
        ASSERT_EQ(xxh64(frame), e->hash);
        ASSERT_TRUE(e->flags & kEntryShuffled);
        ASSERT_EQ(decode_tile(frame, e->raw_size, Encoding(e->encoding), true, e->min, e->max, values), std::errc{});
        const auto expected = tile_values(k);
        ASSERT_EQ(values.size(), expected.size());
        if (q == 0) {
          ASSERT_EQ(values, expected);
        }
      }
  EXPECT_EQ(r->find({0, 200, 0, 0}), nullptr);
  EXPECT_EQ(r->find({1, 0, 0, 0}), nullptr);
  EXPECT_EQ(r->pack_size(), fs::file_size(tmp.path() / "tiles.pack"));
  // Moving keeps the file open.
  PackReader moved = std::move(*r);
  ASSERT_EQ(moved.read(moved.entries().front(), frame), std::errc{});
}

TEST(Pack, EmptyPackIsValid) {
  TempDir tmp("pack");
  PackWriter w(tmp.path());
  EXPECT_EQ(w.finish(), 64u);
  std::string error;
  auto r = PackReader::open(tmp.path(), error);
  ASSERT_TRUE(r) << error;
  EXPECT_TRUE(r->entries().empty());
}

TEST(Pack, WriterRefusesDuplicatesAndMisuse) {
  TempDir tmp("pack");
  PackWriter w(tmp.path());
  const auto tile = encode_tile(std::vector<float>{1, 2, 3}, Encoding::f32, false, 1);
  w.add({0, 1, 0, 0}, Encoding::f32, tile);
  try {
    w.add({0, 1, 0, 0}, Encoding::f32, tile);
    FAIL() << "duplicate accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "duplicate")) << e.what();
    EXPECT_TRUE(contains(e.what(), "region 1")) << e.what();
  }
  EXPECT_THROW(w.add({0, 2, 0, 0}, Encoding::f32, EncodedTile{}), std::invalid_argument);
  w.finish();
  EXPECT_THROW(w.add({0, 3, 0, 0}, Encoding::f32, tile), std::logic_error);
  EXPECT_THROW(w.finish(), std::logic_error);
  EXPECT_THROW(PackWriter(tmp.path() / "no" / "such" / "dir"), std::system_error);
}

TEST(Pack, UnfinishedPackIsRefused) {
  TempDir tmp("pack");
  write_dataset(tmp.path(), 2);
  {
    PackWriter w(tmp.path());  // overwrites tiles.pack; never finished
    w.add({0, 0, 0, 0}, Encoding::f32, encode_tile(std::vector<float>{1}, Encoding::f32, false, 1));
  }
  const std::string e = open_error(tmp.path());
  EXPECT_TRUE(contains(e, "tiles.pack")) << e;
  EXPECT_TRUE(contains(e, "did not finish")) << e;
}

struct Damage {
  const char* name;
  std::function<void(const fs::path&)> apply;
  const char* file;     // expected in the message
  const char* problem;  // expected in the message
};

TEST(Pack, DamagedFilesAreRefusedWithMessages) {
  auto patch_u32 = [](const fs::path& p, size_t at, uint32_t v) {
    auto b = slurp(p);
    std::memcpy(b.data() + at, &v, 4);
    spit(p, b);
  };
  auto truncate = [](const fs::path& p, uint64_t by) { fs::resize_file(p, fs::file_size(p) - by); };
  const Damage cases[] = {
      {"pack missing", [](const fs::path& d) { fs::remove(d / "tiles.pack"); }, "tiles.pack", "cannot open"},
      {"index missing", [](const fs::path& d) { fs::remove(d / "tiles.idx"); }, "tiles.idx", "cannot open"},
      {"pack truncated", [&](const fs::path& d) { truncate(d / "tiles.pack", 10); }, "tiles.pack", "truncated"},
      {"pack shorter than header", [](const fs::path& d) { fs::resize_file(d / "tiles.pack", 20); }, "tiles.pack",
       "shorter than its 64-byte header"},
      {"pack magic", [&](const fs::path& d) { patch_u32(d / "tiles.pack", 0, 0x4b4e554a); }, "tiles.pack", "bad magic"},
      {"pack version", [&](const fs::path& d) { patch_u32(d / "tiles.pack", 8, 3); }, "tiles.pack", "version 3"},
      {"index magic", [&](const fs::path& d) { patch_u32(d / "tiles.idx", 4, 0); }, "tiles.idx", "bad magic"},
      {"index version", [&](const fs::path& d) { patch_u32(d / "tiles.idx", 8, 7); }, "tiles.idx", "version 7"},
      {"entry size", [&](const fs::path& d) { patch_u32(d / "tiles.idx", 12, 32); }, "tiles.idx", "entry size 32"},
      {"index truncated", [&](const fs::path& d) { truncate(d / "tiles.idx", 64); }, "tiles.idx", "entries but"},
      {"index partial entry", [&](const fs::path& d) { truncate(d / "tiles.idx", 5); }, "tiles.idx", "entries but"},
      {"index shorter than header", [](const fs::path& d) { fs::resize_file(d / "tiles.idx", 63); }, "tiles.idx",
       "shorter"},
      {"entry bit flip",
       [](const fs::path& d) {
         auto b = slurp(d / "tiles.idx");
         b[64 + 64 * 3 + 17] ^= 4;
         spit(d / "tiles.idx", b);
       },
       "tiles.idx", "checksum mismatch"},
      {"index for another pack", [&](const fs::path& d) { patch_u32(d / "tiles.idx", 24, 999); }, "tiles.idx",
       "written for a tiles.pack of 999 bytes"},
      {"offset past the end",
       [](const fs::path& d) { edit_entries(d, [&](auto& e) { e[4].offset = fs::file_size(d / "tiles.pack"); }); },
       "tiles.idx", "entry 4 (time 0, region 0, quantity 1, lod 1): bytes"},
      {"size overflows",
       [](const fs::path& d) { edit_entries(d, [](auto& e) { e[2].stored_size = ~uint64_t{0} - 10; }); }, "tiles.idx",
       "outside the tile area"},
      {"offset inside the header", [](const fs::path& d) { edit_entries(d, [](auto& e) { e[0].offset = 8; }); },
       "tiles.idx", "outside the tile area"},
      {"unsorted", [](const fs::path& d) { edit_entries(d, [](auto& e) { std::swap(e[1], e[2]); }); }, "tiles.idx",
       "out of (time, region, quantity, lod) order"},
      {"duplicate", [](const fs::path& d) { edit_entries(d, [](auto& e) { e[3] = e[2]; }); }, "tiles.idx",
       "duplicate of entry 2"},
      {"encoding", [](const fs::path& d) { edit_entries(d, [](auto& e) { e[5].encoding = 9; }); }, "tiles.idx",
       "unknown encoding id 9"},
      {"lod", [](const fs::path& d) { edit_entries(d, [](auto& e) { e[5].lod = 40; }); }, "tiles.idx", "lod"},
      {"flags", [](const fs::path& d) { edit_entries(d, [](auto& e) { e[5].flags = 6; }); }, "tiles.idx",
       "unknown flag bits"},
      {"min > max", [](const fs::path& d) { edit_entries(d, [](auto& e) { e[5].min = e[5].max + 1; }); }, "tiles.idx",
       "is not <= max"},
  };
  for (const Damage& c : cases) {
    SCOPED_TRACE(c.name);
    TempDir tmp("pack");
    write_dataset(tmp.path(), 3);
    ASSERT_EQ(open_error(tmp.path()), "");
    c.apply(tmp.path());
    const std::string e = open_error(tmp.path());
    EXPECT_TRUE(contains(e, (tmp.path() / c.file).string())) << e;
    EXPECT_TRUE(contains(e, c.problem)) << e;
  }
}

TEST(Pack, RandomIndexDamageNeverCrashes) {
  TempDir tmp("pack");
  write_dataset(tmp.path(), 3);
  const auto good = slurp(tmp.path() / "tiles.idx");
  std::mt19937 rng(11);
  for (int n = 0; n < 300; ++n) {
    auto bad = good;
    for (int k = 0; k < 1 + n % 4; ++k) bad[rng() % bad.size()] ^= static_cast<uint8_t>(1 + rng() % 255);
    spit(tmp.path() / "tiles.idx", bad);
    std::string error;
    auto r = PackReader::open(tmp.path(), error);
    if (bad != good) {
      EXPECT_FALSE(r) << "damaged index accepted";
    }
  }
}

// Order::ascending writes the same files as Order::any for keys given in index order (more
// than one block of entries, so the block writes and the running hash are exercised), and
// refuses a key that does not ascend.
TEST(Pack, AscendingWriterGivesTheSameFilesAndRefusesDisorder) {
  TempDir a("pack"), b("pack");
  std::vector<TileKey> keys;
  for (uint32_t t = 0; t < 3; ++t)
    for (uint32_t r = 0; r < 400; ++r)
      for (uint16_t q = 0; q < 2; ++q) keys.push_back({t, r, q, static_cast<uint8_t>(r % 3)});
  {
    PackWriter any(a.path());
    PackWriter asc(b.path(), PackWriter::Order::ascending);
    for (const TileKey& k : keys) {
      const auto tile = encode_tile(tile_values(k), Encoding::f32, false, 1);
      any.add(k, Encoding::f32, tile);
      asc.add(k, Encoding::f32, tile);
    }
    any.finish();
    asc.finish();
  }
  EXPECT_EQ(slurp(a.path() / "tiles.idx"), slurp(b.path() / "tiles.idx"));
  EXPECT_EQ(slurp(a.path() / "tiles.pack"), slurp(b.path() / "tiles.pack"));
  EXPECT_EQ(open_error(b.path()), "");

  TempDir c("pack");
  PackWriter w(c.path(), PackWriter::Order::ascending);
  const auto tile = encode_tile(std::vector<float>{1, 2}, Encoding::f32, false, 1);
  w.add({1, 5, 0, 0}, Encoding::f32, tile);
  try {
    w.add({0, 9, 0, 0}, Encoding::f32, tile);
    FAIL() << "descending key accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "comes after (time 1, region 5")) << e.what();
  }
  EXPECT_THROW(w.add({1, 5, 0, 0}, Encoding::f32, tile), std::invalid_argument);  // duplicate
  EXPECT_THROW(w.keep(IndexEntry{}), std::logic_error);                            // not a continued pack
  w.add({1, 5, 0, 1}, Encoding::f32, tile);
  w.finish();
  std::string error;
  auto r = PackReader::open(c.path(), error);
  ASSERT_TRUE(r) << error;
  EXPECT_EQ(r->entries().size(), 2u);
}

// A continued pack keeps the old frames byte for byte (same offsets, same hashes) and puts
// the new ones after them; scan() sees the entries open() keeps, in the same order.
TEST(Pack, ContinuedPackKeepsOldTilesAndAppendsNewOnes) {
  TempDir old_dir("pack"), dir("pack");
  write_dataset(old_dir.path(), 4);
  std::string error;
  auto old = PackReader::open(old_dir.path(), error);
  ASSERT_TRUE(old) << error;
  fs::copy_file(old_dir.path() / "tiles.pack", dir.path() / "tiles.pack");
  std::vector<TileKey> added;
  {
    PackWriter w(dir.path(), PackWriter::Continue{old->pack_size()});
    ASSERT_TRUE(PackReader::scan(old_dir.path(), error, [&](const IndexEntry& e) { w.keep(e); })) << error;
    for (uint32_t r = 0; r < 4; ++r)
      for (uint16_t q = 0; q < 2; ++q) {
        added.push_back({1, r, q, 0});
        w.add(added.back(), Encoding::f32, encode_tile(tile_values({7, r, q, 0}), Encoding::f32, false, 1));
      }
    IndexEntry before = old->entries().front();
    EXPECT_THROW(w.keep(before), std::invalid_argument);  // below the last key
    EXPECT_GT(w.finish(), old->pack_size());
  }
  auto now = PackReader::open(dir.path(), error);
  ASSERT_TRUE(now) << error;
  ASSERT_EQ(now->entries().size(), old->entries().size() + added.size());
  const auto old_pack = slurp(old_dir.path() / "tiles.pack"), new_pack = slurp(dir.path() / "tiles.pack");
  EXPECT_TRUE(std::equal(old_pack.begin() + 64, old_pack.end(), new_pack.begin() + 64)) << "old frames moved";
  for (size_t i = 0; i < old->entries().size(); ++i)
    EXPECT_EQ(std::memcmp(&old->entries()[i], &now->entries()[i], sizeof(IndexEntry)), 0) << "entry " << i;
  std::vector<uint8_t> frame;
  std::vector<float> values;
  for (const TileKey& k : added) {
    const IndexEntry* e = now->find(k);
    ASSERT_NE(e, nullptr);
    EXPECT_GE(e->offset, old->pack_size());
    ASSERT_EQ(now->read(*e, frame), std::errc{});
    ASSERT_EQ(decode_tile(frame, e->raw_size, Encoding::f32, false, e->min, e->max, values), std::errc{});
    EXPECT_EQ(values, tile_values({7, k.region, k.quantity, 0}));
  }
  std::vector<IndexEntry> scanned;
  ASSERT_TRUE(PackReader::scan(dir.path(), error, [&](const IndexEntry& e) { scanned.push_back(e); })) << error;
  ASSERT_EQ(scanned.size(), now->entries().size());
  EXPECT_EQ(std::memcmp(scanned.data(), now->entries().data(), scanned.size() * sizeof(IndexEntry)), 0);
  // A continued pack of another size is refused before anything is written.
  EXPECT_THROW(PackWriter(dir.path(), PackWriter::Continue{64}), std::runtime_error);
}

// scan() refuses what open() refuses, with the same message, and visits nothing of an index
// whose checksum fails.
TEST(Pack, ScanRefusesDamageLikeOpen) {
  TempDir tmp("pack");
  write_dataset(tmp.path(), 3);
  auto bytes = slurp(tmp.path() / "tiles.idx");
  bytes[64 + 64 * 3 + 17] ^= 4;
  spit(tmp.path() / "tiles.idx", bytes);
  std::string error;
  size_t visited = 0;
  EXPECT_FALSE(PackReader::scan(tmp.path(), error, [&](const IndexEntry&) { ++visited; }));
  EXPECT_EQ(error, open_error(tmp.path()));
  EXPECT_TRUE(contains(error, "checksum mismatch")) << error;
  EXPECT_EQ(visited, 0u);
}

}  // namespace
