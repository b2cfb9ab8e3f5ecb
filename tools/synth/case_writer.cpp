#include "case_writer.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "case_files.hpp"
#include "cfdtiles/work_team.hpp"
#include "grid.hpp"
#include "submesh.hpp"

namespace cfdtiles::synth {
namespace {

struct Job {
  std::string name;
  std::function<uint64_t()> run;
  int files = 1;  // how many files the job writes
};

// Runs jobs on `threads` threads (the caller's among them); after the first failure no job
// starts, and it is rethrown once the running ones ended.
void run_jobs(const std::vector<Job>& jobs, int threads, bool progress, CaseSummary& summary) {
  std::mutex mutex;
  const auto start = std::chrono::steady_clock::now();
  WorkTeam team(static_cast<unsigned>(std::max(1, threads)));
  team.for_each(jobs.size(), [&](size_t i, size_t) {
    const uint64_t bytes = jobs[i].run();
    std::lock_guard lock(mutex);
    summary.bytes += bytes;
    summary.files += jobs[i].files;
    if (progress) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::fprintf(stderr, "cfdtiles-synth: [%zu/%zu] %s (%.1f MB, %.1f s)\n", i + 1, jobs.size(), jobs[i].name.c_str(),
                   bytes / 1e6, s);
    }
  });
}

int64_t plane_cells(const Grid& g, int axis, int plane) {
  int64_t n = 0;
  const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
  std::array<int, 3> x{};
  x[axis] = plane;
  for (x[va] = 0; x[va] < g.n[va]; ++x[va])
    for (x[ua] = 0; x[ua] < g.n[ua]; ++x[ua]) {
      const CellState s = g.at(x[0], x[1], x[2]);
      n += s == CellState::kRefined ? 8 : s == CellState::kFluid ? 1 : 0;
    }
  return n;
}

// Slab boundaries along `axis` with about equal cell counts, every slab at least one plane thick.
std::vector<int> slab_bounds(const Grid& g, int axis, int nprocs) {
  const int n = g.n[axis];
  std::vector<int64_t> per_plane(n);
  int64_t total = 0;
  for (int p = 0; p < n; ++p) total += per_plane[p] = plane_cells(g, axis, p);
  std::vector<int> bounds{0};
  int64_t seen = 0;
  for (int p = 0; p + 1 < n; ++p) {
    seen += per_plane[p];
    const int started = static_cast<int>(bounds.size());  // slabs that have their first plane
    if (started == nprocs) break;
    const int planes_left = n - (p + 1), slabs_left = nprocs - started;
    if (seen * nprocs >= total * started || planes_left == slabs_left) bounds.push_back(p + 1);
  }
  bounds.push_back(n);
  return bounds;
}

std::unordered_set<int64_t> choose_nan_cells(const Grid& g, int64_t count, uint64_t seed) {
  std::unordered_set<int64_t> chosen;
  if (count == 0) return chosen;
  int64_t fluid = 0;
  for (CellState s : g.state) fluid += s != CellState::kRemoved;
  if (count > fluid)
    throw std::invalid_argument("--nan-cells " + std::to_string(count) + ": only " + std::to_string(fluid) +
                                " base cells are fluid");
  uint64_t s = seed ^ 0xA0761D6478BD642Full;
  while (static_cast<int64_t>(chosen.size()) < count) {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    const int64_t b = static_cast<int64_t>(z % g.state.size());
    if (g.state[b] != CellState::kRemoved) chosen.insert(b);
  }
  return chosen;
}

void prepare_dir(const Options& o) {
  const fs::path root(o.out_dir);
  std::error_code ec;
  if (fs::exists(root, ec) && !fs::is_directory(root, ec))
    throw std::invalid_argument(o.out_dir + ": exists and is not a directory");
  if (fs::exists(root, ec) && !fs::is_empty(root, ec)) {
    if (!o.force) throw std::invalid_argument(o.out_dir + ": directory is not empty (use --force to replace the case)");
    // Only what this tool writes, so that stale .gz and plain twins cannot mix.
    for (const auto& entry : fs::directory_iterator(root)) {
      const std::string name = entry.path().filename().string();
      double t = 0;
      const bool time_dir = std::from_chars(name.data(), name.data() + name.size(), t).ptr == name.data() + name.size();
      if (name == "system" || name.rfind("processor", 0) == 0 || time_dir) fs::remove_all(entry.path());
    }
    fs::remove_all(root / "constant" / "polyMesh");
  }
  fs::create_directories(root / "system", ec);
  if (ec) throw std::runtime_error(o.out_dir + ": cannot create directory: " + ec.message());
}

}  // namespace

CaseSummary write_case(const Options& o) {
  const auto start = std::chrono::steady_clock::now();
  const Grid grid = build_grid(o);
  const int nprocs = o.decompose > 1 ? o.decompose : 1;
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (grid.n[a] > grid.n[axis]) axis = a;
  if (nprocs > grid.n[axis])
    throw std::invalid_argument("--decompose " + std::to_string(nprocs) + ": only " + std::to_string(grid.n[axis]) +
                                " cell planes along the longest axis");
  const std::unordered_set<int64_t> nan_base = choose_nan_cells(grid, o.nan_cells, o.seed);
  const int threads = o.threads > 0 ? o.threads : std::max(1u, std::thread::hardware_concurrency());
  const bool progress = !o.quiet && grid.state.size() >= 500000;
  if (progress)
    std::fprintf(stderr, "cfdtiles-synth: %d x %d x %d base cells, numbering %d mesh(es)\n", grid.n[0], grid.n[1],
                 grid.n[2], nprocs);

  // Number every sub-mesh (in parallel when decomposed).
  std::vector<std::unique_ptr<SubMesh>> meshes(nprocs);
  {
    const std::vector<int> bounds = nprocs > 1 ? slab_bounds(grid, axis, nprocs) : std::vector<int>{0, grid.n[axis]};
    std::vector<Job> jobs;
    CaseSummary ignored;
    for (int p = 0; p < nprocs; ++p)
      jobs.push_back({"numbered processor " + std::to_string(p), [&, p] {
                        meshes[p] = std::make_unique<SubMesh>(grid, nprocs > 1 ? p : -1, nprocs, axis, bounds[p],
                                                              bounds[p + 1]);
                        return uint64_t{0};
                      }});
    run_jobs(jobs, threads, false, ignored);
  }
  if (progress)
    std::fprintf(stderr, "cfdtiles-synth: numbered in %.1f s, writing\n",
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  CaseSummary summary;
  summary.processors = nprocs > 1 ? nprocs : 0;
  for (const auto& m : meshes) {
    summary.cells += m->cells();
    summary.points += m->points();
    summary.faces += m->faces();
    summary.internal_faces += m->internal_faces();
    if (o.label_bits == 32) {
      const int64_t biggest = std::max({m->points(), m->cells(), m->faces() + 1, m->face_labels()});
      if (biggest > std::numeric_limits<int32_t>::max())
        throw std::invalid_argument("mesh too large for --label-bits 32 (" + std::to_string(biggest) +
                                    " labels); use --label-bits 64");
    }
  }

  prepare_dir(o);
  FoamFormat fmt;
  fmt.binary = o.binary;
  fmt.label_bytes = o.label_bits / 8;
  fmt.scalar_bytes = o.scalar_bits / 8;
  fmt.precision = o.precision;
  fmt.gzip = o.gzip;
  fmt.gzip_level = o.gzip_level;

  const fs::path root(o.out_dir);
  std::vector<Job> jobs;
  jobs.push_back({"system", [&] { return write_system(root, fmt, o.time, nprocs, axis); }, nprocs > 1 ? 4 : 3});
  for (int p = 0; p < nprocs; ++p) {
    const SubMesh& m = *meshes[p];
    const fs::path dir = nprocs > 1 ? root / ("processor" + std::to_string(p)) : root;
    const fs::path mesh_dir = dir / "constant" / "polyMesh";
    const fs::path zero_dir = dir / "0";
    fs::create_directories(mesh_dir);
    if (o.fields)
      for (int k = 0; k < o.times; ++k) fs::create_directories(dir / time_name(o, k));
    if (o.zero_dir) fs::create_directories(zero_dir);
    const std::string prefix = nprocs > 1 ? "processor" + std::to_string(p) + "/" : "";
    // The biggest files first, so that the pool stays busy until the end.
    jobs.push_back({prefix + "constant/polyMesh/faces", [&m, mesh_dir, fmt] { return write_faces(m, mesh_dir, fmt); }});
    jobs.push_back({prefix + "constant/polyMesh/{owner,neighbour}",
                    [&m, mesh_dir, fmt] { return write_owner_neighbour(m, mesh_dir, fmt); }, 2});
    jobs.push_back(
        {prefix + "constant/polyMesh/points", [&m, mesh_dir, fmt] { return write_points(m, mesh_dir, fmt); }});
    jobs.push_back(
        {prefix + "constant/polyMesh/boundary", [&m, mesh_dir, fmt] { return write_boundary(m, mesh_dir, fmt); }});
    for (int k = 0; o.fields && k < o.times; ++k) {
      const std::string time = time_name(o, k);
      const fs::path time_dir = dir / time;
      jobs.push_back(
          {prefix + time + "/U", [&m, time_dir, time, k, fmt] { return write_velocity(m, time_dir, time, k, fmt); }});
      jobs.push_back({prefix + time + "/p", [&m, time_dir, time, k, fmt, &nan_base] {
                        return write_pressure(m, time_dir, time, k, fmt, nan_base);
                      }});
    }
    if (o.zero_dir)
      jobs.push_back({prefix + "0/{p,U}", [&m, zero_dir, fmt] { return write_uniform_fields(m, zero_dir, fmt); }, 2});
  }
  if (nprocs > 1) fs::create_directories(root / "constant");
  run_jobs(jobs, threads, progress, summary);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace cfdtiles::synth
