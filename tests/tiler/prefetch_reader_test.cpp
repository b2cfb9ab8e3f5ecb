// The read-ahead wrapper of the bin pass: same chunks in the same order as the inner reader,
// the inner reader's exception at the place it happened, and a clean stop when the caller
// gives up early (the thread is blocked on a full queue then).
#include "prefetch_reader.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>

namespace cfdtiles::build {
namespace {

// Chunk k holds cells k*10 .. k*10+9 (the centre's x is the cell index); after `chunks`
// chunks it ends, or throws when `fail` is set.
class CountingReader : public PieceReader {
 public:
  CountingReader(int chunks, bool fail, std::atomic<int>* reads) : chunks_(chunks), fail_(fail), reads_(reads) {}
  bool next(CellChunk& c, size_t max_cells) override {
    EXPECT_EQ(max_cells, 10u);
    if (reads_) ++*reads_;
    if (k_ == chunks_) {
      if (fail_) throw std::runtime_error("broken after " + std::to_string(k_) + " chunks");
      return false;
    }
    c.centres.assign(10, glm::dvec3(0.0));
    c.values.assign(1, std::vector<double>(10));
    for (int i = 0; i < 10; ++i) {
      c.centres[static_cast<size_t>(i)].x = k_ * 10 + i;
      c.values[0][static_cast<size_t>(i)] = -(k_ * 10 + i);
    }
    ++k_;
    return true;
  }

 private:
  int k_ = 0, chunks_;
  bool fail_;
  std::atomic<int>* reads_;
};

TEST(PrefetchReader, SameChunksInTheSameOrder) {
  PrefetchReader r(std::make_unique<CountingReader>(50, false, nullptr), 10);
  CellChunk c;
  int expected = 0;
  while (r.next(c, 10)) {
    ASSERT_EQ(c.size(), 10u);
    for (size_t i = 0; i < 10; ++i) {
      EXPECT_EQ(c.centres[i].x, expected);
      EXPECT_EQ(c.values[0][i], -expected);
      ++expected;
    }
  }
  EXPECT_EQ(expected, 500);
  EXPECT_FALSE(r.next(c, 10));  // stays at the end
}

TEST(PrefetchReader, TheInnerErrorArrivesAfterTheChunksBeforeIt) {
  PrefetchReader r(std::make_unique<CountingReader>(3, true, nullptr), 10);
  CellChunk c;
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(r.next(c, 10));
  try {
    r.next(c, 10);
    FAIL() << "the inner reader's exception was lost";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "broken after 3 chunks");
  }
}

TEST(PrefetchReader, StopsWhenTheCallerGivesUpEarly) {
  std::atomic<int> reads{0};
  {
    PrefetchReader r(std::make_unique<CountingReader>(1000, false, &reads), 10);
    CellChunk c;
    ASSERT_TRUE(r.next(c, 10));
  }  // destroyed with a full queue: must not hang or read on
  EXPECT_LE(reads.load(), 1 + static_cast<int>(PrefetchReader::kDepth) + 1);
}

}  // namespace
}  // namespace cfdtiles::build
