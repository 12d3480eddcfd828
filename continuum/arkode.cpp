// ARKODE's ARKStep as a fully implicit, adaptive DIRK (SUNDIALS' default 4th-order SDIRK), with
// Newton iterations on the same banded direct solver and analytic Jacobian as CVODE. The whole
// right-hand side is implicit: the stiff part is the fourth-order operator itself, and an IMEX
// split would leave an explicit dz^-2 limit (research/continuum_models.md sec. 7).
#include "continuum/steppers.hpp"
#include "continuum/sundials.hpp"

#include <arkode/arkode_arkstep.h>

namespace drumseg::continuum::detail {

namespace {

struct ArkodeMemory {
  void* mem;
  ~ArkodeMemory() { ARKStepFree(&mem); }
};

}  // namespace

Statistics run_arkode(Model& model, const std::vector<double>& y0, double t0, const std::vector<double>& times,
                      const SolverSettings& s, const FrameSink& frame) {
  Context ctx;
  Vector y(y0, ctx);
  BandSolver band(model, y, ctx);
  CallbackData data{&model, {}, nullptr};
  ArkodeMemory ark{ARKStepCreate(nullptr, rhs_callback, t0, y, ctx)};
  if (!ark.mem) throw SolveError("ARKStepCreate failed", exit_failed);
  double t = t0;
  auto ok = [&](int flag, const char* call) { check(flag, call, t, data, ARKStepGetReturnFlagName); };
  ok(ARKStepSetErrHandlerFn(ark.mem, error_callback, &data), "ARKStepSetErrHandlerFn");
  ok(ARKStepSStolerances(ark.mem, s.rtol, s.atol), "ARKStepSStolerances");
  ok(ARKStepSetUserData(ark.mem, &data), "ARKStepSetUserData");
  ok(ARKStepSetMaxNumSteps(ark.mem, s.max_steps), "ARKStepSetMaxNumSteps");
  ok(ARKStepSetLinearSolver(ark.mem, band.solver(), band.matrix()), "ARKStepSetLinearSolver");
  if (s.analytic_jacobian) ok(ARKStepSetJacFn(ark.mem, jacobian_callback), "ARKStepSetJacFn");

  frame(t0, y0);
  for (double tout : times) {
    if (tout <= t0) continue;
    ok(ARKStepEvolve(ark.mem, tout, y, &t, ARK_NORMAL), "ARKStepEvolve");
    frame(t, y.values());
  }
  Statistics st;
  long nfe = 0, nfi = 0, nfi_ls = 0;
  ARKStepGetNumSteps(ark.mem, &st.steps);
  ARKStepGetNumRhsEvals(ark.mem, &nfe, &nfi);
  ARKStepGetNumLinRhsEvals(ark.mem, &nfi_ls);
  st.rhs_evaluations = nfe + nfi + nfi_ls;
  ARKStepGetNumJacEvals(ark.mem, &st.jacobian_evaluations);
  return st;
}

}  // namespace drumseg::continuum::detail
