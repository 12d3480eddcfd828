#include "dem/observe.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace drumseg::dem {

int slice_of(double z, int slices, double length) {
  const double w = z - length * std::floor(z / length);
  const int s = static_cast<int>(w / length * slices);
  return std::clamp(s, 0, slices - 1);
}

Observation observe(const Particles& p, int slices, double length, double core_fraction,
                    double omega) {
  const std::size_t n = p.size();
  Observation o;
  SliceFrame& f = o.slices;
  for (auto* v : {&f.n_small, &f.n_large, &f.n_small_core, &f.n_large_core, &f.n_small_shell,
                  &f.n_large_shell})
    v->assign(slices, 0);
  f.angle.assign(slices, std::numeric_limits<double>::quiet_NaN());
  if (n == 0) return o;

  std::vector<double> vol(n);
  double vtot = 0, cx = 0, cy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    vol[i] = p.radius[i] * p.radius[i] * p.radius[i];
    vtot += vol[i];
    cx += vol[i] * p.x[i];
    cy += vol[i] * p.y[i];
  }
  cx /= vtot;
  cy /= vtot;

  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) d[i] = std::hypot(p.x[i] - cx, p.y[i] - cy);
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return d[a] < d[b] || (d[a] == d[b] && p.id[a] < p.id[b]);
  });
  std::vector<char> in_core(n, 0);
  double acc = 0;
  for (std::size_t k : order) {
    if (acc >= core_fraction * vtot) break;
    in_core[k] = 1;
    acc += vol[k];
  }

  // Per-slice second moments of the cross-section, volume weighted.
  std::vector<double> sw(slices, 0), sx(slices, 0), sy(slices, 0), sxx(slices, 0), syy(slices, 0),
      sxy(slices, 0);
  double d_small = 0, d_large = 0, d_all = 0;
  std::int64_t count[2] = {0, 0};
  double core_volume[2] = {0, 0}, shell_volume[2] = {0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    const int s = slice_of(p.z[i], slices, length);
    const bool is_small = p.species[i] == small;
    (is_small ? f.n_small : f.n_large)[s]++;
    if (in_core[i])
      (is_small ? f.n_small_core : f.n_large_core)[s]++;
    else
      (is_small ? f.n_small_shell : f.n_large_shell)[s]++;
    const double w = vol[i];
    sw[s] += w;
    sx[s] += w * p.x[i];
    sy[s] += w * p.y[i];
    sxx[s] += w * p.x[i] * p.x[i];
    syy[s] += w * p.y[i] * p.y[i];
    sxy[s] += w * p.x[i] * p.y[i];
    (is_small ? d_small : d_large) += d[i];
    d_all += d[i];
    count[is_small ? 0 : 1]++;
    (in_core[i] ? core_volume : shell_volume)[is_small ? 0 : 1] += w;
  }
  const double direction = omega < 0 ? -1.0 : 1.0;
  for (int s = 0; s < slices; ++s) {
    if (f.n_small[s] + f.n_large[s] < 3) continue;
    const double mx = sx[s] / sw[s], my = sy[s] / sw[s];
    const double cxx = sxx[s] / sw[s] - mx * mx, cyy = syy[s] / sw[s] - my * my,
                 cxy = sxy[s] / sw[s] - mx * my;
    f.angle[s] = direction * 0.5 * std::atan2(2 * cxy, cxx - cyy);
  }

  BedSummary& b = o.bed;
  for (std::size_t i = 0; i < n; ++i) {
    const double m = 1.0 / p.inv_mass[i], inertia = 1.0 / p.inv_inertia[i];
    b.kinetic += 0.5 * m * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]) +
                 0.5 * inertia * (p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i]);
  }
  const double mean_all = d_all / static_cast<double>(n);
  if (count[0] > 0 && count[1] > 0 && mean_all > 0)
    b.rsi = (d_large / count[1] - d_small / count[0]) / mean_all;
  b.com_angle = std::atan2(cx, -cy);
  const double core_total = core_volume[0] + core_volume[1], shell_total = shell_volume[0] + shell_volume[1];
  b.core_small = core_total > 0 ? core_volume[0] / core_total : 0.0;
  b.shell_small = shell_total > 0 ? shell_volume[0] / shell_total : 0.0;
  return o;
}

}  // namespace drumseg::dem
