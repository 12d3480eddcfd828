// The floor of this engine's design, measured beside the engine in one process on a spun-up drum:
//   floor   the engine's own force, wall and integration code over exactly the touching pairs of
//           each step: a list without skin, rebuilt (sorted, searched) before every force pass,
//           the rebuild untimed. No list can hold fewer pairs, so no step of this design is cheaper.
//   engine  Engine::advance() as a run calls it: a skin, a rebuild when a grain has moved half of it.
// Both start from the same checkpointed state for every repetition and thread count, alternately,
// so a slow period of a shared machine hits both.
//
//   floor CHECKPOINT [STEPS=2000] [REPS=3] [THREADS=1,2]  -> medians on stdout, rows on stderr (CSV)
#include "dem/engine.hpp"
#include "dem/run.hpp"

#include <omp.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace {

using clock_type = std::chrono::steady_clock;
using drumseg::dem::Engine;

double seconds_since(clock_type::time_point t0) {
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}

// CPU time of the process: on a shared machine, what a 1-thread timing loses to other
// processes shows in wall time, not here.
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Timing {
  double seconds = 0, cpu = 0;
  double touching_per_grain = 0;
};

Timing time_engine(Engine e, int steps) {
  e.compute_forces();
  const auto t0 = clock_type::now();
  const double c0 = cpu_seconds();
  e.advance(steps);
  return {seconds_since(t0), cpu_seconds() - c0, 0};
}

Timing time_floor(const Engine& from, int steps) {
  drumseg::dem::EngineConfig cfg = from.config();
  cfg.skin = 0;
  Engine e(cfg);
  e.set_omega(from.omega());
  e.particles() = from.particles();
  e.compute_forces();
  // Without a skin every step that moves a grain rebuilds the list; the rebuilds' time is taken off.
  const std::int64_t rebuilds = e.rebuild_count();
  const Engine::Elapsed upkeep = e.rebuild_time();
  const auto t0 = clock_type::now();
  const double c0 = cpu_seconds();
  e.advance(steps);
  Timing out{seconds_since(t0), cpu_seconds() - c0, 0};
  if (e.rebuild_count() - rebuilds != steps) {
    std::fprintf(stderr, "floor: the list without skin was rebuilt %lld times in %d steps\n",
                 static_cast<long long>(e.rebuild_count() - rebuilds), steps);
    std::exit(1);
  }
  out.seconds -= e.rebuild_time().wall - upkeep.wall;
  out.cpu -= e.rebuild_time().cpu - upkeep.cpu;
  // The touching pairs of the last step: their number is steady in steady rotation.
  out.touching_per_grain = static_cast<double>(e.pair_count()) / static_cast<double>(e.particles().size());
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: floor CHECKPOINT [STEPS=2000] [REPS=3] [THREADS=1,2]\n");
    return 2;
  }
  const int steps = argc > 2 ? std::atoi(argv[2]) : 2000;
  const int reps = argc > 3 ? std::atoi(argv[3]) : 3;
  std::vector<int> threads;
  std::istringstream list(argc > 4 ? argv[4] : "1,2");
  for (std::string t; std::getline(list, t, ',');) threads.push_back(std::stoi(t));
  if (steps < 1 || reps < 1 || threads.empty()) {
    std::fprintf(stderr, "floor: STEPS and REPS must be positive, THREADS a list like 1,2\n");
    return 2;
  }
  drumseg::dem::Restored r = drumseg::dem::restore_checkpoint(argv[1]);
  const double grains = static_cast<double>(r.engine->particles().size());
  std::fprintf(stderr, "kernel,threads,grains,steps,wall_s,psteps_per_s,cpu_s,commit\n");
  std::vector<std::vector<double>> engine_rate(threads.size()), floor_rate(threads.size());
  std::vector<std::vector<double>> engine_cpu(threads.size()), floor_cpu(threads.size());
  double touching = 0;
  for (int rep = 0; rep < reps; ++rep)
    for (std::size_t k = 0; k < threads.size(); ++k) {
      omp_set_num_threads(threads[k]);
      const Timing te = time_engine(*r.engine, steps);
      const Timing tf = time_floor(*r.engine, steps);
      touching = tf.touching_per_grain;
      engine_rate[k].push_back(grains * steps / te.seconds);
      floor_rate[k].push_back(grains * steps / tf.seconds);
      engine_cpu[k].push_back(te.cpu);
      floor_cpu[k].push_back(tf.cpu);
      std::fprintf(stderr, "engine,%d,%.0f,%d,%.4f,%.4g,%.4f,%s\n", threads[k], grains, steps, te.seconds,
                   engine_rate[k].back(), te.cpu, DRUMSEG_GIT_COMMIT);
      std::fprintf(stderr, "floor,%d,%.0f,%d,%.4f,%.4g,%.4f,%s\n", threads[k], grains, steps, tf.seconds,
                   floor_rate[k].back(), tf.cpu, DRUMSEG_GIT_COMMIT);
    }
  std::printf("%s: %.0f grains, %d steps x %d repetitions, %.2f touching pairs per grain (half count)\n", argv[1],
              grains, steps, reps, touching);
  std::printf("threads  engine p-steps/s  floor p-steps/s  engine/floor  engine cpu s  floor cpu s\n");
  for (std::size_t k = 0; k < threads.size(); ++k) {
    const double e = median(engine_rate[k]), f = median(floor_rate[k]);
    std::printf("%7d  %16.3g  %15.3g  %12.2f  %12.3f  %11.3f\n", threads[k], e, f, e / f, median(engine_cpu[k]),
                median(floor_cpu[k]));
  }
}
