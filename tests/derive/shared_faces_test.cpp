// The queue that hands the centre stream's face geometry on to the gradient window: chunks
// come out in the order they went in, whether held in memory or spilled past the cap; the
// consumer reads ahead through the producer; nothing is kept before it is enabled.
#include <gtest/gtest.h>

#include "../shared/temp_dir.hpp"
#include "shared_faces.hpp"

namespace cfdtiles::test {
namespace {

std::vector<foam::SharedFace> chunk(int64_t first, size_t n) {
  std::vector<foam::SharedFace> c(n);
  for (size_t i = 0; i < n; ++i) {
    const auto f = first + static_cast<int64_t>(i);
    c[i] = {glm::dvec3(f, 0.5 * f, -1.0), glm::dvec3(1e-3 * f, 2.0, f), f, f + 7};
  }
  return c;
}

void expect_chunk(const std::vector<foam::SharedFace>& got, int64_t first, size_t n) {
  const auto want = chunk(first, n);
  ASSERT_EQ(got.size(), n);
  for (size_t i = 0; i < n; ++i) {
    EXPECT_EQ(got[i].centre, want[i].centre) << first + static_cast<int64_t>(i);
    EXPECT_EQ(got[i].area, want[i].area);
    EXPECT_EQ(got[i].own, want[i].own);
    EXPECT_EQ(got[i].nei, want[i].nei);
  }
}

TEST(SharedFaces, ChunksComeOutInOrderInMemoryAndSpilled) {
  TempDir t("shared-faces");
  foam::SharedFaces q(t.path());
  // Room for 100 faces: the second and third chunks spill, the fourth fits again once the first
  // was taken, behind the spilled ones.
  q.enable(100 * sizeof(foam::SharedFace));
  q.push(chunk(0, 60).data(), 60);
  q.push(chunk(60, 50).data(), 50);
  q.push(chunk(110, 30).data(), 30);
  std::vector<foam::SharedFace> got;
  ASSERT_TRUE(q.pop(got));
  expect_chunk(got, 0, 60);
  q.push(chunk(140, 80).data(), 80);
  q.push(chunk(220, 10).data(), 10);
  const int64_t firsts[] = {60, 110, 140, 220};
  const size_t sizes[] = {50, 30, 80, 10};
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(q.pop(got));
    expect_chunk(got, firsts[i], sizes[i]);
  }
  EXPECT_FALSE(q.pop(got));  // no producer to read more
  EXPECT_LE(q.peak_bytes(), 100 * sizeof(foam::SharedFace));
  // The spill file was rewound: later chunks past the cap still come back whole.
  q.push(chunk(230, 200).data(), 200);
  ASSERT_TRUE(q.pop(got));
  expect_chunk(got, 230, 200);
}

TEST(SharedFaces, ReadsAheadThroughTheProducerAndKeepsNothingUntilEnabled) {
  TempDir t("shared-faces");
  foam::SharedFaces q(t.path());
  EXPECT_FALSE(q.available());
  int64_t next = 0;
  int reads = 0;
  q.attach([&] {
    ++reads;
    if (next >= 300) return false;
    q.push(chunk(next, 100).data(), 100);
    next += 100;
    return true;
  });
  EXPECT_TRUE(q.available());
  q.push(chunk(1000, 5).data(), 5);  // not enabled yet: dropped
  q.enable(1 << 20);
  std::vector<foam::SharedFace> got;
  for (int64_t first = 0; first < 300; first += 100) {
    ASSERT_TRUE(q.pop(got));
    expect_chunk(got, first, 100);
  }
  EXPECT_FALSE(q.pop(got));
  EXPECT_EQ(reads, 4);
  q.attach(nullptr);
  EXPECT_FALSE(q.available());
  EXPECT_FALSE(q.pop(got));
}

}  // namespace
}  // namespace cfdtiles::test
