// Wall time of a Cahn-Hilliard fit of a 200-slice, 100-frame field at DEM-like noise (run B's
// counting noise, run C's frame correlation, the band plateau fitted): bands growing from a noisy
// mixed start, fitted with standard errors (curvature intervals), then each parameter's profile
// interval alone. bench/fit_speed.sh runs it with the command-line cases (bench/results/README.md).
// Usage: fit_speed [CELLS FRAMES [PARAMETER...]]   (default 200 100 D0: the profile of D0 alone)
//   -> one CSV row per case on stdout: case,wall_s,cpu_s,detail
#include "coupling/fit.hpp"
#include "../tests/coupling/synthetic.hpp"

#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

using namespace drumseg::coupling;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// One slice per xi, the fastest mode (wavelength 2 pi sqrt 2 xi ~ 9 slices) growing at D0 / (4 xi^2)
// = 0.25 per rotation from a start of amplitude 0.1: bands stand out within the 100 frames (25
// rotations).
testing::Truth truth(int cells, int frames) {
  testing::Truth t = testing::cahn_hilliard_truth(cells);
  t.interval = 0.25;
  t.until = t.interval * frames;
  t.slice_volume = testing::kRunBSliceVolume;
  t.correlation = testing::kRunCFrameCorrelation;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 0.1);
  t.profile.resize(static_cast<std::size_t>(cells));
  for (double& u : t.profile) u = g(rng);
  return t;
}

// CPU seconds of every thread of the process: beside the wall time on a machine shared with other work.
double cpu_since(std::clock_t c0) { return static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC; }

}  // namespace

int main(int argc, char** argv) {
  const int cells = argc > 2 ? std::atoi(argv[1]) : 200, frames = argc > 2 ? std::atoi(argv[2]) : 100;
  const Observations obs = testing::synthetic(truth(cells, frames), 1);
  FitOptions o;
  o.model = "cahn_hilliard";
  o.from = 0;
  o.to = obs.rotations.back();
  o.start = {{"D0", 1.5}, {"xi", 0.8}, {"eta", 0.0}, {"phi_amp", 0.4}};
  o.profile = false;
  const std::string label = "fit_" + std::to_string(cells) + "x" + std::to_string(frames);
  auto t0 = std::chrono::steady_clock::now();
  std::clock_t c0 = std::clock();
  const FitRecord f = fit(obs, o);
  const double curvature = seconds_since(t0), curvature_cpu = cpu_since(c0);
  std::printf("%s_stderr,%.3f,%.3f,converged %d; %d iterations;", label.c_str(), curvature, curvature_cpu, f.converged, f.iterations);
  for (std::size_t i = 0; i < f.fitted.size(); ++i) std::printf(" %s %.4g +- %.2g;", f.fitted[i].c_str(), f.values[i], f.stderrs[i]);
  std::printf("\n");
  std::fflush(stdout);
  // One parameter's profile interval: the fit with that parameter profiled, less the fit alone.
  o.profile = true;
  const std::vector<std::string> profiles = argc > 3 ? std::vector<std::string>(argv + 3, argv + argc) : std::vector<std::string>{"D0"};
  for (const std::string& name : profiles) {
    o.profiled = {name};
    t0 = std::chrono::steady_clock::now();
    c0 = std::clock();
    const FitRecord p = fit(obs, o);
    const double wall = seconds_since(t0) - curvature, cpu = cpu_since(c0) - curvature_cpu;
    std::size_t i = 0;
    while (i < p.fitted.size() && p.fitted[i] != name) ++i;
    if (i == p.fitted.size()) {
      std::fprintf(stderr, "fit_speed: %s is not a fitted parameter\n", name.c_str());
      return 2;
    }
    std::printf("%s_profile_%s,%.3f,%.3f,%s [%.4g; %.4g]\n", label.c_str(), name.c_str(), wall, cpu, p.status[i].c_str(), p.lower[i], p.upper[i]);
    std::fflush(stdout);
  }
  return 0;
}
