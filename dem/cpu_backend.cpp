#include "dem/engine_parts.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace drumseg::dem {

namespace {
// CPU time of the process, all threads (for rebuild_time()).
double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
}  // namespace


CpuBackend::CpuBackend(EngineConfig config) : cfg_(std::move(config)), grid_(cfg_), pairs_(cfg_), plan_(cfg_) {
  const std::int32_t w = cfg_.ring_slots;
  if (w != 0 && (w < 64 || w > (1 << 24) || (w & (w - 1)) != 0))
    throw std::invalid_argument("ring_slots: " + std::to_string(w) + " is neither 0 nor a power of two from 64 to 2^24");
  if (!(cfg_.measure_ahead >= 0) || !std::isfinite(cfg_.measure_ahead))
    throw std::invalid_argument("measure_ahead: " + std::to_string(cfg_.measure_ahead) + " is not a number >= 0");
  drift_rounding_ = 2 * std::numeric_limits<double>::epsilon() *
                    (std::max(cfg_.drum_radius, cfg_.drum_length) + cfg_.skin);
}

int CpuBackend::threads() const { return omp_get_max_threads(); }

bool CpuBackend::parallel() const {
  return !one_thread_ && !cfg_.table.spring && static_cast<std::int64_t>(p_.size()) >= parallel_threshold &&
         grid_.layers().count >= parallel_layers;
}

void CpuBackend::add(Species s, double x, double y, double z, std::int64_t id) {
  const std::size_t i = p_.size();
  p_.resize(i + 1);
  p_.x[i] = x;
  p_.y[i] = y;
  p_.z[i] = z;
  p_.species[i] = s;
  p_.id[i] = id;
  p_.radius[i] = cfg_.species.radius[s];
  p_.inv_mass[i] = cfg_.species.inv_mass(s);
  p_.inv_inertia[i] = cfg_.species.inv_inertia(s);
  force_rebuild_ = true;
}

void CpuBackend::rebuild() { rebuild(true); }

void CpuBackend::rebuild_from_records() { rebuild(false); }

void CpuBackend::rebuild(bool columns) {
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = process_cpu_seconds();
  if (cfg_.table.spring) history_.resize(p_.size());
  in_team([&](const Team& team) {
    sort_by_cell(team, columns);
    if (columns) pack_all(team);
    build_lists(team);
  });
  force_rebuild_ = false;
  ++rebuilds_;
  rebuild_time_.wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rebuild_time_.cpu += process_cpu_seconds() - c0;
}

void CpuBackend::build_lists(const Team& team) {
  pairs_.build(team, grid_, p_.size(), p_.x.data(), p_.y.data(), p_.z.data(), p_.radius.data());
  set_reference(team, p_.x.data(), p_.y.data(), p_.z.data());
  plan_blocks(team);
}

bool CpuBackend::restore(Particles p, std::vector<double> ref_x, std::vector<double> ref_y,
                     std::vector<double> ref_z, std::int64_t step) {
  const std::size_t n = p.size();
  if (ref_x.size() != n || ref_y.size() != n || ref_z.size() != n)
    throw std::invalid_argument("checkpoint: reference positions do not match the particle count");
  p_ = std::move(p);
  if (cfg_.table.spring && history_.size() != n)
    throw std::invalid_argument("checkpoint: contact history for " + std::to_string(history_.size()) +
                                " grains, not " + std::to_string(n));
  ref_x_ = std::move(ref_x);
  ref_y_ = std::move(ref_y);
  ref_z_ = std::move(ref_z);
  in_team([&](const Team& team) { grid_.sort(team, n, ref_x_.data(), ref_y_.data(), ref_z_.data()); });
  step_ = step;
  if (!grid_.was_sorted()) {
    rebuild();
    return false;
  }
  in_team([&](const Team& team) {
    pack_all(team);
    pairs_.build(team, grid_, n, ref_x_.data(), ref_y_.data(), ref_z_.data(), p_.radius.data());
    plan_blocks(team);
  });
  force_rebuild_ = false;
  return true;
}


void CpuBackend::pack_range(std::int64_t i0, std::int64_t i1) {
  for (std::int64_t i = i0; i < i1; ++i) species_value_[i] = p_.species[i] == large ? 1.0 : 0.0;
  const kernel::GrainColumns c{p_.x.data(),  p_.y.data(),  p_.z.data(),  p_.radius.data(), p_.vx.data(),
                               p_.vy.data(), p_.vz.data(), p_.wx.data(), p_.wy.data(),     p_.wz.data(),
                               species_value_.data()};
  kernel::pack<kernel::native>(c, pos_.data(), mot_.data(), i0, i1);
}

void CpuBackend::store_columns(const kernel::GrainColumns& c, std::int64_t i0, std::int64_t count) {
  const std::pair<const double*, std::vector<double>*> fields[] = {
      {c.x, &p_.x}, {c.y, &p_.y}, {c.z, &p_.z}, {c.vx, &p_.vx}, {c.vy, &p_.vy},
      {c.vz, &p_.vz}, {c.wx, &p_.wx}, {c.wy, &p_.wy}, {c.wz, &p_.wz}};
  for (const auto& [from, to] : fields) std::copy_n(from, count, to->data() + i0);
}

void CpuBackend::pack_all(const Team& team) {
  if (team.lead()) {
    pos_.resize(p_.size());
    mot_.resize(p_.size());
    species_value_.resize(p_.size());
  }
  team.sync();
  const GrainRange r = thread_grains(static_cast<std::int64_t>(p_.size()));
  pack_range(r.first, r.second);
}

void CpuBackend::set_reference(const Team& team, const double* px, const double* py, const double* pz) {
  if (team.lead())
    for (auto* v : {&ref_x_, &ref_y_, &ref_z_}) v->resize(p_.size());
  team.sync();
  const GrainRange r = thread_grains(static_cast<std::int64_t>(p_.size()));
  std::copy(px + r.first, px + r.second, ref_x_.data() + r.first);
  std::copy(py + r.first, py + r.second, ref_y_.data() + r.first);
  std::copy(pz + r.first, pz + r.second, ref_z_.data() + r.first);
}

bool CpuBackend::list_due(double max_d2) {
  pairs_.mark_due();
  return force_rebuild_ || rebuild_due(max_d2);
}

bool CpuBackend::rebuild_due(double max_d2) const {
  // A pair can close by the sum of both grains' displacements: rebuild at half the skin.
  const double half_skin = 0.5 * cfg_.skin;
  return max_d2 > half_skin * half_skin;
}

void CpuBackend::compute_forces() {
  // A rebuild packs the records itself; otherwise the grains may have been changed from outside.
  if (force_rebuild_)
    rebuild();
  else
    in_team([&](const Team& team) { pack_all(team); });
  Run run;
  forces_and_close(Close::none, run);
}

Advanced CpuBackend::advance(std::int64_t steps, double max_overlap) {
  Advanced out;
  if (steps <= 0) return out;
  if (ref_x_.size() != p_.size()) rebuild();
  Run run;
  run.steps = steps;
  run.overlap_limit = max_overlap;
  kick_and_drift(run);
  while (run.done < run.steps) {
    if (list_due(run.max_d2)) {
      rebuild_from_records();
      run.travel = 0;  // the build's positions are the grains'
    }
    forces_and_close(Close::kick_and_drift, run);
  }
  out.steps = run.done;
  out.max_overlap = run.max_overlap;
  return out;
}

Energy CpuBackend::energy() const {
  Energy e;
  const std::size_t n = p_.size();
  const Vec3 g = cfg_.gravity;
  for (std::size_t i = 0; i < n; ++i) {
    const double m = 1.0 / p_.inv_mass[i], inertia = 1.0 / p_.inv_inertia[i];
    e.translational += 0.5 * m * (p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i] + p_.vz[i] * p_.vz[i]);
    e.rotational += 0.5 * inertia * (p_.wx[i] * p_.wx[i] + p_.wy[i] * p_.wy[i] + p_.wz[i] * p_.wz[i]);
    e.potential -= m * (g.x * p_.x[i] + g.y * p_.y[i] + g.z * p_.z[i]);
    const double r = p_.radius[i];
    const unsigned char s = p_.species[i];
    const double rho = std::sqrt(p_.x[i] * p_.x[i] + p_.y[i] * p_.y[i]);
    const double dcyl = rho + r - cfg_.drum_radius;
    if (dcyl > 0) e.elastic += 0.5 * cfg_.table.cylinder[s].k * dcyl * dcyl;
    if (!cfg_.periodic) {
      const double dlo = r - p_.z[i], dhi = p_.z[i] + r - cfg_.drum_length;
      if (dlo > 0) e.elastic += 0.5 * cfg_.table.cap[s].k * dlo * dlo;
      if (dhi > 0) e.elastic += 0.5 * cfg_.table.cap[s].k * dhi * dhi;
    }
  }
  const double l = cfg_.drum_length;
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const int i = pairs_.i()[k], j = pairs_.j()[k];
    double dx = p_.x[j] - p_.x[i], dy = p_.y[j] - p_.y[i], dz = p_.z[j] - p_.z[i];
    if (cfg_.periodic) dz = kernel::axial_image(dz, l);
    const double delta = p_.radius[i] + p_.radius[j] - std::sqrt(dx * dx + dy * dy + dz * dz);
    if (delta > 0) e.elastic += 0.5 * cfg_.table.pair[p_.species[i]][p_.species[j]].k * delta * delta;
  }
  return e;
}

std::string CpuBackend::describe_worst_contact() const {
  const Particles& p = p_;
  const double l = cfg_.drum_length;
  double worst = 0;
  std::string what = "no contact";
  const auto grain = [&](std::size_t i) {
    std::ostringstream os;
    os << "grain " << p.id[i] << " (" << (p.species[i] == small ? "S" : "L") << ", at x " << p.x[i] << " y " << p.y[i]
       << " z " << p.z[i] << ", speed "
       << std::sqrt(p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]) << " m/s)";
    return os.str();
  };
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const int i = pairs_.i()[k], j = pairs_.j()[k];
    double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i], dz = p.z[j] - p.z[i];
    if (cfg_.periodic) dz = kernel::axial_image(dz, l);
    const double ov = (p.radius[i] + p.radius[j] - std::sqrt(dx * dx + dy * dy + dz * dz)) /
                      std::min(p.radius[i], p.radius[j]);
    if (ov > worst) {
      worst = ov;
      what = grain(i) + " and " + grain(j);
    }
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.radius[i];
    const double walls[3] = {std::hypot(p.x[i], p.y[i]) + r - cfg_.drum_radius,
                             cfg_.periodic ? 0.0 : r - p.z[i], cfg_.periodic ? 0.0 : p.z[i] + r - l};
    const char* names[3] = {"the cylinder", "the cap at z = 0", "the cap at z = l"};
    for (int w = 0; w < 3; ++w)
      if (walls[w] / r > worst) {
        worst = walls[w] / r;
        what = grain(i) + " and " + names[w];
      }
  }
  std::ostringstream os;
  os << "overlap " << worst << " of a radius between " << what;
  return os.str();
}

}  // namespace drumseg::dem

