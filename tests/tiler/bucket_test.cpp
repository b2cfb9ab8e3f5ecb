// Bucket files: many partitions with tiny buffers (many flushes, descriptors opened and
// closed), several pieces; every region gets back exactly its records in write order.
#include "cfdtiles/tiler/bucket.hpp"

#include <gtest/gtest.h>

#include <map>

#include "test_cells.hpp"

namespace cfdtiles::build {
namespace {

void roundtrip(int64_t regions, int64_t per_partition, size_t buffer) {
  testing::TempDir tmp;
  const Partitioning partitions{regions, per_partition};
  const int values = 2;
  std::vector<std::vector<uint64_t>> records;
  std::map<uint32_t, std::vector<std::pair<double, double>>> written;
  for (size_t piece = 0; piece < 3; ++piece) {
    BucketWriter w(tmp.path(), piece, partitions, values, buffer);
    for (int i = 0; i < 5000; ++i) {
      const auto region = static_cast<uint32_t>((i * 7919 + piece * 13) % static_cast<size_t>(regions));
      const double v[2] = {double(i), piece + 0.5};
      w.add(region, {uint16_t(i % 8), uint16_t(piece), 3}, v);
      written[region].emplace_back(v[0], v[1]);
    }
    w.finish();
    records.push_back(w.records_per_partition());
  }
  std::map<uint32_t, std::vector<std::pair<double, double>>> read;
  for (int64_t p = 0; p < partitions.count(); ++p)
    scan_partition(tmp.path(), records, p, values, 4096, [&](const BucketRecord& r) {
      EXPECT_GE(r.region, partitions.first_region(p));
      EXPECT_LT(r.region, partitions.end_region(p));
      EXPECT_EQ(r.voxel[0], static_cast<uint16_t>(static_cast<int>(r.value(0)) % 8));
      EXPECT_EQ(r.voxel[2], 3);
      read[r.region].emplace_back(r.value(0), r.value(1));
    });
  EXPECT_EQ(read, written);
}

TEST(Bucket, FewPartitionsKeepFilesOpen) { roundtrip(40, 10, 1 << 16); }
TEST(Bucket, ManyPartitionsReopenFiles) { roundtrip(600, 1, 1 << 12); }

TEST(Bucket, TruncatedFileIsAnError) {
  testing::TempDir tmp;
  const Partitioning partitions{1, 1};
  BucketWriter w(tmp.path(), 0, partitions, 1, 1 << 12);
  const double v = 1;
  for (int i = 0; i < 10; ++i) w.add(0, {0, 0, 0}, &v);
  w.finish();
  std::filesystem::resize_file(bucket_path(tmp.path(), 0, 0), 3 * record_size(1) + 5);
  std::vector<std::vector<uint64_t>> records{w.records_per_partition()};
  EXPECT_THROW(scan_partition(tmp.path(), records, 0, 1, 4096, [](const BucketRecord&) {}), std::system_error);
}

}  // namespace
}  // namespace cfdtiles::build
