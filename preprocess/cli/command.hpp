#pragma once
// Subcommands of cfdtiles-preprocess. Each cmd_<name>.cpp defines one with
//   static const cfdtiles::cli::Registration reg{"name", "one-line summary", usage, run};
// main() dispatches on argv[1]. A command throws on error (UsageError → exit 2, anything else
// → exit 1); only main() catches.
#include <functional>
#include <map>
#include <span>
#include <stdexcept>
#include <string>

namespace cfdtiles::cli {

// Wrong or missing arguments: main() prints the message and the command's usage, exit 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Command {
  std::string summary;
  std::string usage;  // full help text, printed by `cfdtiles-preprocess help <name>`
  std::function<int(std::span<const std::string> args)> run;  // args exclude the command name
};

std::map<std::string, Command>& registry();

struct Registration {
  Registration(const std::string& name, std::string summary, std::string usage,
               std::function<int(std::span<const std::string>)> run) {
    registry()[name] = Command{std::move(summary), std::move(usage), std::move(run)};
  }
};

}  // namespace cfdtiles::cli
