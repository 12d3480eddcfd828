// The ranks of a run (dem/ranks.hpp): MPI's world communicator where MPI was built and a launcher
// started the process, else one rank.
#include "dem/ranks.hpp"

#include <algorithm>
#include <cstdlib>

#if DRUMSEG_HAVE_MPI
#include <mpi.h>
#endif

namespace drumseg::dem::ranks {

bool built() { return DRUMSEG_HAVE_MPI != 0; }

int launched() {
  // Open MPI's and MPICH's (Hydra) launchers set these in each process they start.
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* v = std::getenv(name)) return std::max(1, std::atoi(v));
  return 1;
}

#if DRUMSEG_HAVE_MPI

namespace {
bool running = false;  // MPI started by start()
}  // namespace

void start(int& argc, char**& argv) {
  // Open MPI's, MPICH's (Hydra) and PMIx launchers set these in each process they start.
  if (!std::getenv("OMPI_COMM_WORLD_SIZE") && !std::getenv("PMI_SIZE") && !std::getenv("PMIX_RANK")) return;
  // The ranks' OpenMP threads call no MPI: only the main thread does.
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  running = true;
}

void require() {
  if (running) return;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  running = true;
}

void finish() {
  if (running) MPI_Finalize();
  running = false;
}

void abort(int code) {
  if (running) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

int rank() {
  int r = 0;
  if (running) MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int size() {
  int n = 1;
  if (running) MPI_Comm_size(MPI_COMM_WORLD, &n);
  return n;
}

double max(double v) {
  if (running) MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return v;
}

std::int64_t sum(std::int64_t v) {
  if (running) MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
  return v;
}

std::int64_t sum_before(std::int64_t v) {
  std::int64_t before = 0;
  if (running) MPI_Exscan(&v, &before, 1, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
  return rank() == 0 ? 0 : before;  // MPI leaves rank 0's result undefined
}

bool any(bool v) {
  int x = v ? 1 : 0;
  if (running) MPI_Allreduce(MPI_IN_PLACE, &x, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD);
  return x != 0;
}

std::string broadcast(const std::string& text) {
  if (!running) return text;
  std::string out = text;
  unsigned long long n = out.size();
  MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
  out.resize(n);
  MPI_Bcast(out.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
  return out;
}

#else

void start(int&, char**&) {}
void require() {}
void finish() {}
void abort(int code) { std::exit(code); }
int rank() { return 0; }
int size() { return 1; }
double max(double v) { return v; }
std::int64_t sum(std::int64_t v) { return v; }
std::int64_t sum_before(std::int64_t) { return 0; }
bool any(bool v) { return v; }
std::string broadcast(const std::string& text) { return text; }

#endif

bool writer() { return rank() == 0; }

}  // namespace drumseg::dem::ranks
