#include "continuum/sundials.hpp"

#include "continuum/integrate.hpp"

#include <cstdlib>
#include <sstream>

namespace drumseg::continuum::detail {

Context::Context() {
  if (SUNContext_Create(nullptr, &ctx_) != 0) throw SolveError("SUNContext_Create failed", exit_failed);
}
Context::~Context() { SUNContext_Free(&ctx_); }

Vector::Vector(const std::vector<double>& values, SUNContext ctx)
    : v_(N_VNew_Serial(static_cast<sunindextype>(values.size()), ctx)) {
  if (!v_) throw SolveError("N_VNew_Serial failed", exit_failed);
  std::copy(values.begin(), values.end(), N_VGetArrayPointer(v_));
}
Vector::~Vector() { N_VDestroy(v_); }

std::vector<double> Vector::values() const {
  const double* p = N_VGetArrayPointer(v_);
  return {p, p + N_VGetLength(v_)};
}

BandSolver::BandSolver(const Model& model, N_Vector y, SUNContext ctx)
    : a_(SUNBandMatrix(model.size(), model.bandwidth(), model.bandwidth(), ctx)),
      ls_(a_ ? SUNLinSol_Band(y, a_, ctx) : nullptr) {
  if (!a_ || !ls_) throw SolveError("SUNBandMatrix/SUNLinSol_Band failed", exit_failed);
}
BandSolver::~BandSolver() {
  SUNLinSolFree(ls_);
  SUNMatDestroy(a_);
}

namespace {

class BandMatrixSink final : public JacobianSink {
public:
  BandMatrixSink(SUNMatrix a, int bandwidth) : a_(a), bandwidth_(bandwidth) {}
  void add(int row, int col, double value) override {
    if (std::abs(row - col) > bandwidth_) {
      std::ostringstream what;
      what << "Jacobian entry (" << row << ", " << col << ") outside the band " << bandwidth_;
      throw std::logic_error(what.str());
    }
    SM_ELEMENT_B(a_, row, col) += value;
  }

private:
  SUNMatrix a_;
  int bandwidth_;
};

}  // namespace

int rhs_callback(double t, N_Vector y, N_Vector ydot, void* data) {
  auto* d = static_cast<CallbackData*>(data);
  try {
    d->model->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    return 0;
  } catch (...) {
    d->error = std::current_exception();
    return -1;
  }
}

int jacobian_callback(double t, N_Vector y, N_Vector, SUNMatrix jac, void* data, N_Vector, N_Vector, N_Vector) {
  auto* d = static_cast<CallbackData*>(data);
  try {
    SUNMatZero(jac);
    BandMatrixSink sink(jac, d->model->bandwidth());
    d->model->jacobian(t, N_VGetArrayPointer(y), sink);
    ++d->jacobian_evaluations;
    return 0;
  } catch (...) {
    d->error = std::current_exception();
    return -1;
  }
}

void error_callback(int, const char*, const char*, char* message, void* data) {
  static_cast<CallbackData*>(data)->message = message;
}

void check(int flag, const char* call, double t_reached, CallbackData& data, char* (*flag_name)(long)) {
  if (flag >= 0) return;
  if (data.error) std::rethrow_exception(data.error);
  char* name = flag_name(flag);  // SUNDIALS allocates the name with malloc
  std::ostringstream what;
  what << call << " failed at t = " << t_reached << " rotations: " << (name ? name : "unknown flag");
  std::free(name);
  if (!data.message.empty()) what << ": " << data.message;
  throw SolveError(what.str(), exit_failed);
}

}  // namespace drumseg::continuum::detail
