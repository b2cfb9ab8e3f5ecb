#pragma once
// Subcommands of cfdtiles-preprocess. Each cmd_<name>.cpp defines one with
//   static const cfdtiles::cli::Registration reg{"name", "one-line summary", description, declare, run};
// main() dispatches on argv[1], lets `declare` put the command's options on a CLI11 app
// (which parses them and generates `--help`), then calls `run`. A command throws on error
// (UsageError → exit 2, anything else → exit 1); only main() catches.
#include <functional>
#include <map>
#include <string>

#include "args.hpp"

namespace cfdtiles::cli {

struct Command {
  std::string summary;      // one line, in `cfdtiles-preprocess --help`
  std::string description;  // the paragraph above the options in `cfdtiles-preprocess NAME --help`
  std::function<void(Args&)> declare;
  std::function<int(const Args&)> run;
};

std::map<std::string, Command>& registry();

struct Registration {
  Registration(const std::string& name, std::string summary, std::string description,
               std::function<void(Args&)> declare, std::function<int(const Args&)> run) {
    registry()[name] = Command{std::move(summary), std::move(description), std::move(declare), std::move(run)};
  }
};

}  // namespace cfdtiles::cli
