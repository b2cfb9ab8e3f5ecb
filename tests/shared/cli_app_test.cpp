// The command-line conventions every command shares (cfdtiles/cli_app.hpp, byte_size.hpp),
// and a file round trip through the fd helpers (cfdtiles/fd_io.hpp).
#include "cfdtiles/cli_app.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <string>
#include <vector>

#include "cfdtiles/byte_size.hpp"
#include "cfdtiles/fd_io.hpp"
#include "temp_dir.hpp"

namespace {

using cfdtiles::cli::UsageError;

struct Line {
  CLI::App app{"test", "tool"};
  std::string name;
  uint64_t bytes = 7;
  std::vector<std::string> many;
  Line() {
    cfdtiles::cli::configure(app);
    app.add_option("--name", name);
    app.add_flag("--force");
    cfdtiles::cli::add_byte_size(app, "cache", bytes, "a size");
    app.add_option("--data", many)
        ->expected(1)
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  }
  bool parse(const std::vector<std::string>& args) { return cfdtiles::cli::parse(app, args); }
};

std::string usage_error(const std::vector<std::string>& args) {
  Line l;
  try {
    l.parse(args);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(ByteSize, PowersOf1024WithOptionalByteSuffix) {
  EXPECT_EQ(cfdtiles::parse_byte_size("512M").value(), 512ull << 20);
  EXPECT_EQ(cfdtiles::parse_byte_size("1GiB").value(), 1ull << 30);
  EXPECT_EQ(cfdtiles::parse_byte_size("64kB").value(), 64ull << 10);
  EXPECT_EQ(cfdtiles::parse_byte_size("2T").value(), 2ull << 40);
  EXPECT_EQ(cfdtiles::parse_byte_size("1000").value(), 1000u);
  EXPECT_EQ(cfdtiles::parse_byte_size("1000B").value(), 1000u);
  for (const char* bad : {"", "G", "1.5G", "-1M", "1Gb", "1 G", "16777216T"})
    EXPECT_FALSE(cfdtiles::parse_byte_size(bad)) << bad;
}

TEST(CliApp, BothSpellingsAndTheLastRepeatWins) {
  Line a, b, c;
  ASSERT_TRUE(a.parse({"--name", "x", "--cache", "2G", "--force"}));
  ASSERT_TRUE(b.parse({"--name=x", "--cache=2G", "--force"}));
  ASSERT_TRUE(c.parse({"--name", "y", "--name=x", "--cache", "1M", "--cache=2G", "--force"}));
  for (const Line* l : {&a, &b, &c}) {
    EXPECT_EQ(l->name, "x");
    EXPECT_EQ(l->bytes, 2ull << 30);
    EXPECT_EQ(l->app.count("--force"), 1u);
  }
  Line d;
  ASSERT_TRUE(d.parse({"--data", "a", "--data=b", "--data", "c"}));
  EXPECT_EQ(d.many, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(d.bytes, 7u);  // absent: kept
}

TEST(CliApp, BadArgumentsAreUsageErrorsNamingThem) {
  EXPECT_EQ(usage_error({"--colour", "red"}), "unknown option --colour");
  EXPECT_EQ(usage_error({"--colour=red"}), "unknown option --colour");
  EXPECT_EQ(usage_error({"stray"}), "unexpected argument 'stray'");
  EXPECT_EQ(usage_error({"--data", "a", "stray"}), "unexpected argument 'stray'");
  EXPECT_EQ(usage_error({"--cache", "1X"}), "option --cache: '1X' is not a size (e.g. 512M, 2G, 1GiB)");
  EXPECT_NE(usage_error({"--name"}).find("--name"), std::string::npos);
}

TEST(CliApp, HelpIsGeneratedFromTheDeclarations) {
  Line l;
  EXPECT_FALSE(l.parse({"--help"}));
  const std::string help = l.app.help();
  EXPECT_NE(help.find("--cache SIZE"), std::string::npos) << help;
  EXPECT_NE(help.find("a size"), std::string::npos) << help;
}

TEST(FdIo, WholeBuffersAndTheEndOfTheFile) {
  cfdtiles::test::TempDir tmp("fd-io");
  const std::string path = (tmp.path() / "f").string();
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC, 0644);
  ASSERT_GE(fd, 0);
  std::vector<char> data(3 << 20);
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<char>(i * 7);
  EXPECT_TRUE(cfdtiles::fd_io::write_full(fd, data.data(), data.size()).ok());
  EXPECT_TRUE(cfdtiles::fd_io::pwrite_full(fd, "xyz", 3, 10).ok());
  std::vector<char> back(data.size() + 100);
  const auto r = cfdtiles::fd_io::pread_full(fd, back.data(), back.size(), 0);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.bytes, data.size());  // the end of the file: short, no error
  data[10] = 'x', data[11] = 'y', data[12] = 'z';
  EXPECT_TRUE(std::equal(data.begin(), data.end(), back.begin()));
  ::close(fd);
  const auto closed = cfdtiles::fd_io::read_full(fd, back.data(), 1);
  EXPECT_EQ(closed.error, EBADF);
}

}  // namespace
