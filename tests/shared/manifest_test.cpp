// manifest.json: writer/reader round trip, and validation errors that name the property.
#include "cfdtiles/manifest.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <random>
#include <string>

#include "temp_dir.hpp"

namespace {

using namespace cfdtiles;
using nlohmann::json;

// 4 x 2 x 2 regions of 1 m; regions 0 and 5 hold cells; p (q16), U (f32), _flags; LoDs 0..2.
Manifest sample_manifest() {
  Manifest m;
  m.source_path = "/data/case";
  m.source_time = "400";
  m.source_cells = 1234;
  m.input_bytes = 99999;
  m.grid = RegionGrid::make(Box{{0, 0, 0}, {4, 2, 2}}, 1.0);
  m.max_lod = 2;
  m.halo = 1;
  m.times = {"400"};
  Quantity p{"p", "scalar", 1, Encoding::q16, true, {0, 2, -2, 0, 0, 0, 0}, "m^2 s^-2", {-1.5}, {3.25}, 2,
             {{{-1.5}, {3.25}, 2}}};
  Quantity u{"U",    "vector", 3, Encoding::f32, true, {0, 1, -1, 0, 0, 0, 0}, "m s^-1", {-1, -2, -3, 0}, {1, 2, 3, 4},
             0,      {{{-1, -2, -3, 0}, {1, 2, 3, 4}, 0}}};
  Quantity flags{kFlagsQuantity, "flags", 1, Encoding::u8, false, {}, "", {}, {}, 0, {}};
  m.quantities = {p, u, flags};
  uint64_t bytes = 64;
  for (int64_t id : {0, 5}) {
    Region r;
    r.id = id;
    r.index = m.grid.index(id);
    r.bounds = m.grid.region_box(id);
    r.cells = 100 + id;
    RegionTiles tp, tu, tf;
    for (int lod = 0; lod <= m.max_lod; ++lod) {
      tp.bytes.push_back(100 + lod);
      tp.min.push_back({-1.0 + lod * 0.1});
      tp.max.push_back({3.0});
      tu.bytes.push_back(200 + lod);
      tu.min.push_back({-1, -2, -3, 0});
      tu.max.push_back({1, 2, 3, 3.7416573867739413});
      tf.bytes.push_back(30 + lod);
      tf.inferred.push_back(lod);
      bytes += 330 + 3 * lod;
    }
    r.tiles = {tp, tu, tf};
    m.regions.push_back(r);
  }
  for (int64_t id = 0; id < m.grid.count(); ++id)
    if (id != 0 && id != 5) m.empty_regions.push_back(id);
  m.pack_bytes = bytes;
  m.index_entries = 2 * 3 * 3;
  m.geometry = {{"geometry.glb", 789, {"buildings", "ground"}, 1000, {2, 1, 1}}};
  m.build = {{"tool", "test"}, {"seconds", {{"read", 1.5}}}};
  return m;
}

std::string error_after(const std::function<void(json&)>& edit) {
  json j = to_json(sample_manifest());
  edit(j);
  std::string error;
  const auto m = manifest_from_json(j, error);
  if (m) return "(accepted)";
  EXPECT_FALSE(error.empty());
  return error;
}

// The message must start with the property path.
#define EXPECT_ERROR(edit, prefix)                                                  \
  do {                                                                              \
    const std::string e_ = error_after(edit);                                       \
    EXPECT_EQ(e_.rfind(prefix, 0), 0u) << "expected " << prefix << "\n got " << e_; \
  } while (0)

TEST(Manifest, RoundTrip) {
  const Manifest m = sample_manifest();
  const json j = to_json(m);
  std::string error;
  const auto back = parse_manifest(j.dump(2), error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(to_json(*back), j);
  EXPECT_EQ(back->grid.dims, m.grid.dims);
  EXPECT_EQ(back->grid.size, m.grid.size);
  EXPECT_EQ(back->quantities[1].min, m.quantities[1].min);
  EXPECT_EQ(back->quantities[0].encoding, Encoding::q16);
  EXPECT_EQ(back->regions[1].tiles[1].max[2][3], 3.7416573867739413);
  EXPECT_EQ(back->regions[1].tiles[2].inferred, (std::vector<int64_t>{0, 1, 2}));
  EXPECT_EQ(back->empty_regions.size(), 14u);
  EXPECT_EQ(back->geometry[0].patches[1], "ground");
  EXPECT_EQ(back->build["seconds"]["read"], 1.5);
  EXPECT_EQ(back->quantity_index("U"), 1);
  EXPECT_EQ(back->quantity_index("T"), -1);
  ASSERT_NE(back->region(5), nullptr);
  EXPECT_EQ(back->region(5)->cells, 105);
  EXPECT_EQ(back->region(4), nullptr);
  // The documented shape of a few properties.
  EXPECT_EQ(j["origin"], json::array({2.0, 1.0, 1.0}));
  EXPECT_EQ(j["quantities"][0]["min"], -1.5);
  EXPECT_EQ(j["quantities"][1]["max"].size(), 4u);
  EXPECT_FALSE(j["quantities"][2].contains("units"));
  EXPECT_EQ(j["index"]["entry_bytes"], 64);
  EXPECT_EQ(j["voxel_order"], "x-fastest");
}

// The same dataset with three times: one range per time whose union is the quantity's, the
// per-tile figures over all times (bytes summed, so the pack is still header + tile bytes).
Manifest three_times() {
  Manifest m = sample_manifest();
  m.times = {"0.5", "1", "1e+01"};
  m.source_time = "0.5";
  m.quantities[0].time_ranges = {{{-1.5}, {1}, 0}, {{-1}, {3.25}, 2}, {{0}, {2}, 0}};
  m.quantities[1].time_ranges = {{{-1, -2, -3, 0}, {1, 2, 3, 4}, 0}, {{0, 0, 0, 0}, {1, 1, 1, 1.5}, 0}, {{0, 0, 0, 0}, {0, 0, 0, 0}, 0}};
  for (Region& r : m.regions)
    for (RegionTiles& t : r.tiles)
      for (uint64_t& b : t.bytes) b *= 3;
  m.pack_bytes = 64 + 3 * (m.pack_bytes - 64);
  m.index_entries *= 3;
  return m;
}

TEST(Manifest, SeveralTimesRoundTripAndAreChecked) {
  const json j = to_json(three_times());
  std::string error;
  const auto back = parse_manifest(j.dump(), error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(to_json(*back), j);
  EXPECT_EQ(back->time_index("1e+01"), 2);
  EXPECT_EQ(back->time_index("10"), -1);  // names, not numbers
  EXPECT_EQ(back->quantities[0].time_ranges[1].invalid_cells, 2);
  EXPECT_EQ(j["quantities"][1]["time_ranges"][1]["max"], json::array({1, 1, 1, 1.5}));
  EXPECT_FALSE(j["quantities"][2].contains("time_ranges"));

  auto error_of = [](const std::function<void(json&)>& edit) {
    json k = to_json(three_times());
    edit(k);
    std::string e;
    return manifest_from_json(k, e) ? std::string("(accepted)") : e;
  };
  auto starts = [](const std::string& e, const std::string& prefix) { return e.rfind(prefix, 0) == 0; };
  std::string e = error_of([](json& k) { k["quantities"][0].erase("time_ranges"); });
  EXPECT_TRUE(starts(e, "quantities[0].time_ranges: missing (required when the dataset has several times)")) << e;
  e = error_of([](json& k) { k["quantities"][0]["time_ranges"].erase(1); });
  EXPECT_TRUE(starts(e, "quantities[0].time_ranges: expected 3 entries (one per time), got 2")) << e;
  e = error_of([](json& k) { k["quantities"][0]["time_ranges"][1]["max"] = 3.0; });
  EXPECT_TRUE(starts(e, "quantities[0].max: is not the greatest of time_ranges[].max")) << e;
  e = error_of([](json& k) { k["quantities"][1]["time_ranges"][0]["min"][0] = -0.5; });
  EXPECT_TRUE(starts(e, "quantities[1].min: is not the least")) << e;
  e = error_of([](json& k) { k["quantities"][0]["time_ranges"][2]["min"] = 5.0; });
  EXPECT_TRUE(starts(e, "quantities[0].time_ranges[2].min: min is greater than max")) << e;
  e = error_of([](json& k) { k["quantities"][0]["time_ranges"][1]["invalid_cells"] = 0; });
  EXPECT_TRUE(starts(e, "quantities[0].invalid_cells: is not the sum")) << e;
  e = error_of([](json& k) { k["times"][2] = "0.7"; });
  EXPECT_TRUE(starts(e, "times[2]: \"0.7\" does not come after \"1\"")) << e;
  e = error_of([](json& k) { k["times"][1] = "0.5"; });
  EXPECT_TRUE(starts(e, "times[1]: \"0.5\" does not come after")) << e;
  e = error_of([](json& k) { k["times"][0] = "latest"; });
  EXPECT_TRUE(starts(e, "times[0]: \"latest\" is not a time folder name")) << e;
  e = error_of([](json& k) { k["index"]["entries"] = 18; });
  EXPECT_TRUE(starts(e, "index.entries: 18, but")) << e;
  e = error_of([](json& k) { k["regions"][0]["tiles"]["p"]["bytes"][0] = 100; });
  EXPECT_TRUE(starts(e, "pack.bytes:")) << e;
}

// A dataset written before time series has no time_ranges: with its one time, the range is
// the quantity's own.
TEST(Manifest, SingleTimeWithoutTimeRangesIsRead) {
  json j = to_json(sample_manifest());
  for (auto& q : j["quantities"]) q.erase("time_ranges");
  std::string error;
  const auto m = manifest_from_json(j, error);
  ASSERT_TRUE(m) << error;
  ASSERT_EQ(m->quantities[0].time_ranges.size(), 1u);
  EXPECT_EQ(m->quantities[0].time_ranges[0].max, std::vector<double>{3.25});
  EXPECT_EQ(m->quantities[0].time_ranges[0].invalid_cells, 2);
  EXPECT_EQ(m->quantities[1].time_ranges[0].min, (std::vector<double>{-1, -2, -3, 0}));
  EXPECT_TRUE(m->quantities[2].time_ranges.empty());
}

TEST(Manifest, FileReaderNamesTheFile) {
  test::TempDir tmp("manifest");
  const std::string path = (tmp.path() / "manifest.json").string();
  std::string error;
  EXPECT_FALSE(read_manifest_file(path, error));
  EXPECT_EQ(error, path + ": cannot open");
  std::ofstream(path) << to_json(sample_manifest()).dump();
  ASSERT_TRUE(read_manifest_file(path, error)) << error;
  std::ofstream(path) << "{\"format\": \"cfdtiles-dataset\", ";
  EXPECT_FALSE(read_manifest_file(path, error));
  EXPECT_EQ(error.rfind(path + ": not valid JSON", 0), 0u) << error;
  std::ofstream(path) << "[1, 2]";
  EXPECT_FALSE(read_manifest_file(path, error));
  EXPECT_NE(error.find("expected an object"), std::string::npos) << error;
}

TEST(Manifest, ErrorsNameThePropertyPath) {
  EXPECT_ERROR([](json& j) { j["regions"][1]["tiles"]["p"]["bytes"].erase(2); },
               "regions[1].tiles.p.bytes: expected 3 entries (max_lod+1), got 2");
  EXPECT_ERROR([](json& j) { j.erase("grid"); }, "grid: missing");
  EXPECT_ERROR([](json& j) { j["format"] = "other"; }, "format:");
  EXPECT_ERROR([](json& j) { j["version"] = 3; }, "version: 3 is not supported");
  EXPECT_ERROR([](json& j) { j["source"]["cells"] = "many"; }, "source.cells: expected an integer, got string");
  EXPECT_ERROR([](json& j) { j["source"]["input_bytes"] = -4; }, "source.input_bytes: -4 is negative");
  EXPECT_ERROR([](json& j) { j["bounds"]["min"][1] = 5.0; }, "bounds.min: greater than max on axis y");
  EXPECT_ERROR([](json& j) { j["origin"][0] = 7.0; }, "origin: is not the centre");
  EXPECT_ERROR([](json& j) { j["grid"]["dims"][0] = 5; }, "grid.dims[0]: 5 does not match");
  EXPECT_ERROR([](json& j) { j["grid"]["region_size"][2] = 0.5; }, "grid.region_size[2]: does not match");
  EXPECT_ERROR([](json& j) { j["grid"]["requested_size"] = 1e-4; }, "grid.requested_size: region size");
  EXPECT_ERROR([](json& j) { j["max_lod"] = 12; }, "max_lod: 12 is outside [0, 9]");
  EXPECT_ERROR([](json& j) { j["halo"] = 2; }, "halo: 2 is outside [0, 1]");
  EXPECT_ERROR([](json& j) { j["voxel_order"] = "z-fastest"; }, "voxel_order:");
  EXPECT_ERROR([](json& j) { j["times"] = json::array(); }, "times: expected at least one time");
  EXPECT_ERROR([](json& j) { j["pack"]["file"] = "../../etc/passwd"; }, "pack.file: \"../../etc/passwd\" is not");
  EXPECT_ERROR([](json& j) { j["index"]["entry_bytes"] = 32; }, "index.entry_bytes: 32, expected 64");
  EXPECT_ERROR([](json& j) { j["quantities"][0]["encoding"] = "f64"; }, "quantities[0].encoding: unknown encoding");
  EXPECT_ERROR([](json& j) { j["quantities"][0]["kind"] = "tensor"; }, "quantities[0].kind:");
  EXPECT_ERROR([](json& j) { j["quantities"][1]["components"] = 1; }, "quantities[1].components: a vector has 3");
  EXPECT_ERROR([](json& j) { j["quantities"][1]["max"].erase(3); }, "quantities[1].max: expected 4 entries, got 3");
  EXPECT_ERROR([](json& j) { j["quantities"][0]["dimensions"].erase(0); }, "quantities[0].dimensions: expected 7");
  EXPECT_ERROR([](json& j) { j["quantities"][1]["name"] = "p"; }, "quantities[1].name: \"p\" appears twice");
  EXPECT_ERROR([](json& j) { std::swap(j["quantities"][1], j["quantities"][2]); },
               "quantities[1]: _flags must be the last quantity");
  EXPECT_ERROR([](json& j) { j["quantities"][2]["encoding"] = "q8"; }, "quantities[2].encoding: _flags is always u8");
  EXPECT_ERROR([](json& j) { j["regions"][0]["id"] = 99; }, "regions[0].id: 99 is outside [0, 15]");
  EXPECT_ERROR([](json& j) { std::swap(j["regions"][0], j["regions"][1]); }, "regions[1].id: 0 is not above");
  EXPECT_ERROR([](json& j) { j["regions"][1]["index"][0] = 0; }, "regions[1].index[0]: region 5 has index 1");
  EXPECT_ERROR([](json& j) { j["regions"][1]["bounds"]["max"][0] = 3.0; }, "regions[1].bounds: not the grid's box");
  EXPECT_ERROR([](json& j) { j["regions"][0]["cells"] = 0; }, "regions[0].cells: 0 is outside");
  EXPECT_ERROR([](json& j) { j["regions"][0]["tiles"]["T"] = json::object(); }, "regions[0].tiles.T: not a quantity");
  EXPECT_ERROR([](json& j) { j["regions"][0]["tiles"].erase("U"); }, "regions[0].tiles.U: missing");
  EXPECT_ERROR([](json& j) { j["regions"][0]["tiles"]["U"]["min"][1].erase(0); },
               "regions[0].tiles.U.min[1]: expected 4 entries, got 3");
  EXPECT_ERROR([](json& j) { j["regions"][0]["tiles"]["p"]["max"][2] = -9.0; },
               "regions[0].tiles.p.min[2]: min is greater than max");
  EXPECT_ERROR([](json& j) { j["regions"][0]["tiles"]["_flags"]["inferred"][0] = 2; },
               "regions[0].tiles._flags.inferred[0]: 2 is outside [0, 1]");
  EXPECT_ERROR([](json& j) { j["empty_regions"].erase(0); }, "empty_regions: 13 empty + 2 non-empty regions");
  EXPECT_ERROR([](json& j) { j["empty_regions"][3] = 5; }, "empty_regions[3]:");
  EXPECT_ERROR([](json& j) { j["index"]["entries"] = 17; }, "index.entries: 17, but");
  EXPECT_ERROR([](json& j) { j["pack"]["bytes"] = 1000; }, "pack.bytes: 1000, but");
  EXPECT_ERROR([](json& j) { j["geometry"][0]["file"] = "a/b.glb"; }, "geometry[0].file:");
  EXPECT_ERROR([](json& j) { j["geometry"][0]["patches"][0] = 3; }, "geometry[0].patches[0]: expected a string");
  EXPECT_ERROR([](json& j) { j["build"] = 3; }, "build: expected an object");
}

TEST(Manifest, OptionalPartsMayBeAbsent) {
  json j = to_json(sample_manifest());
  j.erase("geometry");
  j.erase("build");
  std::string error;
  const auto m = manifest_from_json(j, error);
  ASSERT_TRUE(m) << error;
  EXPECT_TRUE(m->geometry.empty());
  EXPECT_TRUE(m->build.is_object());
}

TEST(Manifest, MangledTextNeverThrows) {
  const std::string good = to_json(sample_manifest()).dump();
  std::mt19937 rng(3);
  int accepted = 0;
  for (int n = 0; n < 400; ++n) {
    std::string bad = good;
    for (int k = 0; k < 1 + n % 3; ++k) {
      const size_t at = rng() % bad.size();
      if (rng() % 2)
        bad[at] = "0123456789-.,:[]{}\"x"[rng() % 20];
      else
        bad.erase(at, 1 + rng() % 8);
    }
    std::string error;
    EXPECT_NO_THROW(accepted += parse_manifest(bad, error).has_value());
  }
  EXPECT_LT(accepted, 200);  // most mangles are caught (some only change a number's digits)
}

}  // namespace
