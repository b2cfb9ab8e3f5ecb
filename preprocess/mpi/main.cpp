// cfdtiles-preprocess-mpi: the distributed `build` (distributed_build.hpp), started by mpirun:
//   mpirun -np N cfdtiles-preprocess-mpi build CASE OUT [the options of cfdtiles-preprocess build]
// Exit codes as cfdtiles-preprocess's: 0 ok, 1 error in the data or the environment, 2 usage.
// An error every rank learns of is reported once, by rank 0; an error inside an exchange
// (where the other ranks wait in a collective) is reported by its rank, which ends the job.
#include <malloc.h>
#include <mpi.h>

#include <cstdio>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "build_args.hpp"
#include "build_summary.hpp"
#include "cfdtiles/cli_app.hpp"
#include "cfdtiles/tiler/foam_source.hpp"
#include "cfdtiles/tiler/progress.hpp"
#include "comm.hpp"
#include "distributed_build.hpp"
#include "rank_share.hpp"

namespace {
using namespace cfdtiles;
using namespace cfdtiles::build;
namespace fs = std::filesystem;
constexpr const char* kName = "cfdtiles-preprocess-mpi build";

const char* kDescription =
    "Builds the dataset of `cfdtiles-preprocess build` with N MPI processes: each reads its share of the\n"
    "processor pieces (a reconstructed case is read by the last rank), the cells are exchanged by region, and each\n"
    "process builds and writes the tiles of its block of regions. tiles.pack and tiles.idx are identical to\n"
    "the serial build's; --memory-budget and --threads apply to each process.\n"
    "  mpirun -np N cfdtiles-preprocess-mpi build CASE OUT --region-size M --max-lod L [options]";

void print_ranks(const std::vector<mpi::RankFigures>& ranks) {
  std::printf("  ranks     %zu:  rank pieces cells  derive(pieces)  read  bin  exchange(sent)  halo(sent)  lod  write  copy  "
              "total\n",
              ranks.size());
  for (size_t i = 0; i < ranks.size(); ++i) {
    const mpi::RankFigures& f = ranks[i];
    std::printf("            %4zu %5lld %s  %s (%lld)  %s  %s  %s (%s)  %s (%s)  %s  %s  %s  %s\n", i,
                static_cast<long long>(f.pieces), human_count(static_cast<double>(f.cells_read)).c_str(),
                human_seconds(f.derive).c_str(), static_cast<long long>(f.derive_pieces), human_seconds(f.read).c_str(), human_seconds(f.bin).c_str(), human_seconds(f.exchange).c_str(),
                human_bytes(static_cast<double>(f.exchange_sent)).c_str(), human_seconds(f.halo_exchange).c_str(),
                human_bytes(static_cast<double>(f.halo_sent)).c_str(), human_seconds(f.lod).c_str(),
                human_seconds(f.write).c_str(), human_seconds(f.pack_copy).c_str(), human_seconds(f.total).c_str());
  }
}

int run(const std::vector<std::string>& args) {
  const mpi::World w = mpi::world();
  CLI::App app(std::string("Build the LoD tile dataset of an OpenFOAM case with MPI.\n\n") + kDescription, kName);
  cli::configure(app);
  cli::Args a{app};
  cli::declare_build_options(a);
  std::string exchange = "auto";
  app.add_option("--exchange", exchange,
                 "how the bucket files reach their partitions' ranks: auto (as hard links where every rank sees "
                 "every rank's scratch on one file system, else through MPI) or mpi (always through MPI)")
      ->check(CLI::IsMember({"auto", "mpi"}))
      ->capture_default_str();
  if (args.empty() || args[0] != "build") {
    if (w.root()) std::cerr << "usage: mpirun -np N cfdtiles-preprocess-mpi build CASE OUT [options]  (build --help)\n";
    return 2;
  }
  if (!cli::parse(app, std::vector<std::string>(args.begin() + 1, args.end()))) {
    if (w.root()) std::cout << app.help();
    return 0;
  }
  const cli::BuildCommand cmd = cli::parse_build_command(a);
  const BuildOptions& o = cmd.options;
  std::optional<foam::Case> c;
  TimePlan plan;
  SourceInfo info;
  std::optional<FoamCellSource> cells;
  std::optional<FoamWallSource> walls;
  std::vector<int64_t> piece_cells;
  std::vector<double> lo(3, std::numeric_limits<double>::infinity()), hi(3, -std::numeric_limits<double>::infinity());
  mpi::collective([&] {
    c.emplace(foam::Case::open(cmd.case_dir));
    plan = plan_times(*c, cmd.times);
    if (plan.times.empty() && !o.append) throw std::invalid_argument("no time to build");
    if (plan.times.empty()) return;  // --append with nothing new
    std::vector<std::string> read;
    for (const auto& f : plan.quantities->input_fields()) read.push_back(f.first);
    if (w.root())
      for (const auto& s : plan.quantities->skipped()) std::printf("  not built %s\n", s.c_str());
    info = describe_source(*c, plan.times, read, false);
    cells.emplace(*c, plan.times, *plan.quantities,
                  o.centres == "vertex" ? foam::CentreMethod::vertex_average : foam::CentreMethod::openfoam,
                  o.weights == "volume", o.temp_dir);
    if (w.root()) walls.emplace(*c);
    for (size_t i = 0; i < c->piece_count(); ++i) piece_cells.push_back(c->piece(i).mesh().n_cells);
    // The study area: the points' bounding box, each rank streaming its own pieces' points
    // (an extended dataset keeps its own).
    if (o.bounds || o.append) return;
    const auto mine = mpi::piece_share(c->piece_count(), w.rank, w.size);
    for (size_t i = mine.first; i < mine.first + mine.count; ++i) {
      const foam::Bounds b = c->piece(i).point_bounds();
      if (b.empty()) continue;
      for (int k = 0; k < 3; ++k) {
        lo[static_cast<size_t>(k)] = std::min(lo[static_cast<size_t>(k)], b.min[k]);
        hi[static_cast<size_t>(k)] = std::max(hi[static_cast<size_t>(k)], b.max[k]);
      }
    }
  });
  if (plan.times.empty()) {  // --append with nothing new
    if (w.root()) cli::print_up_to_date(o, plan, c->dir());
    return 0;
  }
  if (!o.bounds && !o.append) {
    mpi::min(lo);
    mpi::max(hi);
    if (!(lo[0] <= hi[0]))
      throw mpi::CollectiveError(0, c->dir().string() + ": the mesh has no points");
    info.point_bounds = Box{{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
  }
  const mpi::DistributedResult r =
      mpi::run_distributed_build(*cells, piece_cells, walls ? &*walls : nullptr, info, o,
                                 exchange == "mpi" ? mpi::Exchange::mpi : mpi::Exchange::links_where_shared);
  if (w.root()) {
    cli::print_summary(r.build, o, plan);
    print_ranks(r.ranks);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // As cfdtiles-preprocess (its main.cpp says why): freed per-region arrays stay for reuse.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  MPI_Init(&argc, &argv);
  const mpi::World w = mpi::world();
  int code = 0;
  try {
    code = run(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const cli::UsageError& e) {
    if (w.root()) std::cerr << kName << ": " << e.what() << "\n`" << kName << " --help` lists the options.\n";
    code = 2;
  } catch (const mpi::CollectiveError& e) {
    if (w.root())
      std::cerr << kName << ": error" << (e.rank() > 0 ? " (rank " + std::to_string(e.rank()) + ")" : "") << ": "
                << e.what() << "\n";
    code = 1;
  } catch (const std::exception& e) {
    std::cerr << kName << ": rank " << w.rank << ": error: " << e.what() << "\n";
    std::cerr.flush();
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  MPI_Finalize();
  return code;
}
