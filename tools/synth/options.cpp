#include "options.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string_view>

namespace cfdtiles::synth {
namespace {

[[noreturn]] void bad(const std::string& option, const std::string& what) {
  throw std::invalid_argument("option " + option + ": " + what);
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

Options parse_options(const std::vector<std::string>& args) {
  Options o;
  std::vector<std::string> positional;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) bad(a, "needs a value");
      return args[++i];
    };
    if (a == "-h" || a == "--help") {
      o.help = true;
    } else if (a == "--cells") {
      o.cells = parse_tuple<int, 3>(a, value());
    } else if (a == "--target-cells") {
      o.target_cells = parse_number<int64_t>(a, value());
    } else if (a == "--origin") {
      o.origin = parse_tuple<double, 3>(a, value());
    } else if (a == "--size") {
      o.size = parse_tuple<double, 3>(a, value());
    } else if (a == "--grading") {
      o.grading = parse_tuple<double, 3>(a, value());
    } else if (a == "--offset") {
      o.offset = parse_tuple<double, 3>(a, value());
    } else if (a == "--buildings") {
      o.buildings = parse_number<int>(a, value());
    } else if (a == "--seed") {
      o.seed = parse_number<uint64_t>(a, value());
    } else if (a == "--refine-box") {
      const std::string& v = value();
      if (v == "auto") {
        // Resolved against the domain in build_grid.
        o.refine_auto = true;
      } else {
        o.refine_box = parse_tuple<double, 6>(a, v);
        o.refine_auto = false;
      }
    } else if (a == "--format") {
      const std::string& v = value();
      if (v != "ascii" && v != "binary") bad(a, "expected ascii or binary, got '" + v + "'");
      o.binary = v == "binary";
    } else if (a == "--label-bits") {
      o.label_bits = parse_number<int>(a, value());
      if (o.label_bits != 32 && o.label_bits != 64) bad(a, "expected 32 or 64");
    } else if (a == "--scalar-bits") {
      o.scalar_bits = parse_number<int>(a, value());
      if (o.scalar_bits != 32 && o.scalar_bits != 64) bad(a, "expected 32 or 64");
    } else if (a == "--precision") {
      o.precision = parse_number<int>(a, value());
      if (o.precision < 1 || o.precision > 17) bad(a, "expected 1..17 significant digits");
    } else if (a == "--gzip") {
      o.gzip = true;
    } else if (a == "--gzip-level") {
      o.gzip = true;
      o.gzip_level = parse_number<int>(a, value());
      if (o.gzip_level < 1 || o.gzip_level > 9) bad(a, "expected 1..9");
    } else if (a == "--decompose") {
      o.decompose = parse_number<int>(a, value());
      if (o.decompose < 1) bad(a, "expected a processor count >= 1");
    } else if (a == "--time") {
      o.time = value();
      double t = 0;
      auto [ptr, ec] = std::from_chars(o.time.data(), o.time.data() + o.time.size(), t);
      if (ec != std::errc{} || ptr != o.time.data() + o.time.size() || !std::isfinite(t) || t < 0)
        bad(a, "expected a non-negative time such as 1, 0.5 or 400, got '" + o.time + "'");
    } else if (a == "--times") {
      o.times = parse_number<int>(a, value());
      if (o.times < 1 || o.times > 10000) bad(a, "expected a count of times 1..10000");
    } else if (a == "--zero-dir") {
      o.zero_dir = true;
    } else if (a == "--no-fields") {
      o.fields = false;
    } else if (a == "--nan-cells") {
      o.nan_cells = parse_number<int64_t>(a, value());
      if (o.nan_cells < 0) bad(a, "expected a count >= 0");
    } else if (a == "--threads") {
      o.threads = parse_number<int>(a, value());
      if (o.threads < 1) bad(a, "expected >= 1");
    } else if (a == "--force") {
      o.force = true;
    } else if (a == "-q" || a == "--quiet") {
      o.quiet = true;
    } else if (!a.empty() && a[0] == '-') {
      throw std::invalid_argument("unknown option '" + a + "' (see --help)");
    } else {
      positional.push_back(a);
    }
  }
  if (o.help) return o;
  if (positional.size() != 1) throw std::invalid_argument("expected exactly one output case directory (see --help)");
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
  return R"(cfdtiles-synth: write a synthetic OpenFOAM (v1912 format) case of any size.

usage: cfdtiles-synth CASE_DIR [options]

Geometry
  --cells NX,NY,NZ        base hex resolution (default 20,16,10)
  --target-cells N        choose NX,NY,NZ proportional to --size with NX*NY*NZ ~ N (overrides --cells)
  --origin X,Y,Z          lower corner of the box (default 0,0,0)
  --size LX,LY,LZ         box lengths (default 200,160,100)
  --grading GX,GY,GZ      geometric grading: last/first cell size ratio per axis (default 1,1,1)
  --buildings K           cut K block buildings (removed cells) standing on the ground, placed from --seed;
                          their faces form the wall patch 'buildings' (default 0)
  --seed S                seed for building placement and --nan-cells (default 1)
  --refine-box X0,Y0,Z0,X1,Y1,Z1 | auto
                          split every base cell whose centre lies in the box (--origin frame) 2x2x2, like
                          snappyHexMesh level 1; coarse neighbours become polyhedra with split faces and
                          hanging nodes. 'auto' = middle third in x and y, lower half in z.
  --offset X,Y,Z          add this to every coordinate (e.g. UTM-sized 5e5,5.7e6,0)
Patches: inlet (x min), outlet (x max), sides (y min and max), top (z max): patch; ground (z min),
buildings: wall; with --decompose also procBoundaryAtoB: processor.

Format
  --format ascii|binary   (default binary)
  --label-bits 32|64      binary label width (default 32)
  --scalar-bits 32|64     binary scalar width; 32 also rounds ASCII values to float (default 64)
  --precision P           ASCII significant digits (default: shortest exact round-trip)
  --gzip                  compress every file (name.gz); --gzip-level L (1..9, default 1)
  --decompose N           write processor0..N-1 (slabs along the axis with most cells), like decomposePar

Fields
  --time T                time directory of p and U (default 1)
  --times N               write N time directories T, T+1, ..., T+N-1, each with its own p and U (the
                          pattern moves and the wind grows from one to the next; default 1)
  --zero-dir              also write 0/ with uniform p 0 and U (0 0 0)
  --no-fields             mesh only
  --nan-cells K           put NaN into p of K cells chosen from --seed (written 'nan' in ASCII, as OpenFOAM
                          writes a diverged field; OpenFOAM itself refuses to read such files back)
  Analytic fields at each cell centroid, xi=(x-ox)/LX, eta=(y-oy)/LY, zeta=(z-oz)/LZ with o = origin+offset:
    p  = sin(2 pi xi) cos(2 pi eta) + zeta
    U  = (10 max(zeta,0)^0.25,  cos(2 pi xi) sin(2 pi eta),  0.5 sin(pi xi) sin(pi zeta))
  at the k-th time (k = 0 first) xi - k/10 replaces xi in p and Uy, and Ux is scaled by 1 + k/20.
  (see tools/synth/analytic.hpp). All patches are zeroGradient; processor patches carry face-centre values.

Other
  --threads N             files written in parallel (default: all cores)
  --force                 replace the mesh, system, time and processor folders of an existing CASE_DIR
  -q, --quiet             no progress on stderr
  -h, --help              this text
Prints one summary line (cells, points, faces, bytes) on stdout; exits non-zero on bad parameters.
)";
}

}  // namespace cfdtiles::synth
