// Path splitting/decoding, Range and If-None-Match evaluation, integer parsing.
#include "cfdtiles/server/http_util.hpp"

#include <gtest/gtest.h>

namespace {

using namespace cfdtiles::server;

TEST(SplitPath, DecodesAndSplits) {
  auto s = split_path("/api/datasets/a%2Db/tiles");
  ASSERT_TRUE(s);
  EXPECT_EQ(*s, (std::vector<std::string>{"api", "datasets", "a-b", "tiles"}));
  auto root = split_path("/");
  ASSERT_TRUE(root);
  EXPECT_EQ(*root, std::vector<std::string>{""});
  auto trailing = split_path("/docs/");
  ASSERT_TRUE(trailing);
  EXPECT_EQ(*trailing, (std::vector<std::string>{"docs", ""}));
}

TEST(SplitPath, RefusesTraversalAndTricks) {
  for (const char* bad :
       {"/../etc/passwd", "/a/../../b", "/%2e%2e/x", "/%2E%2e/x", "/.%2e/x", "/./x", "/a%2fb", "/a%2Fb", "//etc/passwd",
        "/a//b", "/a\\..\\b", "/a%5cb", "/a%00b", "/a%0d%0ab", "/%", "/%4", "/%zz", "relative", ""}) {
    EXPECT_FALSE(split_path(bad)) << bad;
  }
}

TEST(QueryParam, FindsKeys) {
  EXPECT_EQ(query_param("format=raw&time=0", "format").value(), "raw");
  EXPECT_EQ(query_param("format=raw&time=0", "time").value(), "0");
  EXPECT_FALSE(query_param("formats=raw", "format"));
  EXPECT_EQ(query_param("flag", "flag").value(), "");
}

TEST(ParseUint, StrictDecimal) {
  EXPECT_EQ(parse_uint("0").value(), 0u);
  EXPECT_EQ(parse_uint("18446744073709551615").value(), UINT64_MAX);
  for (const char* bad : {"", "-1", "+1", " 1", "1 ", "1x", "0x10", "18446744073709551616", "1.5"})
    EXPECT_FALSE(parse_uint(bad)) << bad;
}

TEST(Range, SingleRanges) {
  ByteRange r;
  EXPECT_EQ(parse_range("bytes=0-9", 100, r), RangeKind::satisfiable);
  EXPECT_EQ(r.first, 0u);
  EXPECT_EQ(r.last, 9u);
  EXPECT_EQ(parse_range("bytes=90-", 100, r), RangeKind::satisfiable);
  EXPECT_EQ(r.first, 90u);
  EXPECT_EQ(r.last, 99u);
  EXPECT_EQ(parse_range("bytes=-10", 100, r), RangeKind::satisfiable);
  EXPECT_EQ(r.first, 90u);
  EXPECT_EQ(parse_range("bytes=-1000", 100, r), RangeKind::satisfiable);
  EXPECT_EQ(r.first, 0u);
  EXPECT_EQ(parse_range("bytes=50-5000", 100, r), RangeKind::satisfiable);
  EXPECT_EQ(r.last, 99u);
  EXPECT_EQ(r.length(), 50u);
}

TEST(Range, UnsatisfiableAndIgnored) {
  ByteRange r;
  EXPECT_EQ(parse_range("bytes=100-", 100, r), RangeKind::unsatisfiable);
  EXPECT_EQ(parse_range("bytes=-0", 100, r), RangeKind::unsatisfiable);
  EXPECT_EQ(parse_range("bytes=0-", 0, r), RangeKind::unsatisfiable);
  for (const char* ignored : {"bytes=5-1", "bytes=0-1,5-6", "items=0-1", "bytes=a-b", "bytes=", "bytes=-", "0-1"})
    EXPECT_EQ(parse_range(ignored, 100, r), RangeKind::none) << ignored;
}

TEST(ETag, IfNoneMatchLists) {
  EXPECT_TRUE(etag_matches_any("\"abc\"", "\"abc\""));
  EXPECT_TRUE(etag_matches_any("W/\"abc\"", "\"abc\""));
  EXPECT_TRUE(etag_matches_any("\"x\", \"abc\"", "\"abc\""));
  EXPECT_TRUE(etag_matches_any("*", "\"abc\""));
  EXPECT_FALSE(etag_matches_any("\"abd\"", "\"abc\""));
  EXPECT_FALSE(etag_matches_any("abc", "\"abc\""));
  EXPECT_EQ(quoted_etag(0xabcull), "\"0000000000000abc\"");
}


TEST(HttpDate, ImfFixdate) { EXPECT_EQ(http_date(784111777), "Sun, 06 Nov 1994 08:49:37 GMT"); }

}  // namespace
