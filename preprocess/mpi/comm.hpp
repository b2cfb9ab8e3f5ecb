#pragma once
// The few MPI collectives the distributed build uses, typed (MPI_COMM_WORLD), and its error
// policy. A rank's error inside a local step (reading, binning, building pyramids) is caught by
// collective(): every rank then learns of it at the step's end and exits non-zero with the
// first failing rank's message (a collective cannot wait forever for a rank that threw). An
// error inside an exchange, or a rank that dies, ends the job through MPI_Abort / mpirun.
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cfdtiles::mpi {

struct World {
  int rank = 0, size = 1;
  bool root() const { return rank == 0; }
};
World world();

// An error every rank knows of (one rank's, told to all): rank 0 reports it, each rank exits 1.
class CollectiveError : public std::runtime_error {
 public:
  CollectiveError(int rank, const std::string& what) : std::runtime_error(what), rank_(rank) {}
  int rank() const { return rank_; }  // the rank where it happened

 private:
  int rank_;
};

// Runs `step` on every rank; if it threw on any, throws CollectiveError (the message of the
// lowest failing rank) on all of them, once all have finished their step.
void collective(const std::function<void()>& step);

// An int64 maximum over the ranks, waiting idle (not spinning) for the slower ranks.
int64_t idle_max(int64_t v);
void barrier();
int64_t sum(int64_t v);
uint64_t sum(uint64_t v);
double max(double v);
uint64_t exclusive_scan(uint64_t v);  // sum over the lower ranks
void sum(std::vector<int64_t>& v);    // element-wise, in place
void min(std::vector<double>& v);
void max(std::vector<double>& v);
// Every rank's vector, concatenated in rank order; counts[r] = rank r's length.
std::vector<uint64_t> allgather(const std::vector<uint64_t>& mine, std::vector<int>& counts);
// Rank 0: every rank's bytes in rank order (`sizes[r]` each); other ranks: empty.
std::vector<uint8_t> gather(const std::vector<uint8_t>& mine, std::vector<uint64_t>& sizes);
std::string broadcast(const std::string& from_root);

// Fault injection for the tests: CFDTILES_MPI_FAULT=RANK:PHASE makes rank RANK throw at the
// point named PHASE (RANK:PHASE:kill: the process kills itself with SIGKILL there).
void fault_point(const char* phase);

}  // namespace cfdtiles::mpi
