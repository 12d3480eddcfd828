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

namespace {

// Volume-weighted first and second moments of a set of grains' (x, y).
struct Moments {
  double w = 0, x = 0, y = 0, xx = 0, yy = 0, xy = 0;
  int count = 0;
  void add(double wi, double xi, double yi) {
    w += wi;
    x += wi * xi;
    y += wi * yi;
    xx += wi * xi * xi;
    yy += wi * yi * yi;
    xy += wi * xi * yi;
    ++count;
  }
  void add(const Moments& o) {
    w += o.w;
    x += o.x;
    y += o.y;
    xx += o.xx;
    yy += o.yy;
    xy += o.xy;
    count += o.count;
  }
};

// A slice's bed cross-section as an ellipse: its centroid and the inverse of its covariance. The
// core is the grains of smallest Mahalanobis distance, so a bed that is shifted, tilted or fuller
// in one slice than in another has its core placed by its own shape.
struct Section {
  double cx = 0, cy = 0;
  double ixx = 1, iyy = 1, ixy = 0;  // inverse covariance (isotropic when the shape is unknown)

  explicit Section(const Moments& m) {
    if (m.w <= 0) return;
    cx = m.x / m.w;
    cy = m.y / m.w;
    const double cxx = m.xx / m.w - cx * cx, cyy = m.yy / m.w - cy * cy, cxy = m.xy / m.w - cx * cy;
    const double det = cxx * cyy - cxy * cxy;
    // Fewer grains than make a shape, or a degenerate one (grains in a line): distance alone.
    if (m.count >= min_grains && det > 1e-12 * (cxx + cyy) * (cxx + cyy)) {
      ixx = cyy / det;
      iyy = cxx / det;
      ixy = -cxy / det;
    }
  }
  double distance2(double x, double y) const {
    const double dx = x - cx, dy = y - cy;
    return ixx * dx * dx + 2 * ixy * dx * dy + iyy * dy * dy;
  }
  static constexpr int min_grains = 6;
};

}  // namespace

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
  std::vector<int> slice(n);
  std::vector<Moments> own(slices);
  double vtot = 0, cx = 0, cy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    vol[i] = p.radius[i] * p.radius[i] * p.radius[i];
    slice[i] = slice_of(p.z[i], slices, length);
    own[slice[i]].add(vol[i], p.x[i], p.y[i]);
    vtot += vol[i];
    cx += vol[i] * p.x[i];
    cy += vol[i] * p.y[i];
  }
  cx /= vtot;
  cy /= vtot;

  // Each slice's shape from it and its two neighbours: a slice one small grain thick holds too
  // few grains for a steady second moment.
  std::vector<Section> section;
  section.reserve(slices);
  for (int s = 0; s < slices; ++s) {
    Moments m = own[s];
    if (s > 0) m.add(own[s - 1]);
    if (s + 1 < slices) m.add(own[s + 1]);
    section.emplace_back(m);
  }

  // Per slice, the grains nearest its section's centre (in its own metric) holding core_fraction
  // of the slice's solid volume form the core; ties go by id, so the split is deterministic.
  std::vector<double> d2(n);
  for (std::size_t i = 0; i < n; ++i) d2[i] = section[slice[i]].distance2(p.x[i], p.y[i]);
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (slice[a] != slice[b]) return slice[a] < slice[b];
    return d2[a] < d2[b] || (d2[a] == d2[b] && p.id[a] < p.id[b]);
  });
  std::vector<char> in_core(n, 0);
  std::vector<double> acc(slices, 0);
  for (std::size_t k : order) {
    const int s = slice[k];
    if (acc[s] >= core_fraction * own[s].w) continue;
    in_core[k] = 1;
    acc[s] += vol[k];
  }

  double d_small = 0, d_large = 0, d_all = 0;
  std::int64_t count[2] = {0, 0};
  double core_volume[2] = {0, 0}, shell_volume[2] = {0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    const int s = slice[i];
    const bool is_small = p.species[i] == small;
    (is_small ? f.n_small : f.n_large)[s]++;
    if (in_core[i])
      (is_small ? f.n_small_core : f.n_large_core)[s]++;
    else
      (is_small ? f.n_small_shell : f.n_large_shell)[s]++;
    const double d = std::hypot(p.x[i] - section[s].cx, p.y[i] - section[s].cy);
    (is_small ? d_small : d_large) += d;
    d_all += d;
    count[is_small ? 0 : 1]++;
    (in_core[i] ? core_volume : shell_volume)[is_small ? 0 : 1] += vol[i];
  }
  const double direction = omega < 0 ? -1.0 : 1.0;
  for (int s = 0; s < slices; ++s) {
    if (f.n_small[s] + f.n_large[s] < 3) continue;
    const Moments& m = own[s];
    const double mx = m.x / m.w, my = m.y / m.w;
    const double cxx = m.xx / m.w - mx * mx, cyy = m.yy / m.w - my * my, cxy = m.xy / m.w - mx * my;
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
