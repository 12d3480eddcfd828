// Speed vs accuracy of the DEM time step (bench/dt_accuracy.sh runs it; bench/results/README.md
// reports it). Three measurements, each printing CSV rows (header with `header`):
//
//   dt_accuracy header
//   dt_accuracy restitution SCENE F...
//       per dt_fraction F: the relative restitution error (e_simulated - e_analytic) / e_analytic
//       of the five pairs, from head-on collisions at 0.2 m/s through the engine's force loop.
//   dt_accuracy energy SEED SECONDS F...
//       per F: elastic frictionless grains at random velocities (+-0.3 m/s) in the closed
//       270-grain drum of the energy tests; drift = (mean energy over the last tenth of SECONDS
//       - mean over the first tenth) / E0, and the largest |E - E0| / E0 (E0 counts the
//       potential energy from the drum's bottom, as the tests do).
//   dt_accuracy drum SCENE SEED ROTATIONS THREADS CASE...
//       pours and settles SCENE once with SEED (at the scene's own dt), then for each CASE
//       "F:implicit|explicit:SKIN_MM[:ROTATIONS]" rotates that same poured state ROTATIONS times
//       (the case's own, or the command's) with that
//       dt, tangential law and neighbour skin; sampled every 0.05 rotation: the dynamic angle of
//       repose (mean over the slices, averaged over the last rotation) and the radial segregation
//       index (at the end, and averaged over the last rotation); p-steps/s of the rotation loop,
//       observation included, as a run pays it. The instability guard of a run (overlap above
//       time.max_overlap, or a non-finite state) ends a case with status "unstable".
#include "dem/collision.hpp"
#include "dem/engine.hpp"
#include "dem/fill.hpp"
#include "dem/observe.hpp"
#include "fields/number.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

using namespace drumseg::dem;

namespace {

constexpr const char* kHeader =
    "test,seed,dt_fraction,tangential,skin_m,dt_s,dt_over_limit,gt_dt_over_mt_SS,err_SS,err_SL,err_LL,err_SW,"
    "err_LW,energy_drift,energy_maxdev,angle_deg,rsi_end,rsi_last_rot,status,steps,wall_s,psteps_per_s,threads,rotations";

double number(const std::string& text, const char* what) {
  if (const std::optional<double> v = drumseg::fields::whole_number(text)) return *v;
  throw std::invalid_argument(std::string(what) + ": not a number: " + text);
}

// "1/30" or "0.0333".
double fraction(const std::string& text) {
  const auto slash = text.find('/');
  if (slash == std::string::npos) return number(text, "dt_fraction");
  return number(text.substr(0, slash), "dt_fraction") / number(text.substr(slash + 1), "dt_fraction");
}

struct Row {
  std::string test;
  std::uint64_t seed = 0;
  double f = 0;
  std::string tangential;
  double skin = 0, dt = 0, dt_over_limit = 0, stiffness = 0;
  double err[5] = {NAN, NAN, NAN, NAN, NAN};
  double drift = NAN, maxdev = NAN, angle = NAN, rsi_end = NAN, rsi_mean = NAN;
  std::string status = "ok";
  std::int64_t steps = 0;
  double wall = NAN, rate = NAN;
  int threads = 1;
  double rotations = NAN;
};

void field(double v) {
  if (std::isfinite(v)) std::printf(",%.6g", v);
  else std::printf(",");
}

void print(const Row& r) {
  std::printf("%s,%llu,%.6g,%s,%.6g,%.6g,%.6g,%.6g", r.test.c_str(), static_cast<unsigned long long>(r.seed), r.f,
              r.tangential.c_str(), r.skin, r.dt, r.dt_over_limit, r.stiffness);
  for (double e : r.err) field(e);
  field(r.drift);
  field(r.maxdev);
  field(r.angle);
  field(r.rsi_end);
  field(r.rsi_mean);
  std::printf(",%s,%lld", r.status.c_str(), static_cast<long long>(r.steps));
  field(r.wall);
  field(r.rate);
  std::printf(",%d", r.threads);
  field(r.rotations);
  std::printf("\n");
  std::fflush(stdout);
}

Row describe(const std::string& test, const Scene& s) {
  const ContactTable t = make_contact_table(s);
  Row r;
  r.test = test;
  r.seed = s.seed;
  r.f = s.time.dt_fraction;
  r.tangential = name(s.contact.tangential);
  r.skin = s.neighbour.skin;
  r.dt = t.dt;
  r.dt_over_limit = t.dt / t.dt_limit;
  r.stiffness = t.summary[0].tangential_stiffness;
  return r;
}

void restitution(const std::string& path, const std::vector<std::string>& fractions) {
  for (const std::string& text : fractions) {
    Scene s = load_scene(path, {});
    s.time.dt_fraction = fraction(text);
    Row r = describe("restitution", s);
    const ContactTable t = make_contact_table(s);
    for (int k = 0; k < 5; ++k) {
      const double e = simulate_collision(s, static_cast<PairKind>(k), 0.2).restitution;
      r.err[k] = (e - t.summary[k].e_analytic) / t.summary[k].e_analytic;
    }
    print(r);
  }
}

// The energy tests' drum (tests/dem/test_engine.cpp): 270 grains, no damping, no friction.
Scene elastic_scene(std::uint64_t seed, double f) {
  Scene s;
  s.seed = seed;
  s.drum.radius = 0.03;
  s.drum.length = 0.05;
  s.grains.n_small = 240;
  s.grains.n_large = 30;
  s.contact.gamma0 = 0;
  s.contact.gamma_t = 0;
  s.friction = {0, 0, 0, 0, 0, 0, 0};
  s.time.dt_fraction = f;
  return s;
}

double total_energy(const Engine& e) {
  const Particles& p = e.particles();
  double lift = 0;
  for (std::size_t i = 0; i < p.size(); ++i) lift += -e.config().gravity.y * e.config().drum_radius / p.inv_mass[i];
  return e.energy().total() + lift;
}

void energy(std::uint64_t seed, double seconds, const std::vector<std::string>& fractions) {
  omp_set_num_threads(1);
  for (const std::string& text : fractions) {
    const Scene s = elastic_scene(seed, fraction(text));
    Row r = describe("energy", s);
    Engine e(engine_config(s));
    insert_grains(e, s);
    Random rng(seed + 10);
    Particles& p = e.particles();
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.vx[i] = rng.uniform(-0.3, 0.3);
      p.vy[i] = rng.uniform(-0.3, 0.3);
      p.vz[i] = rng.uniform(-0.3, 0.3);
    }
    const std::int64_t steps = std::llround(seconds / e.dt()), window = steps / 10;
    const double e0 = total_energy(e);
    double first = 0, last = 0, worst = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (std::int64_t k = 0; k < steps; ++k) {
      e.step();
      const double en = total_energy(e);
      if (k < window) first += en;
      if (k >= steps - window) last += en;
      worst = std::max(worst, std::abs(en - e0));
      if (!std::isfinite(en)) {
        r.status = "unstable";
        break;
      }
    }
    r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.steps = steps;
    r.rate = static_cast<double>(steps) * static_cast<double>(p.size()) / r.wall;
    r.drift = (last - first) / static_cast<double>(window) / e0;
    r.maxdev = worst / e0;
    print(r);
  }
}

struct DrumCase {
  double f;
  Tangential tangential;
  double skin;
  double rotations;  // 0 = the command's
};

DrumCase parse_case(const std::string& text) {
  std::vector<std::string> part;
  for (std::size_t from = 0;;) {
    const auto colon = text.find(':', from);
    part.push_back(text.substr(from, colon == std::string::npos ? std::string::npos : colon - from));
    if (colon == std::string::npos) break;
    from = colon + 1;
  }
  if (part.size() != 3 && part.size() != 4)
    throw std::invalid_argument("case must be F:implicit|explicit:SKIN_MM[:ROTATIONS]: " + text);
  if (part[1] != "implicit" && part[1] != "explicit") throw std::invalid_argument("case: unknown tangential law: " + part[1]);
  return {fraction(part[0]), part[1] == "implicit" ? Tangential::implicit : Tangential::explicit_,
          number(part[2], "skin") * 1e-3, part.size() == 4 ? number(part[3], "rotations") : 0.0};
}

void drum(const std::string& path, std::uint64_t seed, double rotations, int threads,
          const std::vector<std::string>& cases) {
  omp_set_num_threads(threads);
  Scene base = load_scene(path, {});
  base.seed = seed;
  Engine poured(engine_config(base));
  insert_grains(poured, base);
  const SettleReport settled = settle(poured, base);
  if (!settled.failure.empty()) throw std::runtime_error("unstable while settling: " + settled.failure);
  const double omega = 2 * std::numbers::pi * base.drum.rotation_rate;
  for (const std::string& text : cases) {
    const DrumCase c = parse_case(text);
    Scene s = base;
    s.time.dt_fraction = c.f;
    s.contact.tangential = c.tangential;
    s.neighbour.skin = c.skin;
    Row r = describe("drum", s);
    r.threads = threads;
    Engine e(engine_config(s));
    // The poured grains added afresh: the cell grid, and with it the order, depends on the skin.
    const Particles& q = poured.particles();
    for (std::size_t i = 0; i < q.size(); ++i) e.add(static_cast<Species>(q.species[i]), q.x[i], q.y[i], q.z[i], q.id[i]);
    Particles& p = e.particles();
    p.vx = q.vx, p.vy = q.vy, p.vz = q.vz, p.wx = q.wx, p.wy = q.wy, p.wz = q.wz;
    e.rebuild();
    e.compute_forces();
    e.set_omega(omega);
    const double steps_per_rotation = 1.0 / (base.drum.rotation_rate * e.dt());
    const double turns = c.rotations > 0 ? c.rotations : rotations;
    r.rotations = turns;
    const std::int64_t total = std::llround(turns * steps_per_rotation);
    const std::int64_t sample = std::max<std::int64_t>(1, std::llround(0.05 * steps_per_rotation));
    const std::int64_t last_rotation = total - std::llround(std::min(1.0, turns) * steps_per_rotation);
    double angle_sum = 0, rsi_sum = 0;
    int samples = 0;
    const auto t0 = std::chrono::steady_clock::now();
    std::int64_t k = 0;
    while (k < total) {
      e.step();
      ++k;
      if (!(e.contact_stats().max_overlap <= s.time.max_overlap)) {
        r.status = "unstable";
        break;
      }
      if (k % sample != 0) continue;
      const Observation o = observe(e.particles(), s.slice_count(), s.drum.length, s.output.core_fraction, omega);
      if (!std::isfinite(o.bed.rsi)) {
        r.status = "unstable";
        break;
      }
      r.rsi_end = o.bed.rsi;
      if (k < last_rotation) continue;
      double a = 0;
      int n = 0;
      for (double v : o.slices.angle)
        if (std::isfinite(v)) {
          a += v;
          ++n;
        }
      if (n > 0) {
        angle_sum += a / n * 180 / std::numbers::pi;
        rsi_sum += o.bed.rsi;
        ++samples;
      }
    }
    r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.steps = k;
    r.rate = static_cast<double>(k) * static_cast<double>(e.particles().size()) / r.wall;
    if (r.status == "ok" && samples > 0) {
      r.angle = angle_sum / samples;
      r.rsi_mean = rsi_sum / samples;
    } else {
      r.rsi_end = NAN;
    }
    print(r);
  }
}

int usage() {
  std::fprintf(stderr,
               "usage: dt_accuracy header | restitution SCENE F... | energy SEED SECONDS F... | "
               "drum SCENE SEED ROTATIONS THREADS F:implicit|explicit:SKIN_MM[:ROTATIONS]...\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> a(argv + 1, argv + argc);
  try {
    if (a.size() == 1 && a[0] == "header") {
      std::printf("%s\n", kHeader);
    } else if (a.size() >= 3 && a[0] == "restitution") {
      restitution(a[1], {a.begin() + 2, a.end()});
    } else if (a.size() >= 4 && a[0] == "energy") {
      energy(static_cast<std::uint64_t>(number(a[1], "seed")), number(a[2], "seconds"), {a.begin() + 3, a.end()});
    } else if (a.size() >= 6 && a[0] == "drum") {
      drum(a[1], static_cast<std::uint64_t>(number(a[2], "seed")), number(a[3], "rotations"),
           static_cast<int>(number(a[4], "threads")), {a.begin() + 5, a.end()});
    } else {
      return usage();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dt_accuracy: %s\n", e.what());
    return 2;
  }
  return 0;
}
