#pragma once
// A small, strict argument parser shared by the subcommands: `--name value`, `--name=value`,
// boolean `--flag`, and positionals. Unknown options and malformed numbers are UsageErrors
// naming the option.
#include <cstdint>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

namespace cfdtiles::cli {

class Args {
 public:
  // valued: options that take a value; flags: boolean options. Both without the leading "--".
  Args(std::span<const std::string> argv, std::set<std::string> valued, std::set<std::string> flags);

  const std::vector<std::string>& positionals() const { return positionals_; }
  bool flag(const std::string& name) const;
  std::optional<std::string> get(const std::string& name) const;
  std::string get_or(const std::string& name, const std::string& fallback) const;
  // Numbers parsed with std::from_chars; the whole token must be a finite number.
  std::optional<double> get_double(const std::string& name) const;
  std::optional<int64_t> get_int(const std::string& name) const;
  // Byte sizes: 512M, 2G, 64k, 1000 (binary multiples).
  std::optional<uint64_t> get_bytes(const std::string& name) const;
  // Comma-separated lists: --fields p,U
  std::vector<std::string> get_list(const std::string& name) const;

 private:
  std::vector<std::string> positionals_;
  std::vector<std::pair<std::string, std::string>> values_;
  std::set<std::string> flags_set_;
};

double parse_double(const std::string& option, const std::string& text);
int64_t parse_int(const std::string& option, const std::string& text);
uint64_t parse_bytes(const std::string& option, const std::string& text);

}  // namespace cfdtiles::cli
