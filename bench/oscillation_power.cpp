// The power of the oscillation test at run C's noise (fields/oscillation_power.hpp says what is
// simulated): the detection probability at alpha = 0.01 against the band edges' displacement
// amplitude for windows of 20, 40 and 60 rotations, and per window the minimum detectable
// amplitude (detection probability 0.9, linear between the two amplitudes that bracket it).
// 99 surrogates per test, the fewest that reach p = 0.01: fewer than `drumseg spectrum`'s 199,
// which detect slightly more often, so the power here is a lower bound of the command's.
// Writes DIR/oscillation_power.csv and DIR/oscillation_power.png.
// Usage: oscillation_power DIR [TRIALS (default 40)]; oscillation_power --plot DIR redraws the PNG
// from DIR/oscillation_power.csv.
#include "apps/figures.hpp"
#include "fields/oscillation_power.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using namespace drumseg;

const std::vector<double> windows = {20, 40, 60};  // rotations

struct Row {
  double window, amplitude;
  fields::Detection d;
};

// Wilson's 95 % interval of a binomial proportion.
std::pair<double, double> wilson(int k, int n) {
  const double z = 1.96, p = static_cast<double>(k) / n, z2n = z * z / n;
  const double centre = (p + z2n / 2) / (1 + z2n), half = z * std::sqrt(p * (1 - p) / n + z2n / (4.0 * n)) / (1 + z2n);
  return {centre - half, centre + half};
}

double minimum_detectable(const std::vector<Row>& rows, double window) {
  const Row* below = nullptr;
  for (const Row& r : rows) {
    if (r.window != window) continue;
    if (r.d.probability() >= 0.9 && below && r.amplitude > 0)
      return below->amplitude + (0.9 - below->d.probability()) * (r.amplitude - below->amplitude) /
                                    (r.d.probability() - below->d.probability());
    if (r.d.probability() < 0.9) below = &r;
  }
  return NAN;
}

void draw(const std::string& path, const std::vector<Row>& rows, const fields::PowerScenario& s, int trials) {
  auto p = apps::open_png(path, 1000, 720);
  p->adv(0);
  p->vpor(0.11, 0.96, 0.11, 0.9);
  double top = 0;
  for (const Row& r : rows) top = std::max(top, 1e3 * r.amplitude);
  p->wind(0, top * 1.02, 0, 1.05);
  p->col0(apps::ink);
  p->box("bcnst", 0, 0, "bcnstv", 0, 0);
  char title[200];
  std::snprintf(title, sizeof title, "oscillation line test, alpha = 0.01, at run C's noise");
  p->lab("band edge displacement amplitude d [mm]", "detection probability", title);
  std::snprintf(title, sizeof title, "83 slices, AR(1) rho %.2g per %.2g rot, period %.3g rot, %d trials", s.rho, s.step,
                s.period, trials);
  p->schr(0, 0.8);
  p->ptex(top, 0.06, 1, 0, 1, title);
  PLFLT x[2] = {0, top * 1.02}, y[2] = {0.9, 0.9};
  p->lsty(2);
  p->line(2, x, y);
  p->lsty(1);
  const int colours[] = {apps::small_colour, apps::large_colour, apps::ink};
  for (std::size_t w = 0; w < windows.size(); ++w) {
    std::vector<PLFLT> a, prob, lo, hi;
    for (const Row& r : rows)
      if (r.window == windows[w]) {
        a.push_back(1e3 * r.amplitude);
        prob.push_back(r.d.probability());
        const auto [l, h] = wilson(r.d.detected, r.d.trials);
        lo.push_back(l);
        hi.push_back(h);
      }
    p->col0(colours[w % 3]);
    p->line(static_cast<int>(a.size()), a.data(), prob.data());
    p->poin(static_cast<int>(a.size()), a.data(), prob.data(), 4);
    p->erry(static_cast<int>(a.size()), a.data(), lo.data(), hi.data());
    char label[120];
    std::snprintf(label, sizeof label, "window %.0f rotations: d(0.9) = %.2g mm", windows[w], 1e3 * minimum_detectable(rows, windows[w]));
    p->ptex(top, 0.30 - 0.08 * static_cast<double>(w), 1, 0, 1, label);
  }
}

}  // namespace

std::vector<Row> read_csv(const std::string& path, int& trials) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read");
  std::string line;
  std::getline(in, line);
  std::vector<Row> rows;
  double w, a, p, lo, hi;
  int n, k;
  char c;
  while (in >> w >> c >> a >> c >> n >> c >> k >> c >> p >> c >> lo >> c >> hi) {
    fields::Detection d;
    d.trials = n;
    d.detected = k;
    rows.push_back({w, a, d});
    trials = n;
  }
  return rows;
}

int main(int argc, char** argv) {
  if (argc < 2 || (std::string(argv[1]) == "--plot" && argc < 3)) {
    std::cerr << "usage: oscillation_power DIR [TRIALS] | --plot DIR\n";
    return 2;
  }
  if (std::string(argv[1]) == "--plot") {
    int trials = 0;
    const std::vector<Row> rows = read_csv(std::string(argv[2]) + "/oscillation_power.csv", trials);
    draw(std::string(argv[2]) + "/oscillation_power.png", rows, fields::PowerScenario{}, trials);
    return 0;
  }
  const std::string dir = argv[1];
  const int trials = argc > 2 ? std::stoi(argv[2]) : 40;
  const std::vector<double> amplitudes = {0, 1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3, 8e-3, 10e-3, 12e-3};  // m
  fields::PowerScenario s;
  fields::SignificanceOptions options;
  options.surrogates = 99;
  std::vector<Row> rows;
  std::ofstream csv(dir + "/oscillation_power.csv");
  csv << "window_rotations,amplitude_m,trials,detected,probability,wilson_low,wilson_high\n";
  for (double w : windows) {
    s.window = w;
    for (double a : amplitudes) {
      const fields::Detection d = fields::detection_probability(s, a, trials, 0.01, options, 1000);
      rows.push_back({w, a, d});
      const auto [lo, hi] = wilson(d.detected, d.trials);
      csv << w << "," << a << "," << d.trials << "," << d.detected << "," << d.probability() << "," << lo << "," << hi << "\n";
      csv.flush();
      std::printf("window %g amplitude %g: %d of %d detected\n", w, a, d.detected, d.trials);
      std::fflush(stdout);
    }
  }
  for (double w : windows)
    std::printf("window %g rotations: minimum detectable amplitude %.3g mm\n", w, 1e3 * minimum_detectable(rows, w));
  draw(dir + "/oscillation_power.png", rows, s, trials);
  return 0;
}
