#include "comm.hpp"

#include <mpi.h>
#include <signal.h>

#include <time.h>

#include <algorithm>
#include <cstdlib>
#include <limits>

namespace cfdtiles::mpi {
namespace {
int count_of(uint64_t n) {
  if (n > static_cast<uint64_t>(std::numeric_limits<int>::max()))
    throw std::runtime_error("MPI message of " + std::to_string(n) + " elements is past the int count limit");
  return static_cast<int>(n);
}
}  // namespace

// MPI_Allreduce that waits without holding a core: Open MPI's blocking collectives poll (spin),
// and a rank that finished its share early would then take CPU from the ranks still working on
// the same machine. Polled with sleeps of up to a millisecond (a wait ends within about 1 ms).
void idle_allreduce(const void* in, void* out, int count, MPI_Datatype type, MPI_Op op) {
  MPI_Request request;
  MPI_Iallreduce(in, out, count, type, op, MPI_COMM_WORLD, &request);
  int done = 0;
  long nanos = 20'000;
  for (;;) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return;
    const timespec pause{0, nanos};
    ::nanosleep(&pause, nullptr);
    nanos = std::min(nanos * 2, 1'000'000L);
  }
}

World world() {
  World w;
  MPI_Comm_rank(MPI_COMM_WORLD, &w.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &w.size);
  return w;
}

void collective(const std::function<void()>& step) {
  const World w = world();
  std::string error;
  bool failed = false;
  try {
    step();
  } catch (const CollectiveError& e) {
    error = e.what();
    failed = true;
  } catch (const std::exception& e) {
    error = e.what();
    failed = true;
  }
  int mine = failed ? w.rank : w.size, first = w.size;
  idle_allreduce(&mine, &first, 1, MPI_INT, MPI_MIN);
  if (first == w.size) return;
  std::vector<char> text(error.begin(), error.end());
  int len = static_cast<int>(text.size());
  MPI_Bcast(&len, 1, MPI_INT, first, MPI_COMM_WORLD);
  text.resize(static_cast<size_t>(len));
  MPI_Bcast(text.data(), len, MPI_CHAR, first, MPI_COMM_WORLD);
  throw CollectiveError(first, std::string(text.begin(), text.end()));
}

int64_t idle_max(int64_t v) {
  int64_t out = v;
  idle_allreduce(&v, &out, 1, MPI_INT64_T, MPI_MAX);
  return out;
}

void barrier() { MPI_Barrier(MPI_COMM_WORLD); }

int64_t sum(int64_t v) {
  int64_t out = 0;
  MPI_Allreduce(&v, &out, 1, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
  return out;
}
uint64_t sum(uint64_t v) {
  uint64_t out = 0;
  MPI_Allreduce(&v, &out, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
  return out;
}
double max(double v) {
  double out = 0;
  MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return out;
}
uint64_t exclusive_scan(uint64_t v) {
  uint64_t out = 0;
  MPI_Exscan(&v, &out, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
  return world().rank == 0 ? 0 : out;  // rank 0's result is undefined
}
void sum(std::vector<int64_t>& v) {
  MPI_Allreduce(MPI_IN_PLACE, v.data(), count_of(v.size()), MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
}
// Minimum and maximum are exact: the reduced ranges are those of the serial build's merge.
void min(std::vector<double>& v) {
  MPI_Allreduce(MPI_IN_PLACE, v.data(), count_of(v.size()), MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
}
void max(std::vector<double>& v) {
  MPI_Allreduce(MPI_IN_PLACE, v.data(), count_of(v.size()), MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
}

std::vector<uint64_t> allgather(const std::vector<uint64_t>& mine, std::vector<int>& counts) {
  const World w = world();
  counts.assign(static_cast<size_t>(w.size), 0);
  int n = count_of(mine.size());
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  std::vector<int> displs(counts.size(), 0);
  uint64_t total = 0;
  for (size_t r = 0; r < counts.size(); ++r) {
    displs[r] = count_of(total);
    total += static_cast<uint64_t>(counts[r]);
  }
  std::vector<uint64_t> out(total);
  MPI_Allgatherv(mine.data(), n, MPI_UINT64_T, out.data(), counts.data(), displs.data(), MPI_UINT64_T,
                 MPI_COMM_WORLD);
  return out;
}

std::vector<uint8_t> gather(const std::vector<uint8_t>& mine, std::vector<uint64_t>& sizes) {
  const World w = world();
  std::vector<int> counts(static_cast<size_t>(w.size), 0);
  int n = count_of(mine.size());
  MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<int> displs(counts.size(), 0);
  uint64_t total = 0;
  sizes.assign(counts.size(), 0);
  for (size_t r = 0; r < counts.size(); ++r) {
    displs[r] = count_of(total);
    sizes[r] = static_cast<uint64_t>(counts[r]);
    total += sizes[r];
  }
  std::vector<uint8_t> out(w.root() ? total : 0);
  MPI_Gatherv(mine.data(), n, MPI_BYTE, out.data(), counts.data(), displs.data(), MPI_BYTE, 0, MPI_COMM_WORLD);
  return out;
}

std::string broadcast(const std::string& from_root) {
  int len = static_cast<int>(from_root.size());
  MPI_Bcast(&len, 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::string s = from_root;
  s.resize(static_cast<size_t>(len));
  MPI_Bcast(s.data(), len, MPI_CHAR, 0, MPI_COMM_WORLD);
  return s;
}

void fault_point(const char* phase) {
  const char* spec = std::getenv("CFDTILES_MPI_FAULT");
  if (!spec) return;
  const std::string s = spec;
  const auto colon = s.find(':');
  if (colon == std::string::npos || std::atoi(s.substr(0, colon).c_str()) != world().rank) return;
  std::string rest = s.substr(colon + 1);
  const bool kill = rest.size() > 5 && rest.compare(rest.size() - 5, 5, ":kill") == 0;
  if (kill) rest.resize(rest.size() - 5);
  if (rest != phase) return;
  if (kill) ::raise(SIGKILL);
  throw std::runtime_error("fault injected at phase " + rest + " (CFDTILES_MPI_FAULT)");
}

}  // namespace cfdtiles::mpi
