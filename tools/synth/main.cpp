// cfdtiles-synth: writes a synthetic OpenFOAM case (see --help and tools/synth/README.md).
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "case_writer.hpp"
#include "cfdtiles/cli_app.hpp"
#include "options.hpp"

int main(int argc, char** argv) {
  using namespace cfdtiles::synth;
  try {
    const Options o = parse_options(std::vector<std::string>(argv + 1, argv + argc));
    if (o.help) {
      std::fputs(usage_text().c_str(), stdout);
      return 0;
    }
    const CaseSummary s = write_case(o);
    std::printf(
        "cfdtiles-synth: %s: %lld cells, %lld points, %lld faces (%lld internal), %d processors, %d files, "
        "%llu bytes, %.2f s\n",
        o.out_dir.c_str(), static_cast<long long>(s.cells), static_cast<long long>(s.points),
        static_cast<long long>(s.faces), static_cast<long long>(s.internal_faces), s.processors, s.files,
        static_cast<unsigned long long>(s.bytes), s.seconds);
    return 0;
  } catch (const cfdtiles::cli::UsageError& e) {
    std::fprintf(stderr, "cfdtiles-synth: error: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {  // parameters that do not fit together (write_case)
    std::fprintf(stderr, "cfdtiles-synth: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cfdtiles-synth: error: %s\n", e.what());
    return 1;
  }
}
