// The processes of a run started by an MPI launcher (`mpirun -np N drumseg run ...`): which one this
// is, how many there are, and the few collective operations the run loop and the slab backend
// (dem/slab_backend.hpp) agree through. Without a launcher, or in a build without MPI
// (DRUMSEG_MPI=OFF), there is one rank and every operation is the identity, so the program runs
// exactly as it always has; MPI is started only where a launcher started the process.
#pragma once

#include <cstdint>
#include <string>

namespace drumseg::dem::ranks {

// Whether this program was built with MPI.
bool built();
// Starts MPI where an MPI launcher started this process (its environment says so); else nothing.
void start(int& argc, char**& argv);
// Starts MPI on this process alone where no launcher did (`drumseg run --backend slab` on one
// rank); nothing in a build without MPI.
void require();
// Ends MPI where start() or require() began it.
void finish();
// Ends every rank at once with `code`: for an error that only some ranks met, after which the
// others would wait for them forever.
[[noreturn]] void abort(int code);

// The ranks an MPI launcher started, as its environment says (1 without one), in either build.
int launched();

int rank();  // 0 without MPI
int size();  // 1 without MPI
bool writer();  // rank 0: the one that writes files and logs

// Collectives over all ranks: each rank calls them in the same order.
double max(double v);
std::int64_t sum(std::int64_t v);
// The sum of the ranks before this one (0 on rank 0).
std::int64_t sum_before(std::int64_t v);
bool any(bool v);
// Rank 0's `text` on every rank.
std::string broadcast(const std::string& text);

}  // namespace drumseg::dem::ranks
