// RAII for the SUNDIALS v6 objects the integrators share, the banded-Jacobian adapter and the
// capture of SUNDIALS' own error messages. Internal to continuum/.
#pragma once

#include "continuum/model.hpp"

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunmatrix/sunmatrix_band.h>

#include <exception>
#include <string>
#include <vector>

namespace drumseg::continuum::detail {

class Context {
public:
  Context();
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  operator SUNContext() const { return ctx_; }

private:
  SUNContext ctx_ = nullptr;
};

class Vector {
public:
  Vector(const std::vector<double>& values, SUNContext ctx);
  ~Vector();
  Vector(const Vector&) = delete;
  Vector& operator=(const Vector&) = delete;
  operator N_Vector() const { return v_; }
  std::vector<double> values() const;

private:
  N_Vector v_;
};

// A banded matrix of the model's bandwidth and its direct solver.
class BandSolver {
public:
  BandSolver(const Model& model, N_Vector y, SUNContext ctx);
  ~BandSolver();
  BandSolver(const BandSolver&) = delete;
  BandSolver& operator=(const BandSolver&) = delete;
  SUNMatrix matrix() const { return a_; }
  SUNLinearSolver solver() const { return ls_; }

private:
  SUNMatrix a_;
  SUNLinearSolver ls_;
};

// What the C callbacks see: the model, the last SUNDIALS message, an exception to rethrow.
struct CallbackData {
  Model* model;
  std::string message;
  std::exception_ptr error;
  long jacobian_evaluations = 0;
};

int rhs_callback(double t, N_Vector y, N_Vector ydot, void* data);
int jacobian_callback(double t, N_Vector y, N_Vector fy, SUNMatrix jac, void* data, N_Vector, N_Vector, N_Vector);
void error_callback(int code, const char* module, const char* function, char* message, void* data);

// Throws SolveError "<solver> failed at t = T: <FLAG NAME>: <message>" for flag < 0.
void check(int flag, const char* call, double t_reached, CallbackData& data, char* (*flag_name)(long));

}  // namespace drumseg::continuum::detail
