// Speed vs accuracy of the continuum integrators (CVODE BDF, ARKODE DIRK, explicit RK4) over
// tolerances and grid sizes, for a stationary case (cahn_hilliard, bands forming and merging) and
// an oscillating one (aranson_tsimring in its Hopf regime); the error is the largest difference of
// u at the end from a converged reference (CVODE, rtol 1e-11, 512 cells, interpolated to the
// coarse centres). Also the work per simulated rotation as the grid grows.
// Usage: continuum_speed OUTDIR  -> OUTDIR/continuum_speed.{csv,png}, OUTDIR/continuum_work.{csv,png}
#include "continuum/integrate.hpp"
#include "continuum/model_file.hpp"
#include "continuum/registry.hpp"

#include <plplot/plstream.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>

using namespace drumseg::continuum;

namespace {

struct Case {
  std::string label, model;
  std::map<std::string, double> parameters;
  double mean, noise, length, end;
};

const Case kCases[] = {
    {"stationary: cahn_hilliard", "cahn_hilliard", {{"eta", 0.5}}, 0.0, 0.05, 32.0, 100.0},
    {"oscillating: aranson_tsimring",
     "aranson_tsimring",
     {{"alpha", 3.0}, {"gamma", 0.05}, {"nu", 0.05}, {"theta0", 1.9}},
     -0.3, 0.001, 32.0, 150.0},
};

constexpr int kReferenceCells = 512;
constexpr double kReferenceRtol = 1e-11;

std::unique_ptr<Model> model_for(const Case& c, int cells) {
  auto m = make_model(c.model, {cells, c.length});
  for (const auto& [k, v] : c.parameters) m->set_parameter(k, v);
  return m;
}

// The same random start on every grid: the reference grid's noise averaged onto the coarse cells.
std::vector<double> start(const Case& c, const Model& m) {
  ModelFile f;
  f.grid = {kReferenceCells, c.length};
  f.initial.mean = c.mean;
  f.initial.noise = c.noise;
  auto fine = model_for(c, kReferenceCells);
  const std::vector<double> yf = initial_state(f, *fine);
  const int cells = m.grid().cells, r = kReferenceCells / cells;
  std::vector<double> u(cells, 0.0);
  for (int i = 0; i < kReferenceCells; ++i) u[i / r] += yf[fine->fields() * i] / r;
  std::vector<double> y(m.size());
  m.state_from_profile(u, y);
  return y;
}

struct Result {
  std::vector<double> u;  // field 0 at the end
  Statistics stats;
  double wall;
};

Result run(const Case& c, int cells, const SolverSettings& s, double end) {
  auto m = model_for(c, cells);
  const std::vector<double> y0 = start(c, *m);
  const auto t0 = std::chrono::steady_clock::now();
  const Trajectory tr = solve(*m, y0, 0.0, {end}, s);
  Result r;
  r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.stats = tr.statistics;
  for (int i = 0; i < cells; ++i) r.u.push_back(tr.y.back()[m->fields() * i]);
  return r;
}

// The reference's cell averages over each coarse cell: the start is built the same way.
double error_against(const std::vector<double>& u, const std::vector<double>& ref) {
  const std::size_t r = ref.size() / u.size();
  double err = 0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    double mean = 0;
    for (std::size_t j = 0; j < r; ++j) mean += ref[i * r + j] / r;
    err = std::max(err, std::abs(u[i] - mean));
  }
  return err;
}

struct Point {
  std::string method;
  int cells;
  double setting, error, wall;
  long steps, rhs;
  double time_error;  // against CVODE at rtol 1e-11 on the same grid: the integrator's own error
};

enum Colour { kBackground = 0, kInk = 1, kCvode = 2, kArkode = 3, kExplicit = 4, kGrey = 5 };

std::unique_ptr<plstream> png(const std::string& path, int width, int height) {
  auto p = std::make_unique<plstream>();
  p->sdev("pngcairo");
  p->sfnam(path.c_str());
  p->spage(0, 0, width, height, 0, 0);
  p->schr(0, 0.9);
  p->scol0(kBackground, 255, 255, 255);  // PLplot's default is white ink on black
  p->scol0(kInk, 0, 0, 0);
  p->scol0(kCvode, 200, 40, 40);
  p->scol0(kArkode, 40, 90, 200);
  p->scol0(kExplicit, 30, 150, 60);
  p->scol0(kGrey, 150, 150, 150);
  p->init();
  return p;
}

int colour_of(const std::string& m) { return m == "cvode" ? kCvode : m == "arkode" ? kArkode : kExplicit; }
// One symbol per grid (plpoin codes): o, +, x.
int symbol_of(int cells) { return cells == 32 ? 4 : cells == 64 ? 2 : 5; }

void legend(plstream& p, const std::vector<int>& grids) {
  const char* names[] = {"CVODE BDF", "ARKODE DIRK", "explicit RK4"};
  for (int k = 0; k < 3; ++k) {
    p.col0(kCvode + k);
    p.mtex("t", -1.5 - 1.3 * k, 0.03, 0.0, names[k]);
  }
  p.col0(kInk);
  std::string g = "symbols: ";
  for (int c : grids) g += std::to_string(c) + (c == grids.back() ? " cells" : ", ");
  p.mtex("t", -5.5, 0.03, 0.0, g.c_str());
}

void draw_speed(const std::string& path, const std::vector<std::vector<Point>>& cases, const std::vector<int>& grids) {
  auto p = png(path, 1400, 1100);
  p->ssub(2, 2);
  const char* ylabel[] = {"max |u - u#dref#u|, reference: 512 cells", "max |u - u#dref#u|, reference: same grid"};
  for (int row = 0; row < 2; ++row)
    for (std::size_t c = 0; c < cases.size(); ++c) {
      p->adv(0);
      p->vpor(0.14, 0.95, 0.12, 0.88);
      auto err = [&](const Point& q) { return std::max(row == 0 ? q.error : q.time_error, 1e-12); };
      double lo_w = 1e9, hi_w = 0, lo_e = 1e9, hi_e = 0;
      for (const Point& q : cases[c]) {
        lo_w = std::min(lo_w, q.wall);
        hi_w = std::max(hi_w, q.wall);
        lo_e = std::min(lo_e, err(q));
        hi_e = std::max(hi_e, err(q));
      }
      p->wind(std::floor(std::log10(lo_w)), std::ceil(std::log10(hi_w)), std::floor(std::log10(lo_e)),
              std::ceil(std::log10(hi_e)) + 2);  // headroom for the legend
      p->col0(kInk);
      p->box("bcnstl", 0, 0, "bcnstvl", 0, 0);
      p->lab("wall time [s]", ylabel[row], (kCases[c].label + (row == 0 ? ": total error" : ": time-integration error")).c_str());
      for (const Point& q : cases[c]) {
        PLFLT x = std::log10(q.wall), y = std::log10(err(q));
        p->col0(colour_of(q.method));
        p->poin(1, &x, &y, symbol_of(q.cells));
      }
      legend(*p, grids);
    }
}

void draw_work(const std::string& path, const std::vector<Point>& work) {
  auto p = png(path, 1400, 620);
  p->ssub(2, 1);
  const char* titles[] = {"right-hand sides per rotation", "wall time per rotation [s]"};
  for (int panel = 0; panel < 2; ++panel) {
    p->adv(0);
    p->vpor(0.17, 0.95, 0.12, 0.86);
    double lo = 1e30, hi = 0, lo_n = 1e9, hi_n = 0;
    for (const Point& q : work) {
      const double v = panel == 0 ? q.rhs / q.setting : q.wall / q.setting;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      lo_n = std::min<double>(lo_n, q.cells);
      hi_n = std::max<double>(hi_n, q.cells);
    }
    p->wind(std::log10(lo_n) - 0.1, std::log10(hi_n) + 0.1, std::floor(std::log10(lo)), std::ceil(std::log10(hi)) + 1);
    p->col0(kInk);
    p->box("bcnstl", 0, 0, "bcnstvl", 0, 0);
    p->lab("grid cells", titles[panel], "cahn_hilliard, L = 64 xi");
    for (const std::string m : {"cvode", "arkode", "explicit"}) {
      std::vector<PLFLT> x, y;
      for (const Point& q : work)
        if (q.method == m) {
          x.push_back(std::log10(q.cells));
          y.push_back(std::log10(panel == 0 ? q.rhs / q.setting : q.wall / q.setting));
        }
      p->col0(colour_of(m));
      p->line(static_cast<int>(x.size()), x.data(), y.data());
      p->poin(static_cast<int>(x.size()), x.data(), y.data(), 4);
    }
    const char* names[] = {"CVODE BDF", "ARKODE DIRK", "explicit RK4"};
    for (int k = 0; k < 3; ++k) {
      p->col0(kCvode + k);
      p->mtex("t", -1.5 - 1.3 * k, 0.03, 0.0, names[k]);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: continuum_speed OUTDIR\n";
    return 2;
  }
  const std::string out = argv[1];
  const std::vector<int> grids = {32, 64, 128};
  std::ofstream csv(out + "/continuum_speed.csv");
  csv << "case,method,cells,setting,error,time_error,wall_seconds,steps,rhs_evaluations\n";
  std::vector<std::vector<Point>> all;
  for (const Case& c : kCases) {
    SolverSettings ref;
    ref.rtol = kReferenceRtol;
    ref.atol = 1e-13;
    const Result reference = run(c, kReferenceCells, ref, c.end);
    std::vector<Point> points;
    auto record = [&](const std::string& method, int cells, double setting, const Result& r, const Result& same) {
      points.push_back({method, cells, setting, error_against(r.u, reference.u), r.wall, r.stats.steps,
                        r.stats.rhs_evaluations, error_against(r.u, same.u)});
      const Point& q = points.back();
      csv << c.model << "," << method << "," << cells << "," << setting << "," << q.error << "," << q.time_error
          << "," << q.wall << "," << q.steps << "," << q.rhs << "\n";
      std::cerr << c.model << " " << method << " " << cells << " " << setting << ": error " << q.error << ", "
                << q.wall << " s\n";
    };
    for (int cells : grids) {
      const Result same_grid = run(c, cells, ref, c.end);
      for (Method m : {Method::cvode, Method::arkode})
        for (double rtol : {1e-3, 1e-5, 1e-7, 1e-9}) {
          SolverSettings s;
          s.method = m;
          s.rtol = rtol;
          s.atol = rtol * 1e-2;  // u is O(1)
          record(method_name(m), cells, rtol, run(c, cells, s, c.end), same_grid);
        }
      for (double fraction : {0.9, 0.45}) {  // of the computed stability limit
        auto m = model_for(c, cells);
        SolverSettings s;
        s.method = Method::explicit_rk4;
        s.dt = fraction * explicit_step_limit(*m, 0.0, start(c, *m));
        record("explicit", cells, s.dt, run(c, cells, s, c.end), same_grid);
      }
    }
    all.push_back(points);
  }
  draw_speed(out + "/continuum_speed.png", all, grids);

  std::ofstream wcsv(out + "/continuum_work.csv");
  wcsv << "method,cells,rotations,steps_per_rotation,rhs_per_rotation,wall_seconds_per_rotation,explicit_dt_limit\n";
  std::vector<Point> work;
  const Case ch{"", "cahn_hilliard", {{"eta", 0.5}}, 0.0, 0.05, 64.0, 0};
  for (int cells : {64, 128, 256, 512}) {
    auto m = model_for(ch, cells);
    const double limit = explicit_step_limit(*m, 0.0, start(ch, *m));
    for (Method method : {Method::cvode, Method::arkode, Method::explicit_rk4}) {
      SolverSettings s;
      s.method = method;
      // The implicit runs go through band formation and merging (50 rotations); the explicit one
      // costs the same per rotation throughout, so a shorter stretch measures it.
      const double rotations = method == Method::explicit_rk4 ? std::min(50.0, 20000 * 0.5 * limit) : 50.0;
      const Result r = run(ch, cells, s, rotations);
      work.push_back({method_name(method), cells, rotations, 0, r.wall, r.stats.steps, r.stats.rhs_evaluations, 0});
      wcsv << method_name(method) << "," << cells << "," << rotations << "," << r.stats.steps / rotations << ","
           << r.stats.rhs_evaluations / rotations << "," << r.wall / rotations << "," << limit << "\n";
      std::cerr << "work " << method_name(method) << " " << cells << ": " << r.stats.rhs_evaluations / rotations
                << " rhs/rotation, " << r.wall / rotations << " s/rotation\n";
    }
  }
  draw_work(out + "/continuum_work.png", work);
  return 0;
}
