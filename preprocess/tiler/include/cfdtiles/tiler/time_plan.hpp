#pragma once
// Which times and fields a build reads: from --time/--times, --fields and
// --skip-incomplete-times, and with --append from the dataset being extended. Checks what
// would otherwise fail (or silently go wrong) half-way: every chosen field at every chosen
// time in every piece, with the same class, and a mesh that does not change with time. The
// fields checked are those the quantities read (U for vorticity).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cfdtiles/foam/case.hpp"
#include "cfdtiles/foam/quantities.hpp"

namespace cfdtiles::build {

struct TimeRequest {
  std::string selection = "latest";  // a Case::select_times() selection (--time T is "T")
  bool selection_given = false;      // --time or --times on the command line
  std::vector<std::string> fields;   // --fields (quantity names); empty: every buildable field of the first time
  std::optional<std::string> grad_scheme;  // --grad-scheme
  bool skip_incomplete = false;      // --skip-incomplete-times
  // --append: the dataset's times; only later times are added ("all" when no selection is given).
  std::optional<std::vector<std::string>> existing;
};

struct TimePlan {
  std::vector<std::string> times;  // to build, numeric order
  // The quantities, resolved at the first time; every time has the fields they read.
  std::unique_ptr<foam::Quantities> quantities;
  std::vector<std::string> skipped;     // incomplete times left out, each "T (why)"
  std::vector<std::string> before_end;  // --append: times not in the dataset but before its last one
};

// Throws (FoamError, std::runtime_error) naming the time, the field and the file.
TimePlan plan_times(const foam::Case& c, const TimeRequest& request);

}  // namespace cfdtiles::build
