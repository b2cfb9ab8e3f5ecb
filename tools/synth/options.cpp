#include "options.hpp"

#include <charconv>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string_view>

#include "cfdtiles/cli_app.hpp"

namespace cfdtiles::synth {
namespace {

[[noreturn]] void bad(const std::string& option, const std::string& what) {
  throw cli::UsageError("option " + option + ": " + what);
}

template <class T>
T parse_number(const std::string& option, std::string_view text) {
  T value{};
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc{} || ptr != end) bad(option, "expected a number, got '" + std::string(text) + "'");
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(value)) bad(option, "expected a finite number, got '" + std::string(text) + "'");
  }
  return value;
}

template <class T, size_t N>
std::array<T, N> parse_tuple(const std::string& option, const std::string& text) {
  std::array<T, N> out{};
  size_t start = 0;
  for (size_t i = 0; i < N; ++i) {
    const size_t comma = text.find(',', start);
    const bool last = i + 1 == N;
    if (last != (comma == std::string::npos)) bad(option, "expected " + std::to_string(N) + " comma-separated values");
    const size_t stop = last ? text.size() : comma;
    out[i] = parse_number<T>(option, std::string_view(text).substr(start, stop - start));
    start = stop + 1;
  }
  return out;
}

}  // namespace

namespace {

// --name VALUE, handed to `take` (which throws naming the option) when given.
void add(CLI::App& app, const std::string& spec, const std::string& type, const std::string& help,
         std::function<void(const std::string& option, const std::string& value)> take, const std::string& group) {
  const std::string option = spec.substr(spec.rfind(',') + 1);
  app.add_option_function<std::string>(
         spec, [option, accept = std::move(take)](const std::string& v) { accept(option, v); }, help)
      ->type_name(type)
      ->group(group);
}

template <class T>
std::function<void(const std::string&, const std::string&)> number_into(T& out) {
  return [&out](const std::string& option, const std::string& v) { out = parse_number<T>(option, v); };
}

// A number that must pass `ok`; otherwise "option --name: what".
template <class T>
std::function<void(const std::string&, const std::string&)> checked_into(T& out, bool (*ok)(T), const char* what) {
  return [&out, ok, what](const std::string& option, const std::string& v) {
    out = parse_number<T>(option, v);
    if (!ok(out)) bad(option, what);
  };
}

template <class T, size_t N>
std::function<void(const std::string&, const std::string&)> tuple_into(std::array<T, N>& out) {
  return [&out](const std::string& option, const std::string& v) { out = parse_tuple<T, N>(option, v); };
}

std::string usage_footer() {
  return R"(Patches: inlet (x min), outlet (x max), sides (y min and max), top (z max): patch; ground (z min),
buildings: wall; with --decompose also procBoundaryAtoB: processor.

Analytic fields at each cell centroid, xi=(x-ox)/LX, eta=(y-oy)/LY, zeta=(z-oz)/LZ with o = origin+offset:
  p  = sin(2 pi xi) cos(2 pi eta) + zeta
  U  = (10 max(zeta,0)^0.25,  cos(2 pi xi) sin(2 pi eta),  0.5 sin(pi xi) sin(pi zeta))
at the k-th time (k = 0 first) xi - k/10 replaces xi in p and Uy, and Ux is scaled by 1 + k/20.
(see tools/synth/analytic.hpp). All patches are zeroGradient; processor patches carry face-centre values.

Prints one summary line (cells, points, faces, bytes) on stdout; exits non-zero on bad parameters.)";
}

void declare(CLI::App& app, Options& o, std::vector<std::string>& positional) {
  cli::configure(app);
  app.footer(usage_footer());
  app.add_option("CASE_DIR", positional, "the case directory to write")->expected(1);
  const std::string geometry = "Geometry", format = "Format", fields = "Fields", other = "Other";
  add(app, "--cells", "NX,NY,NZ", "base hex resolution (default 20,16,10)", tuple_into(o.cells), geometry);
  add(
      app, "--target-cells", "N", "choose NX,NY,NZ proportional to --size with NX*NY*NZ ~ N (overrides --cells)",
      [&o](const std::string& option, const std::string& v) { o.target_cells = parse_number<int64_t>(option, v); },
      geometry);
  add(app, "--origin", "X,Y,Z", "lower corner of the box (default 0,0,0)", tuple_into(o.origin), geometry);
  add(app, "--size", "LX,LY,LZ", "box lengths (default 200,160,100)", tuple_into(o.size), geometry);
  add(app, "--grading", "GX,GY,GZ", "geometric grading: last/first cell size ratio per axis (default 1,1,1)",
      tuple_into(o.grading), geometry);
  add(app, "--buildings", "K",
      "cut K block buildings (removed cells) standing on the ground, placed from --seed; their faces form the "
      "wall patch 'buildings' (default 0)",
      number_into(o.buildings), geometry);
  add(app, "--seed", "S", "seed for building placement and --nan-cells (default 1)", number_into(o.seed), geometry);
  add(
      app, "--refine-box", "X0,Y0,Z0,X1,Y1,Z1|auto",
      "split every base cell whose centre lies in the box (--origin frame) 2x2x2, like snappyHexMesh level 1; "
      "coarse neighbours become polyhedra with split faces and hanging nodes. 'auto' = middle third in x and y, "
      "lower half in z.",
      [&o](const std::string& option, const std::string& v) {
        if (v == "auto") {
          o.refine_auto = true;  // resolved against the domain in build_grid
        } else {
          o.refine_box = parse_tuple<double, 6>(option, v);
          o.refine_auto = false;
        }
      },
      geometry);
  add(app, "--offset", "X,Y,Z", "add this to every coordinate (e.g. UTM-sized 5e5,5.7e6,0)", tuple_into(o.offset),
      geometry);

  add(
      app, "--format", "ascii|binary", "(default binary)",
      [&o](const std::string& option, const std::string& v) {
        if (v != "ascii" && v != "binary") bad(option, "expected ascii or binary, got '" + v + "'");
        o.binary = v == "binary";
      },
      format);
  add(app, "--label-bits", "32|64", "binary label width (default 32)",
      checked_into<int>(
          o.label_bits, [](int v) { return v == 32 || v == 64; }, "expected 32 or 64"),
      format);
  add(app, "--scalar-bits", "32|64", "binary scalar width; 32 also rounds ASCII values to float (default 64)",
      checked_into<int>(
          o.scalar_bits, [](int v) { return v == 32 || v == 64; }, "expected 32 or 64"),
      format);
  add(app, "--precision", "P", "ASCII significant digits (default: shortest exact round-trip)",
      checked_into<int>(
          o.precision, [](int v) { return v >= 1 && v <= 17; }, "expected 1..17 significant digits"),
      format);
  app.add_flag("--gzip", o.gzip, "compress every file (name.gz)")->group(format);
  add(
      app, "--gzip-level", "L", "gzip level 1..9 (default 1; implies --gzip)",
      [&o](const std::string& option, const std::string& v) {
        o.gzip = true;
        o.gzip_level = parse_number<int>(option, v);
        if (o.gzip_level < 1 || o.gzip_level > 9) bad(option, "expected 1..9");
      },
      format);
  add(app, "--decompose", "N", "write processor0..N-1 (slabs along the axis with most cells), like decomposePar",
      checked_into<int>(
          o.decompose, [](int v) { return v >= 1; }, "expected a processor count >= 1"),
      format);

  add(
      app, "--time", "T", "time directory of p and U (default 1)",
      [&o](const std::string& option, const std::string& v) {
        o.time = v;
        double t = 0;
        auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), t);
        if (ec != std::errc{} || ptr != v.data() + v.size() || !std::isfinite(t) || t < 0)
          bad(option, "expected a non-negative time such as 1, 0.5 or 400, got '" + v + "'");
      },
      fields);
  add(app, "--times", "N",
      "write N time directories T, T+1, ..., T+N-1, each with its own p and U (the pattern moves and the wind "
      "grows from one to the next; default 1)",
      checked_into<int>(
          o.times, [](int v) { return v >= 1 && v <= 10000; }, "expected a count of times 1..10000"),
      fields);
  app.add_flag("--zero-dir", o.zero_dir, "also write 0/ with uniform p 0 and U (0 0 0)")->group(fields);
  app.add_flag_callback(
         "--no-fields", [&o] { o.fields = false; }, "mesh only")
      ->group(fields);
  add(app, "--nan-cells", "K",
      "put NaN into p of K cells chosen from --seed (written 'nan' in ASCII, as OpenFOAM writes a diverged "
      "field; OpenFOAM itself refuses to read such files back)",
      checked_into<int64_t>(
          o.nan_cells, [](int64_t v) { return v >= 0; }, "expected a count >= 0"),
      fields);

  add(app, "--threads", "N", "files written in parallel (default: all cores)",
      checked_into<int>(
          o.threads, [](int v) { return v >= 1; }, "expected >= 1"),
      other);
  app.add_flag("--force", o.force, "replace the mesh, system, time and processor folders of an existing CASE_DIR")
      ->group(other);
  app.add_flag("-q,--quiet", o.quiet, "no progress on stderr")->group(other);
}

CLI::App make_app() {
  return CLI::App("cfdtiles-synth: write a synthetic OpenFOAM (v1912 format) case of any size.", "cfdtiles-synth");
}

}  // namespace

Options parse_options(const std::vector<std::string>& args) {
  Options o;
  std::vector<std::string> positional;
  CLI::App app = make_app();
  declare(app, o, positional);
  if (!cli::parse(app, args)) {
    o.help = true;
    return o;
  }
  if (positional.size() != 1) throw cli::UsageError("expected exactly one output case directory (see --help)");
  o.out_dir = positional[0];
  for (int a = 0; a < 3; ++a) {
    if (o.cells[a] < 1) bad("--cells", "each count must be >= 1");
    if (!(o.size[a] > 0)) bad("--size", "each length must be > 0");
    if (!(o.grading[a] > 0)) bad("--grading", "each ratio must be > 0");
  }
  if (o.target_cells && *o.target_cells < 1) bad("--target-cells", "expected >= 1");
  if (o.buildings < 0) bad("--buildings", "expected a count >= 0");
  if (o.nan_cells > 0 && !o.fields) bad("--nan-cells", "needs fields (remove --no-fields)");
  if (o.time == "0" && o.zero_dir) bad("--zero-dir", "the time directory is already 0");
  if (o.times > 1 && !o.fields) bad("--times", "needs fields (remove --no-fields)");
  return o;
}

std::string time_name(const Options& o, int k) {
  if (k == 0) return o.time;
  double t = 0;
  std::from_chars(o.time.data(), o.time.data() + o.time.size(), t);
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, t + k);
  return std::string(buf, r.ptr);
}

std::string usage_text() {
  Options o;
  std::vector<std::string> positional;
  CLI::App app = make_app();
  declare(app, o, positional);
  return app.help();
}

}  // namespace cfdtiles::synth
