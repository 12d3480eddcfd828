// The saturated oscillation of examples/continuum/aranson_tsimring_oscillating.toml against the
// friction-contrast coupling: the example solved with each angle_flux kappa (kappa alpha / D0 from 0
// to 4), and for each the start of its saturated regime (fields/limit_cycle.hpp), the period and
// amplitude there, the spectrum test's p on the field with run C's counting noise (as in
// tests/continuum/saturated_oscillation_test.cpp), and the linear theory's period about u0 = 0 (the
// fastest-growing no-flux mode of docs/models.md's A(k); none where that mode grows without
// oscillating). Writes DIR/oscillation_period.csv and DIR/oscillation_period.png.
// Usage: oscillation_period DIR [ROTATIONS (default 160)]
#include "apps/figures.hpp"
#include "continuum/solve.hpp"
#include "fields/counting_noise.hpp"
#include "fields/limit_cycle.hpp"
#include "fields/oscillation.hpp"

#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

namespace {

using namespace drumseg;

const std::string kExample = std::string(DRUMSEG_SOURCE_DIR) + "/examples/continuum/aranson_tsimring_oscillating.toml";

double parameter(const continuum::ModelFile& f, const std::string& name) {
  for (const auto& [n, v] : f.parameters)
    if (n == name) return v;
  throw std::invalid_argument(name + ": not in the model file");
}

// The fastest-growing mode cos(n pi z / L) of A(k) about u0 = 0 (m0 = 1): its period in rotations,
// 0 where it grows without oscillating.
double linear_period(const continuum::ModelFile& f) {
  const double d0 = parameter(f, "D0"), xi = parameter(f, "xi"), alpha = parameter(f, "alpha");
  const double gamma = parameter(f, "gamma"), nu = parameter(f, "nu"), kappa = parameter(f, "angle_flux");
  const double tau = parameter(f, "theta0") - parameter(f, "theta_c");
  double best = -INFINITY, omega = 0;
  for (int n = 1; n <= f.grid.cells; ++n) {
    const double k2 = std::pow(n * std::numbers::pi / f.grid.length, 2);
    const double a = d0 * k2 * (tau - xi * xi * k2), b = -kappa * k2, c = gamma * alpha, d = -(gamma + nu * k2);
    const std::complex<double> root = std::sqrt(std::complex<double>((a - d) * (a - d) / 4 + b * c));
    const std::complex<double> lambda = (a + d) / 2 + root;
    if (lambda.real() > best) best = lambda.real(), omega = std::abs(lambda.imag());
  }
  return omega > 0 ? 2 * std::numbers::pi / omega : 0;
}

struct Row {
  double kappa, coupling;  // angle_flux; kappa alpha / D0
  double saturated_from, period, amplitude, p, spectrum_period, linear_period;
};

std::string number(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

Row measure(double kappa, double rotations, const fields::CountingNoise& noise) {
  const continuum::ModelFile f =
      continuum::read_model_file(kExample, {"angle_flux=" + number(kappa), "solver.rotations=" + number(rotations)});
  const fields::SpaceTimeField c = continuum::solve_small_fraction(f);
  Row r{kappa, kappa * parameter(f, "alpha") / parameter(f, "D0"), 0, 0, 0, 1, 0, linear_period(f)};
  // Pooled over 20 rotations, longer than the periods charted (docs/models.md).
  r.saturated_from = fields::saturation_start(c, 20);
  const fields::SpaceTimeField saturated = fields::frames_between(c, r.saturated_from, INFINITY);
  r.period = fields::autocorrelation_period(saturated);
  if (r.period > 0) r.amplitude = fields::oscillation_amplitude(saturated, r.period);
  fields::OscillationOptions o;
  o.from = r.saturated_from;
  const fields::Oscillation osc = fields::analyse_oscillation(fields::with_counting_noise(c, noise), o);
  r.p = osc.significance.p_value;
  r.spectrum_period = osc.period_rotations;
  return r;
}

void draw(const std::string& path, const std::vector<Row>& rows) {
  auto p = apps::open_png(path, 1000, 720);
  p->adv(0);
  p->vpor(0.11, 0.96, 0.11, 0.9);
  double right = 0, top = 0;
  for (const Row& r : rows) {
    right = std::max(right, r.coupling);
    if (r.p <= 0.01) top = std::max(top, r.period);
    top = std::max(top, r.linear_period);
  }
  p->wind(0, right * 1.05, 0, top * 1.15);
  p->col0(apps::ink);
  p->box("bcnst", 0, 0, "bcnstv", 0, 0);
  p->lab("friction-contrast coupling kappa alpha / D0", "period [rotations]",
         "aranson_tsimring_oscillating.toml: period at saturation against the coupling");
  std::vector<PLFLT> lx, ly, fx, fy, nx, ny;
  for (const Row& r : rows) {
    if (r.linear_period > 0) lx.push_back(r.coupling), ly.push_back(r.linear_period);
    if (r.period > 0 && r.p <= 0.01) fx.push_back(r.coupling), fy.push_back(r.period);
    if (r.p > 0.01) nx.push_back(r.coupling), ny.push_back(0.02 * top);
  }
  p->col0(apps::large_colour);
  p->lsty(2);
  p->line(static_cast<int>(lx.size()), lx.data(), ly.data());
  p->lsty(1);
  p->ssym(0, 2);
  p->col0(apps::small_colour);
  p->poin(static_cast<int>(fx.size()), fx.data(), fy.data(), 17);
  p->col0(apps::ink);
  p->poin(static_cast<int>(nx.size()), nx.data(), ny.data(), 5);
  p->ssym(0, 1);
  p->schr(0, 0.8);
  p->col0(apps::small_colour);
  p->ptex(right, top * 1.08, 1, 0, 1, "saturated limit cycle, flagged at run C's noise (p <= 0.01): autocorrelation period");
  p->col0(apps::large_colour);
  p->ptex(right, top * 1.02, 1, 0, 1, "linear theory about u0 = 0: fastest mode (dashed)");
  p->col0(apps::ink);
  p->ptex(right, top * 0.96, 1, 0, 1, "x on the axis: not flagged (p > 0.01)");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: oscillation_period DIR [ROTATIONS]\n";
    return 2;
  }
  const std::string dir = argv[1];
  const double rotations = argc > 2 ? std::stod(argv[2]) : 160;
  const auto run = fields::h5::File::open(std::string(DRUMSEG_SOURCE_DIR) + "/examples/reproduce/results/paper/run_c_s1.h5",
                                          fields::h5::File::Mode::read_only);
  fields::CountingNoise noise;
  noise.volume_ratio = 8;
  noise.volumes = fields::slice_volumes(run, noise.volume_ratio);
  noise.seed = 11;
  std::ofstream csv(dir + "/oscillation_period.csv");
  csv << "angle_flux,coupling_kappa_alpha_over_D0,saturated_from_rotations,period_rotations,amplitude_c,p_value,"
         "spectrum_period_rotations,linear_period_rotations\n";
  std::vector<Row> rows;
  const continuum::ModelFile example = continuum::read_model_file(kExample);
  for (double coupling : {0.0, 0.25, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0}) {
    const double kappa = coupling * parameter(example, "D0") / parameter(example, "alpha");
    const Row r = measure(kappa, rotations, noise);
    rows.push_back(r);
    csv << r.kappa << "," << r.coupling << "," << r.saturated_from << "," << r.period << "," << r.amplitude << "," << r.p
        << "," << r.spectrum_period << "," << r.linear_period << "\n";
    std::printf("kappa alpha / D0 = %.3g: saturated from %.1f, period %.3g rotations (spectrum bin %.3g, linear %.3g), "
                "amplitude %.3g, p = %.3g\n",
                r.coupling, r.saturated_from, r.period, r.spectrum_period, r.linear_period, r.amplitude, r.p);
    std::fflush(stdout);
  }
  draw(dir + "/oscillation_period.png", rows);
  return 0;
}
