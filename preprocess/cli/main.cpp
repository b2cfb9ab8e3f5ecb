// cfdtiles-preprocess: turns an OpenFOAM case into a dataset of LoD tiles.
// The only place that catches exceptions: they become a message on stderr and an exit code
// (0 ok, 1 error in the data or the environment, 2 usage error).
#include <malloc.h>

#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "command.hpp"

namespace cfdtiles::cli {
std::map<std::string, Command>& registry() {
  static std::map<std::string, Command> commands;
  return commands;
}
}  // namespace cfdtiles::cli

namespace {
void print_overview(std::ostream& out) {
  out << "usage: cfdtiles-preprocess <command> [options]\n\ncommands:\n";
  for (const auto& [name, cmd] : cfdtiles::cli::registry()) out << "  " << name << "  " << cmd.summary << "\n";
  out << "\n`cfdtiles-preprocess <command> --help` (or `help <command>`) shows a command's options.\n";
}

// The command's CLI11 app: its description, then the options `declare` puts on it.
struct CommandLine {
  CLI::App app;
  cfdtiles::cli::Args args{app};
  CommandLine(const std::string& name, const cfdtiles::cli::Command& cmd)
      : app(cmd.summary + ".\n\n" + cmd.description, "cfdtiles-preprocess " + name) {
    cfdtiles::cli::configure(app);
    cmd.declare(args);
  }
};
}  // namespace

int main(int argc, char** argv) {
  using namespace cfdtiles::cli;
  // The builder allocates and frees per-region arrays of a few MB hundreds of times. glibc
  // would hand each one back to the kernel (munmap or heap trim) and fault it in afresh for the
  // next region: 60% of the page faults and a third of the CPU time of a build. Keeping freed
  // memory for reuse costs ~1 MiB of peak RSS (bench/tiler measures both).
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    print_overview(std::cout);
    return args.empty() ? 2 : 0;
  }
  if (args[0] == "help") {
    if (args.size() > 1 && registry().count(args[1])) {
      CommandLine line(args[1], registry()[args[1]]);
      std::cout << line.app.help();
      return 0;
    }
    print_overview(std::cout);
    return 0;
  }
  auto it = registry().find(args[0]);
  if (it == registry().end()) {
    std::cerr << "cfdtiles-preprocess: unknown command '" << args[0] << "'\n";
    print_overview(std::cerr);
    return 2;
  }
  const std::string& name = it->first;
  try {
    CommandLine line(name, it->second);
    if (!parse(line.app, std::vector<std::string>(args.begin() + 1, args.end()))) {
      std::cout << line.app.help();
      return 0;
    }
    return it->second.run(line.args);
  } catch (const UsageError& e) {
    std::cerr << "cfdtiles-preprocess " << name << ": " << e.what() << "\n"
              << "`cfdtiles-preprocess " << name << " --help` lists the options.\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "cfdtiles-preprocess " << name << ": error: " << e.what() << "\n";
    return 1;
  }
}
