// The tokenizer and the FoamFile header: tokens, comments, line numbers, numbers parsed in
// place across chunk refills, gzip transparency.
#include "scanner.hpp"

#include <gtest/gtest.h>

#include "cfdtiles/foam/case.hpp"
#include "dict.hpp"
#include "test_files.hpp"

namespace cfdtiles::foam {
namespace {

using testing::TempDir;
using testing::write_file;

TEST(Scanner, TokensCommentsAndLines) {
  TempDir d;
  write_file(d / "f", "word1 /* block\ncomment */ 12 -3.5e2 \"a \\\"q\\\" string\"\n// line comment\n(List<scalar>;)");
  Scanner sc(d / "f");
  Token t = sc.next();
  EXPECT_TRUE(t.is_word("word1"));
  t = sc.next();
  EXPECT_EQ(t.kind, Token::number);
  EXPECT_EQ(t.value, 12);
  EXPECT_EQ(t.line, 2);
  EXPECT_EQ(sc.next().value, -350);
  t = sc.next();
  EXPECT_EQ(t.kind, Token::string);
  EXPECT_EQ(t.text, "a \"q\" string");
  EXPECT_TRUE(sc.next().is('('));
  t = sc.next();
  EXPECT_TRUE(t.is_word("List<scalar>"));
  EXPECT_EQ(t.line, 4);
  EXPECT_TRUE(sc.next().is(';'));
  EXPECT_TRUE(sc.next().is(')'));
  EXPECT_EQ(sc.next().kind, Token::eof);
}

TEST(Scanner, NumbersAcrossChunkRefills) {
  // Well past the 128 KiB minimum buffer, so numbers straddle refills.
  TempDir d;
  std::string s;
  double expect = 0;
  for (int i = 0; i < 100000; ++i) {
    s += std::to_string(i) + ".5 ";
    expect += i + 0.5;
  }
  for (bool gz : {false, true}) {
    write_file(d / "n", s, gz);
    Scanner sc(gz ? d / "n.gz" : d / "n");
    double sum = 0, v = 0;
    int count = 0;
    while (sc.try_double(v)) {
      sum += v;
      ++count;
    }
    EXPECT_EQ(count, 100000);
    EXPECT_EQ(sum, expect);
    EXPECT_EQ(sc.peek(), -1);
  }
}

TEST(Scanner, SpecialValuesAndIntegers) {
  TempDir d;
  write_file(d / "f", "nan -inf 1e-320 42 4(");
  Scanner sc(d / "f");
  double v;
  ASSERT_TRUE(sc.try_double(v));
  EXPECT_TRUE(std::isnan(v));
  ASSERT_TRUE(sc.try_double(v));
  EXPECT_TRUE(std::isinf(v));
  ASSERT_TRUE(sc.try_double(v));
  EXPECT_GT(v, 0);  // a denormal, not an error
  int64_t i;
  ASSERT_TRUE(sc.try_int(i));
  EXPECT_EQ(i, 42);
  ASSERT_TRUE(sc.try_int(i));  // "4(" : the count of an inline list
  EXPECT_EQ(i, 4);
  EXPECT_EQ(sc.peek(), '(');
}

// read_int takes whole numbers written as doubles and refuses the rest with a FoamError; a
// value past int64 must not reach the (undefined) cast (fuzz_foam found 5.6e50 as a count).
TEST(Scanner, ReadIntAcceptsWholeDoublesAndRefusesHugeOnes) {
  TempDir d;
  write_file(d / "f", "12.0 1e3 5.55556e+50 -9.3e18 2.5 9223372036854775807");
  Scanner sc(d / "f");
  EXPECT_EQ(sc.read_int("a"), 12);
  EXPECT_EQ(sc.read_int("b"), 1000);
  for (const char* bad : {"5.55556e+50", "-9.3e18", "2.5"}) {
    try {
      sc.read_int("a count");
      ADD_FAILURE() << bad << " was read as an integer";
    } catch (const FoamError& e) {
      EXPECT_NE(std::string(e.what()).find("an integer (a count)"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(sc.read_int("max"), INT64_MAX);
}

TEST(Header, FormatClassArch) {
  TempDir d;
  write_file(d / "h",
             "FoamFile\n{\n version 2.0;\n format binary;\n class faceCompactList;\n"
             " arch \"LSB;label=64;scalar=32\";\n note \"nCells:8\";\n object faces;\n}\n8");
  Scanner sc(d / "h");
  FoamHeader h = read_header(sc);
  EXPECT_TRUE(h.present);
  EXPECT_TRUE(h.binary);
  EXPECT_EQ(h.cls, "faceCompactList");
  EXPECT_EQ(h.label_bytes, 8);
  EXPECT_EQ(h.scalar_bytes, 4);
  EXPECT_EQ(h.note, "nCells:8");
  EXPECT_EQ(sc.read_int("count"), 8);
}

TEST(Header, NoHeaderMeansAsciiAndNothingConsumed) {
  TempDir d;
  write_file(d / "h", "3(1 2 3)");
  Scanner sc(d / "h");
  FoamHeader h = read_header(sc);
  EXPECT_FALSE(h.present);
  EXPECT_FALSE(h.binary);
  EXPECT_EQ(sc.read_int("count"), 3);
}

TEST(Header, UnknownFormatAndBigEndianAreErrors) {
  TempDir d;
  write_file(d / "a", "FoamFile { format banana; class labelList; }");
  Scanner a(d / "a");
  try {
    read_header(a);
    FAIL();
  } catch (const FoamError& e) {
    EXPECT_NE(std::string(e.what()).find("format ascii or binary"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("banana"), std::string::npos) << e.what();
  }
  write_file(d / "b", "FoamFile { format binary; arch \"MSB;label=32;scalar=64\"; }");
  Scanner b(d / "b");
  EXPECT_THROW(read_header(b), FoamError);
}

TEST(Scanner, UnterminatedCommentIsAnErrorNotAHang) {
  TempDir d;
  write_file(d / "c", "FoamFile /* never closed\n\n");
  Scanner sc(d / "c");
  try {
    sc.next();
    sc.next();
    FAIL();
  } catch (const FoamError& e) {
    EXPECT_NE(std::string(e.what()).find(":1: expected '*/'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cfdtiles::foam
