#include "coupling/coarsening_law.hpp"

#include "fields/slice_noise.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>

namespace drumseg::coupling {

namespace {

struct Samples {
  std::vector<double> x, n;  // x = ln t
  double x_min = 0, x_range = 0;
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
  if (s.x.size() < min_law_samples)
    throw std::invalid_argument("coarsening law: fewer than " + std::to_string(min_law_samples) + " samples to fit");
  const auto [lo, hi] = std::minmax_element(s.x.begin(), s.x.end());
  s.x_min = *lo;
  s.x_range = *hi - *lo;
  if (!(s.x_range > 0)) throw std::invalid_argument("coarsening law: every sample at one time");
  return s;
}

// Regularised incomplete beta I_x(p, q) by its continued fraction (modified Lentz), for the
// Student t distribution below.
double incomplete_beta(double x, double p, double q) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  if (x > (p + 1) / (p + q + 2)) return 1 - incomplete_beta(1 - x, q, p);
  const double front = std::exp(std::lgamma(p + q) - std::lgamma(p) - std::lgamma(q) + p * std::log(x) +
                                q * std::log1p(-x)) / p;
  const double tiny = 1e-300;
  double f = 1, c = 1, d = 0;
  for (int i = 0; i <= 400; ++i) {
    const int m = i / 2;
    double num;
    if (i == 0) num = 1;
    else if (i % 2 == 0) num = m * (q - m) * x / ((p + 2 * m - 1) * (p + 2 * m));
    else num = -(p + m) * (p + q + m) * x / ((p + 2 * m) * (p + 2 * m + 1));
    d = 1 + num * d;
    d = 1 / (std::abs(d) < tiny ? tiny : d);
    c = 1 + num / c;
    if (std::abs(c) < tiny) c = tiny;
    f *= c * d;
    if (std::abs(1 - c * d) < 1e-15) break;
  }
  return front * (f - 1);
}

// The two-sided 95 % quantile of Student's t with nu degrees of freedom, by bisection of its
// distribution function P(T <= t) = 1 - I_{nu / (nu + t^2)}(nu / 2, 1 / 2) / 2.
double t_quantile_975(double nu) {
  double lo = 0, hi = 1e3;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double upper_tail = 0.5 * incomplete_beta(nu / (nu + mid * mid), nu / 2, 0.5);
    (upper_tail > 0.025 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Golden-section search for the minimum of f on [lo, hi] after a grid scan brackets it.
double minimise(const std::function<double(double)>& f, double lo, double hi, int grid = 200, double tolerance = 1e-13) {
  double best = lo, best_value = f(lo);
  const double step = (hi - lo) / grid;
  for (int i = 1; i <= grid; ++i) {
    const double s = lo + i * step, v = f(s);
    if (v < best_value) best = s, best_value = v;
  }
  double a = std::max(lo, best - step), b = std::min(hi, best + step);
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double c = b - g * (b - a), d = a + g * (b - a), fc = f(c), fd = f(d);
  for (int i = 0; i < 200 && b - a > tolerance * (1 + std::abs(a) + std::abs(b)); ++i) {
    if (fc < fd) b = d, d = c, fd = fc, c = b - g * (b - a), fc = f(c);
    else a = c, c = d, fc = fd, d = a + g * (b - a), fd = f(d);
  }
  const double m = 0.5 * (a + b);
  return f(m) <= best_value ? m : best;
}

// Where g rises through 0 between `inside` (g < 0) and `outside` (g >= 0), by bisection.
double crossing(const std::function<double(double)>& g, double inside, double outside) {
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (inside + outside);
    (g(mid) < 0 ? inside : outside) = mid;
  }
  return 0.5 * (inside + outside);
}

// A law N = a g(x; b) with b = b_of(s) over the searched range [s_lo, s_hi]: a follows from b by
// linear least squares, so the fit and b's profile are one-dimensional in s.
struct Curved {
  std::function<double(double, double)> g;  // (x, b)
  std::function<double(double)> b_of;       // monotone in s
  std::function<double(double)> s_of;       // its inverse
  double s_lo, s_hi;
  double b_at_lo, b_at_hi;  // what b tends to beyond the range's ends (the interval's limits there)
};

double rss_at(const Curved& law, const Samples& s, double a, double b) {
  double r = 0;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const double e = s.n[i] - a * law.g(s.x[i], b);
    r += e * e;
  }
  return r;
}

double best_a(const Curved& law, const Samples& s, double b) {
  double ng = 0, gg = 0;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const double g = law.g(s.x[i], b);
    ng += s.n[i] * g;
    gg += g * g;
  }
  return gg > 0 ? ng / gg : 0;
}

// The 95 % profile threshold on the RSS: RSS(theta) <= RSS_min (1 + t^2 n / ((n - 2) n_eff)), t
// Student's at n_eff - 2 degrees of freedom. For a linear model with independent errors (n_eff = n)
// it gives the exact t intervals; correlated errors widen the estimates' variance by n / n_eff.
// Infinite (no bound) where n_eff <= 2.
double profile_threshold(double rss, std::size_t samples, double n_eff) {
  if (!(n_eff > 2)) return std::numeric_limits<double>::infinity();
  const double n = static_cast<double>(samples), t = t_quantile_975(n_eff - 2);
  return rss * (1 + t * t * n / ((n - 2) * n_eff));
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
  f.rss = ss_res;
  f.rms = std::sqrt(ss_res / static_cast<double>(s.n.size()));
  f.r_squared = ss_tot > 0 ? 1 - ss_res / ss_tot : (ss_res == 0 ? 1.0 : 0.0);
}

std::vector<double> residuals(const LawFit& f, const Samples& s) {
  std::vector<double> r;
  for (std::size_t i = 0; i < s.n.size(); ++i) r.push_back(s.n[i] - f.evaluate(std::exp(s.x[i])));
  return r;
}

// Samples worth as independent ones: n (1 - rho) / (1 + rho) with rho the lag-1 autocorrelation
// of the residuals in time order (fields/slice_noise.hpp). A band count holds its value over many
// frames, so a smooth law's residuals run in long blocks and the frames count for far fewer.
double effective_samples(const LawFit& f, const Samples& s) {
  return static_cast<double>(s.n.size()) * fields::effective_sample_fraction(fields::frame_autocorrelation(residuals(f, s), 1));
}

// AICc at n_eff effective samples (k = 3); NaN where n_eff <= k + 1 leaves it undefined.
void set_aicc(LawFit& f, double n_eff) {
  const double n = static_cast<double>(f.samples), k = 3;
  f.effective_samples = n_eff;
  // An exact fit would give -inf; the floor keeps the comparison ordered.
  f.aicc = n_eff > k + 1 ? n_eff * std::log(std::max(f.rss / n, 1e-300)) + 2 * k + 2 * k * (k + 1) / (n_eff - k - 1)
                         : std::numeric_limits<double>::quiet_NaN();
}

LawFit point_fit(LawKind kind, const Curved& law, const Samples& s) {
  const auto profile_b = [&](double sv) {
    const double b = law.b_of(sv);
    return rss_at(law, s, best_a(law, s, b), b);
  };
  const double s_hat = minimise(profile_b, law.s_lo, law.s_hi);
  LawFit f;
  f.kind = kind;
  f.b = law.b_of(s_hat);
  f.a = best_a(law, s, f.b);
  const double edge = 1e-6 * (law.s_hi - law.s_lo);
  f.converged = s_hat > law.s_lo + edge && s_hat < law.s_hi - edge;
  score(f, s);
  return f;
}

void add_intervals(LawFit& f, const Curved& law, const Samples& s, double n_eff) {
  const double limit = profile_threshold(f.rss, s.n.size(), n_eff);
  if (std::isinf(limit)) return;
  const auto above_b = [&](double sv) {
    const double b = law.b_of(sv);
    return rss_at(law, s, best_a(law, s, b), b) - limit;
  };
  const double s_hat = law.s_of(f.b);
  const double b_lo_side = above_b(law.s_lo) < 0 ? law.b_at_lo : law.b_of(crossing(above_b, s_hat, law.s_lo));
  const double b_hi_side = above_b(law.s_hi) < 0 ? law.b_at_hi : law.b_of(crossing(above_b, s_hat, law.s_hi));
  f.b_interval = {std::min(b_lo_side, b_hi_side), std::max(b_lo_side, b_hi_side)};

  // a's profile: the least RSS over b at each fixed a (to 1e-9 in s: the crossing needs no more).
  const auto above_a = [&](double a) {
    const auto rss_b = [&](double sv) { return rss_at(law, s, a, law.b_of(sv)); };
    return rss_b(minimise(rss_b, law.s_lo, law.s_hi, 60, 1e-9)) - limit;
  };
  for (const double direction : {-1.0, 1.0}) {
    const double scale = std::abs(f.a) + 1;
    double step = 1e-3 * scale, end = std::numeric_limits<double>::infinity();
    while (step < 1e4 * scale) {
      if (above_a(f.a + direction * step) >= 0) {
        end = std::abs(crossing(above_a, f.a, f.a + direction * step) - f.a);
        break;
      }
      step *= 2;
    }
    (direction < 0 ? f.a_interval.low : f.a_interval.high) = f.a + direction * end;
  }
}

// N = a - b ln t is linear in (a, b): the least-squares line, and its profile intervals are the
// t intervals a_hat +- t se(a), b_hat +- t se(b), exact for independent errors.
struct Line {
  double mean_x, sxx;
};

Line line_of(const Samples& s) {
  const double m = static_cast<double>(s.x.size());
  double mx = 0;
  for (double x : s.x) mx += x;
  mx /= m;
  double sxx = 0;
  for (double x : s.x) sxx += (x - mx) * (x - mx);
  return {mx, sxx};
}

LawFit point_fit_logarithmic(const Samples& s) {
  const Line l = line_of(s);
  const double m = static_cast<double>(s.x.size());
  double mn = 0, sxy = 0;
  for (double v : s.n) mn += v / m;
  for (std::size_t i = 0; i < s.x.size(); ++i) sxy += (s.x[i] - l.mean_x) * (s.n[i] - mn);
  LawFit f;
  f.kind = LawKind::logarithmic;
  f.b = -sxy / l.sxx;
  f.a = mn + f.b * l.mean_x;
  score(f, s);
  return f;
}

void add_intervals_logarithmic(LawFit& f, const Samples& s, double n_eff) {
  const double limit = profile_threshold(f.rss, s.n.size(), n_eff);
  if (std::isinf(limit)) return;
  // RSS(b) - RSS_min = (b - b_hat)^2 sxx, and for a: (a - a_hat)^2 / (1 / m + mean_x^2 / sxx).
  const Line l = line_of(s);
  const double m = static_cast<double>(s.x.size()), excess = limit - f.rss;
  const double half_b = std::sqrt(excess / l.sxx), half_a = std::sqrt(excess * (1 / m + l.mean_x * l.mean_x / l.sxx));
  f.a_interval = {f.a - half_a, f.a + half_a};
  f.b_interval = {f.b - half_b, f.b + half_b};
}

Curved curved(LawKind kind, const Samples& s) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (kind == LawKind::power) {
    // b within +-50 / range of ln t: beyond it N changes by e^50 over the record.
    const double w = 50 / s.x_range;
    const auto same = [](double v) { return v; };
    return {[](double x, double b) { return std::exp(-b * x); }, same, same, -w, w, -inf, inf};
  }
  // inverse_log: b = ln t0 = x_min - u, u = e^s from 1e-3 to 1e3 ranges of ln t below the first
  // sample; as u grows the law tends to the logarithmic one (b -> -inf), as u -> 0 b -> x_min.
  const double x_min = s.x_min;
  return {[](double x, double b) { return 1 / (x - b); }, [x_min](double v) { return x_min - std::exp(v); },
          [x_min](double b) { return std::log(x_min - b); }, std::log(1e-3 * s.x_range), std::log(1e3 * s.x_range), x_min, -inf};
}

LawFit point_fit_of(LawKind kind, const Samples& s) {
  return kind == LawKind::logarithmic ? point_fit_logarithmic(s) : point_fit(kind, curved(kind, s), s);
}

void add_intervals_of(LawFit& f, const Samples& s, double n_eff) {
  if (f.kind == LawKind::logarithmic) add_intervals_logarithmic(f, s, n_eff);
  else add_intervals(f, curved(f.kind, s), s, n_eff);
}

}  // namespace

const char* law_name(LawKind k) {
  switch (k) {
    case LawKind::logarithmic: return "logarithmic";
    case LawKind::power: return "power";
    case LawKind::inverse_log: return "inverse_log";
  }
  return "unknown";
}

LawKind law_kind(const std::string& name) {
  for (const LawKind k : {LawKind::logarithmic, LawKind::power, LawKind::inverse_log})
    if (name == law_name(k)) return k;
  throw std::invalid_argument("coarsening law: unknown law '" + name + "'");
}

double LawFit::evaluate(double t) const {
  switch (kind) {
    case LawKind::logarithmic: return a - b * std::log(t);
    case LawKind::power: return a * std::pow(t, -b);
    case LawKind::inverse_log: return a / (std::log(t) - b);
  }
  return 0;
}

std::string LawFit::formula() const {
  char buf[96];
  if (kind == LawKind::logarithmic)
    std::snprintf(buf, sizeof buf, "N = %.4g %s %.4g ln t", a, b < 0 ? "+" : "-", std::abs(b));
  else if (kind == LawKind::power)
    std::snprintf(buf, sizeof buf, "N = %.4g t^%.4g", a, -b);
  else
    std::snprintf(buf, sizeof buf, "N = %.4g / ln(t / %.4g)", a, std::exp(b));
  return buf;
}

LawFit fit_law(LawKind kind, const std::vector<double>& t, const std::vector<double>& n, double from) {
  const Samples s = select(t, n, from);
  LawFit f = point_fit_of(kind, s);
  const double n_eff = effective_samples(f, s);
  set_aicc(f, n_eff);
  add_intervals_of(f, s, n_eff);
  return f;
}

LawComparison compare_coarsening_laws(const std::vector<double>& t, const std::vector<double>& n, double from,
                                      double threshold) {
  const Samples s = select(t, n, from);
  LawComparison c;
  c.threshold = threshold;
  for (const LawKind k : {LawKind::inverse_log, LawKind::logarithmic, LawKind::power}) c.fits.push_back(point_fit_of(k, s));
  // One effective sample count for all, from the closest law's residuals: the laws are compared
  // on the same evidence.
  std::stable_sort(c.fits.begin(), c.fits.end(), [](const LawFit& x, const LawFit& y) { return x.rss < y.rss; });
  c.effective_samples = effective_samples(c.fits.front(), s);
  for (LawFit& f : c.fits) {
    set_aicc(f, c.effective_samples);
    add_intervals_of(f, s, c.effective_samples);
  }
  // Equal k: the AICc order is the RSS order, and the differences n_eff ln(RSS_i / RSS_best).
  c.decided = !std::isnan(c.fits.front().aicc) && c.delta(1) >= threshold;
  return c;
}

LawFit fit_coarsening_law(const std::vector<double>& t, const std::vector<double>& n, double from) {
  return compare_coarsening_laws(t, n, from).best();
}

}  // namespace drumseg::coupling
