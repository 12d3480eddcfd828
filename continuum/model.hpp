// A continuum model of axial segregation: a method-of-lines system dy/dt = f(t, y) on a 1-D
// cell-centred grid in z, with its analytic banded Jacobian and the fields a run file records.
// The unknowns of one cell are stored together (y[field + fields() * cell]), so that every model's
// Jacobian is banded. Time is in drum rotations; lengths in metres (any unit in the tests).
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace drumseg::continuum {

struct Grid {
  int cells = 128;
  double length = 1.0;  // m
  double dz() const { return length / cells; }
  double centre(int i) const { return (i + 0.5) * dz(); }
};

// A model parameter: a plain key of the model file, and a name the fit reports.
struct Parameter {
  enum class Rule { any, positive, non_negative, fraction, flag };  // fraction: 0 < value < 1
  std::string name;
  double value;
  Rule rule;
  std::string unit;
  std::string meaning;
};

// Receives the entries of d(dy/dt)/dy; entries for the same (row, col) add up.
class JacobianSink {
public:
  virtual void add(int row, int col, double value) = 0;

protected:
  ~JacobianSink() = default;
};

struct OutputField {
  std::string name;  // dataset name under /fields
  std::string unit;
};

class Model {
public:
  Model(Grid grid, std::vector<Parameter> parameters);
  virtual ~Model() = default;

  virtual std::string_view name() const = 0;
  virtual int fields() const = 0;     // unknowns per cell
  virtual int bandwidth() const = 0;  // upper = lower half-bandwidth of the Jacobian
  virtual void rhs(double t, const double* y, double* ydot) const = 0;
  virtual void jacobian(double t, const double* y, JacobianSink& jac) const = 0;
  // The full state whose conserved field (field 0 of each cell) is `profile`; the other fields
  // start at their local equilibrium.
  virtual void state_from_profile(std::span<const double> profile, std::span<double> y) const = 0;
  // Field 0 is always c_small, the small-grain fraction of the slice.
  virtual std::vector<OutputField> output_fields() const;
  virtual void output_field(int which, double t, const double* y, double* out) const;

  const Grid& grid() const { return grid_; }
  int size() const { return fields() * grid_.cells; }
  const std::vector<Parameter>& parameter_list() const { return parameters_; }
  // The values the right-hand side reads; CVODES perturbs them in place for sensitivities.
  double* parameter_values() { return values_.data(); }
  int parameter_index(std::string_view name) const;  // -1 if unknown
  void set_parameter(std::string_view name, double value);

protected:
  double p(int index) const { return values_[index]; }
  // c_small = phi_mid + phi_amp * u for the conserved order parameter u.
  double small_fraction(double u) const;

private:
  Grid grid_;
  std::vector<Parameter> parameters_;
  std::vector<double> values_;
  int phi_mid_, phi_amp_;
};

// Parameters every model shares (their indices are 0..kCommonParameters-1, in this order).
enum CommonParameter { kD0, kXi, kEta, kPhiMid, kPhiAmp, kCommonParameters };
std::vector<Parameter> common_parameters();

}  // namespace drumseg::continuum
