// What two cores of this machine cost each other: the round trip of one cache line between them,
// each core's rate over an array of its own, alone and with the other core busy beside it, and what
// the other core's reading of lines one core has written does to that core's next read of them
// (dem/engine.cpp's write_back). The engine's 2-thread efficiency is bounded by these
// (bench/results/README.md).
//   cores [SECONDS] [KIB...]      defaults: 1 s per measurement; 256, 1024, 4096 and 65536 KiB
// Prints CSV: probe,cpu,kib,value,unit (pinned to CPUs 0 and 1).
#include <pthread.h>
#include <sched.h>

#if defined(__CLWB__)
#include <immintrin.h>
#endif

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

bool pin(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

// A thread on CPU 1 that, each time `turn` reaches the next odd number k, runs work() and sets it to
// k + 1; it ends when `turn` is negative.
template <class Work>
std::thread partner(std::atomic<long>& turn, Work work) {
  return std::thread([&turn, work] {
    pin(1);
    for (long k = 1;; k += 2) {
      long seen;
      while ((seen = turn.load(std::memory_order_acquire)) != k)
        if (seen < 0) return;
      work();
      turn.store(k + 1, std::memory_order_release);
    }
  });
}

// Two threads hand one flag back and forth; the time per hand-over and back is two line transfers.
double round_trip_ns(double seconds) {
  alignas(128) std::atomic<long> flag{0};
  std::thread echo = partner(flag, [] {});
  pin(0);
  long trips = 0;
  const auto t0 = Clock::now();
  double elapsed = 0;
  while (elapsed < seconds) {
    for (int r = 0; r < 10000; ++r, ++trips) {
      flag.store(2 * trips + 1, std::memory_order_release);
      while (flag.load(std::memory_order_acquire) != 2 * trips + 2) {
      }
    }
    elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  flag.store(-1, std::memory_order_release);
  echo.join();
  return 1e9 * elapsed / static_cast<double>(trips);
}

// A read-modify-write sweep over `kib` of the calling core's own memory: GB/s moved (read + write).
double sweep_rate(int cpu, std::size_t kib, double seconds) {
  pin(cpu);
  std::vector<double> v(kib * 1024 / sizeof(double), 1.0);
  const auto sweep = [&] {
    for (double& x : v) x = x * 0.999999 + 1e-9;
  };
  sweep();
  long sweeps = 0;
  const auto t0 = Clock::now();
  double elapsed = 0;
  while (elapsed < seconds) {
    sweep();
    ++sweeps;
    elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  volatile double sink = v[v.size() / 2];
  (void)sink;
  return 2.0 * static_cast<double>(sweeps) * static_cast<double>(v.size() * sizeof(double)) / elapsed / 1e9;
}

// Core 0 writes 256 cache lines; core 1 then reads them (or not); then core 0 reads them again, timed:
// ns a line of that read. `clean`: core 0 writes the lines back (clwb, where the machine has it)
// after writing them. Where a core hands a modified line over whole to another that reads it, core
// 0's read after core 1's costs a crossing a line; a clean line both keep.
double reread_ns(bool other_reads, bool clean, double seconds) {
  constexpr int lines = 256;
  struct alignas(64) Line {
    double v[8];
  };
  std::vector<Line> buf(lines);
  std::atomic<long> turn{0};  // odd: core 1 reads round (turn + 1) / 2; even: core 0 goes on
  std::thread reader = partner(turn, [&buf, other_reads] {
    double s = 0;
    if (other_reads)
      for (const Line& l : buf) s += l.v[0];
    volatile double sink = s;
    (void)sink;
  });
  pin(0);
  double timed = 0, elapsed = 0;
  long rounds = 0;
  const auto t0 = Clock::now();
  while (elapsed < seconds) {
    for (int r = 0; r < 1000; ++r, ++rounds) {
      for (Line& l : buf) l.v[0] = static_cast<double>(rounds);
#if defined(__CLWB__)
      if (clean)
        for (Line& l : buf) _mm_clwb(&l);
#else
      (void)clean;
#endif
      turn.store(2 * rounds + 1, std::memory_order_release);
      while (turn.load(std::memory_order_acquire) != 2 * rounds + 2) {
      }
      const auto a = Clock::now();
      double s = 0;
      for (const Line& l : buf) s += l.v[0];
      volatile double sink = s;
      (void)sink;
      timed += std::chrono::duration<double>(Clock::now() - a).count();
    }
    elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  turn.store(-1, std::memory_order_release);
  reader.join();
  return 1e9 * timed / static_cast<double>(rounds) / lines;
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 1.0;
  std::vector<std::size_t> sizes;
  if (!(seconds > 0)) {
    std::fprintf(stderr, "cores: SECONDS must be positive, got '%s'\n", argv[1]);
    return 2;
  }
  for (int a = 2; a < argc; ++a) {
    char* end = nullptr;
    const unsigned long kib = std::strtoul(argv[a], &end, 10);
    if (kib == 0 || *end != '\0') {
      std::fprintf(stderr, "cores: KIB must be a positive whole number, got '%s'\n", argv[a]);
      return 2;
    }
    sizes.push_back(kib);
  }
  if (sizes.empty()) sizes = {256, 1024, 4096, 65536};
  if (std::thread::hardware_concurrency() < 2 || !pin(1) || !pin(0)) {
    std::fprintf(stderr, "cores: needs CPUs 0 and 1\n");
    return 2;
  }
  std::printf("probe,cpu,kib,value,unit\n");
  std::printf("round_trip,0-1,0,%.1f,ns\n", round_trip_ns(seconds));
  std::printf("reread_alone,0,16,%.2f,ns\n", reread_ns(false, false, seconds));
  std::printf("reread_after_other,0,16,%.2f,ns\n", reread_ns(true, false, seconds));
#if defined(__CLWB__)
  std::printf("reread_after_other_clean,0,16,%.2f,ns\n", reread_ns(true, true, seconds));
#endif
  for (const std::size_t kib : sizes) {
    for (int cpu = 0; cpu < 2; ++cpu)
      std::printf("alone,%d,%zu,%.2f,GB/s\n", cpu, kib, sweep_rate(cpu, kib, seconds));
    double both[2];
    std::thread other([&] { both[1] = sweep_rate(1, kib, seconds); });
    both[0] = sweep_rate(0, kib, seconds);
    other.join();
    for (int cpu = 0; cpu < 2; ++cpu) std::printf("beside,%d,%zu,%.2f,GB/s\n", cpu, kib, both[cpu]);
  }
  return 0;
}
