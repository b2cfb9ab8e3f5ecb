#pragma once
// A subcommand's command line: it declares its positionals, valued options and flags on the
// CLI11 app (cfdtiles/cli_app.hpp: `--name value`, `--name=value`, generated --help), then
// reads them typed. Malformed numbers and sizes are UsageErrors naming the option.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "cfdtiles/cli_app.hpp"

namespace cfdtiles::cli {

class Args {
 public:
  explicit Args(CLI::App& app) : app_(app) {}
  Args(const Args&) = delete;
  Args& operator=(const Args&) = delete;

  // Declarations, in the order --help lists them. A positional named "OUT..." takes the rest.
  Args& positional(const std::string& name, const std::string& help, bool required = true);
  // `value_name` shows in --help ("--region-size M"); `short_name` is a one-letter alias ("o").
  Args& value(const std::string& name, const std::string& value_name, const std::string& help,
              const std::string& short_name = "");
  Args& flag(const std::string& name, const std::string& help);

  // The positionals given, in declaration order.
  std::vector<std::string> positionals() const;
  bool flag(const std::string& name) const;
  std::optional<std::string> get(const std::string& name) const;
  std::string get_or(const std::string& name, const std::string& fallback) const;
  // Numbers parsed with std::from_chars; the whole token must be a finite number.
  std::optional<double> get_double(const std::string& name) const;
  std::optional<int64_t> get_int(const std::string& name) const;
  // Byte sizes: 512M, 2G, 64k, 1GiB, 1000 (cfdtiles/byte_size.hpp).
  std::optional<uint64_t> get_bytes(const std::string& name) const;
  // Comma-separated lists: --fields p,U
  std::vector<std::string> get_list(const std::string& name) const;

 private:
  const CLI::Option& option(const std::string& name) const;

  CLI::App& app_;
  std::vector<std::string> positional_names_;
  // CLI11 writes into these; std::map keeps their addresses fixed.
  std::map<std::string, std::string> positional_values_;
  std::vector<std::string> rest_;  // the "NAME..." positional
  std::map<std::string, std::string> values_;
};

double parse_double(const std::string& option, const std::string& text);
int64_t parse_int(const std::string& option, const std::string& text);

}  // namespace cfdtiles::cli
