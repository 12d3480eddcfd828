// CVODE (from CVODES): variable-order BDF, Newton iterations with the banded direct solver and
// the model's analytic Jacobian (or SUNDIALS' banded difference quotients); optionally CVODES
// forward sensitivities dy/dp by the staggered corrector, with difference-quotient sensitivity
// right-hand sides that perturb the model's parameter array in place.
#include "continuum/steppers.hpp"
#include "continuum/sundials.hpp"

#include <cvodes/cvodes.h>
#include <cvodes/cvodes_ls.h>

#include <algorithm>
#include <cmath>

namespace drumseg::continuum::detail {

namespace {

struct CvodeMemory {
  void* mem;
  ~CvodeMemory() { CVodeFree(&mem); }
};

struct SensitivityVectors {
  N_Vector* v;
  int count;
  SensitivityVectors(N_Vector* vectors, int n) : v(vectors), count(n) {}
  SensitivityVectors(const SensitivityVectors&) = delete;
  SensitivityVectors& operator=(const SensitivityVectors&) = delete;
  ~SensitivityVectors() {
    if (v) N_VDestroyVectorArray(v, count);
  }
};

}  // namespace

Statistics run_cvode(Model& model, const std::vector<double>& y0, double t0, const std::vector<double>& times,
                     const SolverSettings& s, const FrameSink& frame, const std::vector<int>& sens,
                     const SensitivitySink& sensitivities,
                     const std::vector<std::vector<double>>& initial_sensitivities) {
  Context ctx;
  Vector y(y0, ctx);
  BandSolver band(model, y, ctx);
  CallbackData data{&model, {}, nullptr};
  CvodeMemory cv{CVodeCreate(CV_BDF, ctx)};
  if (!cv.mem) throw SolveError("CVodeCreate failed", exit_failed);
  double t = t0;
  auto ok = [&](int flag, const char* call) { check(flag, call, t, data, CVodeGetReturnFlagName); };
  ok(CVodeSetErrHandlerFn(cv.mem, error_callback, &data), "CVodeSetErrHandlerFn");
  ok(CVodeInit(cv.mem, rhs_callback, t0, y), "CVodeInit");
  ok(CVodeSStolerances(cv.mem, s.rtol, s.atol), "CVodeSStolerances");
  ok(CVodeSetUserData(cv.mem, &data), "CVodeSetUserData");
  ok(CVodeSetMaxNumSteps(cv.mem, s.max_steps), "CVodeSetMaxNumSteps");
  ok(CVodeSetLinearSolver(cv.mem, band.solver(), band.matrix()), "CVodeSetLinearSolver");
  if (s.analytic_jacobian) ok(CVodeSetJacFn(cv.mem, jacobian_callback), "CVodeSetJacFn");

  const int ns = static_cast<int>(sens.size());
  // The sensitivity arrays (clones of y) then take each step's vector operations in one pass over
  // all of them rather than one call per vector.
  if (ns > 0) ok(N_VEnableFusedOps_Serial(y, SUNTRUE), "N_VEnableFusedOps_Serial");
  const SensitivityVectors owned{ns > 0 ? N_VCloneVectorArray(ns, y) : nullptr, ns};
  if (ns > 0 && !owned.v) throw SolveError("N_VCloneVectorArray failed", exit_failed);
  std::vector<double> pbar;
  N_Vector* ys = owned.v;
  if (ns > 0) {
    for (int k = 0; k < ns; ++k) {
      N_VConst(0.0, ys[k]);
      if (initial_sensitivities.empty()) continue;
      if (initial_sensitivities[k].size() != y0.size()) throw SolveError("initial sensitivity of the wrong size", exit_refused);
      std::copy(initial_sensitivities[k].begin(), initial_sensitivities[k].end(), N_VGetArrayPointer(ys[k]));
    }
    ok(CVodeSensInit1(cv.mem, ns, CV_STAGGERED, nullptr, ys), "CVodeSensInit1");
    ok(CVodeSensEEtolerances(cv.mem), "CVodeSensEEtolerances");
    // The sensitivities stay in the error test: with the steps chosen for the state alone, the
    // oscillating aranson_tsimring fit of select_test no longer converged (the sensitivities to
    // an oscillation's period grow with time).
    ok(CVodeSetSensErrCon(cv.mem, SUNTRUE), "CVodeSetSensErrCon");
    // pbar scales the difference-quotient perturbations and the sensitivity tolerances, one per
    // sensitivity: the parameter's own magnitude, or 1 for a parameter that is zero.
    for (int index : sens) {
      const double v = std::abs(model.parameter_values()[index]);
      pbar.push_back(v > 0 ? v : 1.0);
    }
    ok(CVodeSetSensParams(cv.mem, model.parameter_values(), pbar.data(), const_cast<int*>(sens.data())),
       "CVodeSetSensParams");
  }
  auto report_sensitivities = [&](double at) {
    if (ns == 0) return;
    std::vector<std::vector<double>> out(ns);
    for (int k = 0; k < ns; ++k) {
      const double* p = N_VGetArrayPointer(ys[k]);
      out[k].assign(p, p + model.size());
    }
    sensitivities(at, out);
  };

  frame(t0, y0);
  report_sensitivities(t0);
  for (double tout : times) {
    if (tout <= t0) continue;
    ok(CVode(cv.mem, tout, y, &t, CV_NORMAL), "CVode");
    frame(t, y.values());
    if (ns > 0) {
      ok(CVodeGetSens(cv.mem, &t, ys), "CVodeGetSens");
      report_sensitivities(t);
    }
  }
  Statistics st;
  long nfe = 0, nfe_ls = 0, nfe_sens = 0;
  CVodeGetNumSteps(cv.mem, &st.steps);
  CVodeGetNumRhsEvals(cv.mem, &nfe);
  CVodeGetNumLinRhsEvals(cv.mem, &nfe_ls);
  if (ns > 0) CVodeGetNumRhsEvalsSens(cv.mem, &nfe_sens);
  st.rhs_evaluations = nfe + nfe_ls + nfe_sens;
  CVodeGetNumJacEvals(cv.mem, &st.jacobian_evaluations);
  return st;
}

}  // namespace drumseg::continuum::detail
