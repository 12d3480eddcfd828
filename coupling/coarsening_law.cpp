#include "coupling/coarsening_law.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace drumseg::coupling {

namespace {

struct Samples {
  std::vector<double> x, n;  // x = ln t
};

Samples select(const std::vector<double>& t, const std::vector<double>& n, double from) {
  if (t.size() != n.size()) throw std::invalid_argument("coarsening law: need as many band counts as times");
  Samples s;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < from) continue;
    if (!(t[i] > 0)) throw std::invalid_argument("coarsening law: times must be positive (rotations)");
    s.x.push_back(std::log(t[i]));
    s.n.push_back(n[i]);
  }
  if (s.x.size() < 3) throw std::invalid_argument("coarsening law: fewer than 3 samples to fit");
  return s;
}

// Least-squares line y = c0 + c1 x.
std::pair<double, double> line(const std::vector<double>& x, const std::vector<double>& y) {
  const double m = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
  mx /= m;
  my /= m;
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) sxy += (x[i] - mx) * (y[i] - my), sxx += (x[i] - mx) * (x[i] - mx);
  const double slope = sxx > 0 ? sxy / sxx : 0;
  return {my - slope * mx, slope};
}

void score(LawFit& f, const Samples& s) {
  double mean = 0;
  for (double v : s.n) mean += v;
  mean /= static_cast<double>(s.n.size());
  double ss_res = 0, ss_tot = 0;
  for (std::size_t i = 0; i < s.n.size(); ++i) {
    const double r = s.n[i] - f.evaluate(std::exp(s.x[i]));
    ss_res += r * r;
    ss_tot += (s.n[i] - mean) * (s.n[i] - mean);
  }
  f.samples = s.n.size();
  f.rms = std::sqrt(ss_res / static_cast<double>(s.n.size()));
  f.r_squared = ss_tot > 0 ? 1 - ss_res / ss_tot : (ss_res == 0 ? 1.0 : 0.0);
}

}  // namespace

const char* law_name(LawKind k) { return k == LawKind::logarithmic ? "logarithmic" : "power"; }

double LawFit::evaluate(double t) const {
  return kind == LawKind::logarithmic ? a - b * std::log(t) : a * std::pow(t, -b);
}

std::string LawFit::formula() const {
  char buf[96];
  if (kind == LawKind::logarithmic)
    std::snprintf(buf, sizeof buf, "N = %.4g %s %.4g ln t", a, b < 0 ? "+" : "-", std::abs(b));
  else
    std::snprintf(buf, sizeof buf, "N = %.4g t^%.4g", a, -b);
  return buf;
}

LawFit fit_logarithmic(const std::vector<double>& t, const std::vector<double>& n, double from) {
  const Samples s = select(t, n, from);
  const auto [c0, c1] = line(s.x, s.n);
  LawFit f;
  f.kind = LawKind::logarithmic;
  f.a = c0;
  f.b = -c1;
  score(f, s);
  return f;
}

LawFit fit_power(const std::vector<double>& t, const std::vector<double>& n, double from) {
  const Samples s = select(t, n, from);
  std::vector<double> ln_n;
  for (double v : s.n) {
    if (!(v > 0)) throw std::invalid_argument("coarsening law: a power law needs N > 0 at every sample");
    ln_n.push_back(std::log(v));
  }
  const auto [c0, c1] = line(s.x, ln_n);
  LawFit f;
  f.kind = LawKind::power;
  f.a = std::exp(c0);
  f.b = -c1;
  score(f, s);
  return f;
}

LawFit fit_coarsening_law(const std::vector<double>& t, const std::vector<double>& n, double from) {
  const LawFit log_law = fit_logarithmic(t, n, from);
  const Samples s = select(t, n, from);
  for (double v : s.n)
    if (!(v > 0)) return log_law;
  const LawFit power_law = fit_power(t, n, from);
  return power_law.rms < log_law.rms ? power_law : log_law;
}

}  // namespace drumseg::coupling
