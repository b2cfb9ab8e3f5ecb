// `cfdtiles-preprocess dump OUT --region R --quantity Q --lod D [--flags]`: one tile of a
// dataset as text (z blocks, y rows, x columns), for golden tests and for users checking
// what the builder wrote.
#include <iostream>

#include "args.hpp"
#include "cfdtiles/tiler/tile_text.hpp"
#include "command.hpp"

namespace cfdtiles::cli {
namespace {

const char* kDescription =
    "Prints tile (R, Q, D) of dataset OUT decoded to float values: a header, then one block\n"
    "per z slice, one line per y row, x left to right; vector components joined by ','.";

void declare(Args& a) {
  a.positional("OUT", "the dataset directory")
      .value("region", "R", "the region index (required)")
      .value("quantity", "Q", "the quantity (required unless --flags)")
      .value("lod", "D", "the LoD (required)")
      .value("time", "T", "the time (a name of the manifest's times; default: the first)")
      .flag("flags", "print the region's _flags tile at that LoD instead (--quantity not needed)");
}

int run(const Args& a) {
  if (a.positionals().size() != 1) throw UsageError("expected the dataset directory OUT");
  const auto region = a.get_int("region");
  const auto lod = a.get_int("lod");
  if (!region || !lod) throw UsageError("--region and --lod are required");
  std::string quantity = a.get_or("quantity", "");
  if (a.flag("flags")) quantity = "_flags";
  if (quantity.empty()) throw UsageError("--quantity Q (or --flags) is required");
  std::string text, error;
  if (!build::dump_tile(a.positionals()[0], *region, quantity, static_cast<int>(*lod), text, error,
                        a.get_or("time", "")))
    throw std::runtime_error(error);
  std::cout << text;
  return 0;
}

const Registration reg{"dump", "print one tile of a dataset as text", kDescription, declare, run};

}  // namespace
}  // namespace cfdtiles::cli
