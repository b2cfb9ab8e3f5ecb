// Datasets that are missing, damaged or inconsistent are refused with a message naming the
// file; good ones load.
#include "cfdtiles/server/catalog.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>

#include "dataset_fixture.hpp"
#include "temp_dir.hpp"

namespace {

using namespace cfdtiles;
using namespace cfdtiles::server;
namespace fs = std::filesystem;

void overwrite(const fs::path& file, uint64_t offset, std::string_view bytes) {
  std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(static_cast<std::streamoff>(offset));
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Writes a fixture, damages it with `damage`, and returns the load error ("" if it loaded).
std::string load_error(const std::function<void(const fs::path&)>& damage) {
  test::TempDir tmp("server-catalog");
  const fs::path dir = tmp.path() / "ds";
  test::write_fixture_dataset(dir);
  damage(dir);
  std::string error;
  auto c = Catalog::load({DatasetSpec{"ds", dir}}, error);
  if (c) return "";
  EXPECT_FALSE(error.empty());
  return error;
}

#define EXPECT_REFUSED_NAMING(damage, file)                                                                        \
  do {                                                                                                             \
    const std::string e_ = load_error(damage);                                                                     \
    EXPECT_NE(e_.find(file), std::string::npos) << "expected a message naming " << file << ", got '" << e_ << "'"; \
  } while (0)

TEST(Catalog, LoadsAGoodDataset) {
  EXPECT_EQ(load_error([](const fs::path&) {}), "");
}

TEST(Catalog, RefusesDamage) {
  EXPECT_REFUSED_NAMING([](const fs::path& d) { fs::remove(d / "manifest.json"); }, "manifest.json");
  EXPECT_REFUSED_NAMING([](const fs::path& d) { std::ofstream(d / "manifest.json") << "{ not json"; }, "manifest.json");
  EXPECT_REFUSED_NAMING([](const fs::path& d) { fs::remove(d / "tiles.pack"); }, "tiles.pack");
  EXPECT_REFUSED_NAMING([](const fs::path& d) { fs::remove(d / "tiles.idx"); }, "tiles.idx");
  EXPECT_REFUSED_NAMING([](const fs::path& d) { overwrite(d / "tiles.pack", 0, "XXXXXXXX"); }, "tiles.pack");
  EXPECT_REFUSED_NAMING([](const fs::path& d) { fs::resize_file(d / "tiles.pack", 200); }, "tiles.pack");
  EXPECT_REFUSED_NAMING([](const fs::path& d) { fs::resize_file(d / "tiles.idx", 64 + 64 * 3); }, "tiles.idx");
  EXPECT_REFUSED_NAMING([](const fs::path& d) { overwrite(d / "tiles.idx", 64 + 40, "\x01"); }, "tiles.idx");
  EXPECT_REFUSED_NAMING([](const fs::path& d) { fs::remove(d / "geometry.glb"); }, "geometry.glb");
  EXPECT_REFUSED_NAMING([](const fs::path& d) { overwrite(d / "geometry.glb", 0, "gltf"); }, "geometry.glb");
  EXPECT_REFUSED_NAMING([](const fs::path& d) { fs::remove_all(d); }, "ds");
}

TEST(Catalog, ManifestMustDescribeThisPack) {
  // A manifest from another build of the same shape: the pack size no longer matches.
  test::TempDir tmp("server-catalog-mix");
  test::write_fixture_dataset(tmp.path() / "a", 1);
  test::write_fixture_dataset(tmp.path() / "b", 7);
  fs::copy_file(tmp.path() / "b" / "tiles.idx", tmp.path() / "a" / "tiles.idx", fs::copy_options::overwrite_existing);
  std::string error;
  EXPECT_FALSE(Catalog::load({DatasetSpec{"a", tmp.path() / "a"}}, error));
  EXPECT_FALSE(error.empty());
}

TEST(Catalog, DatasetNames) {
  std::string error;
  EXPECT_EQ(parse_dataset_spec("/data/wind", error)->name, "wind");
  EXPECT_EQ(parse_dataset_spec("/data/wind/", error)->name, "wind");
  auto named = parse_dataset_spec("city=/data/wind", error);
  ASSERT_TRUE(named);
  EXPECT_EQ(named->name, "city");
  EXPECT_EQ(named->dir, "/data/wind");
  EXPECT_FALSE(parse_dataset_spec("a b=/x", error));
  EXPECT_FALSE(parse_dataset_spec(".hidden=/x", error));
  EXPECT_FALSE(parse_dataset_spec("x=", error));
  test::TempDir tmp("server-catalog-dup");
  test::write_fixture_dataset(tmp.path() / "ds");
  EXPECT_FALSE(Catalog::load({DatasetSpec{"ds", tmp.path() / "ds"}, DatasetSpec{"ds", tmp.path() / "ds"}}, error));
  EXPECT_NE(error.find("twice"), std::string::npos);
  auto two = Catalog::load({DatasetSpec{"a", tmp.path() / "ds"}, DatasetSpec{"b", tmp.path() / "ds"}}, error);
  ASSERT_TRUE(two) << error;
  EXPECT_EQ(two->find("b"), 1);
  EXPECT_EQ(two->find("c"), -1);
}

}  // namespace
