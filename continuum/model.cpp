#include "continuum/model.hpp"

#include <stdexcept>

namespace drumseg::continuum {

std::vector<Parameter> common_parameters() {
  using R = Parameter::Rule;
  return {
      {"D0", 1.0, R::positive, "m^2/rotation", "bulk segregation diffusivity (sets the time scale xi^2/D0)"},
      {"xi", 1.0, R::positive, "m", "interface length (the tanh width of a band edge is sqrt(2) xi)"},
      {"eta", 0.0, R::any, "1", "wall affinity: xi du/dn = eta at the end walls; > 0 makes small-grain end bands"},
      {"phi_mid", 0.5, R::positive, "1", "small-grain fraction midway between the two band plateaux"},
      {"phi_amp", 0.4, R::positive, "1", "half the difference of the plateaux: c_small = phi_mid + phi_amp u"},
  };
}

Model::Model(Grid grid, std::vector<Parameter> parameters)
    : grid_(grid), parameters_(std::move(parameters)) {
  for (const Parameter& q : parameters_) values_.push_back(q.value);
  phi_mid_ = parameter_index("phi_mid");
  phi_amp_ = parameter_index("phi_amp");
}

int Model::parameter_index(std::string_view name) const {
  for (std::size_t i = 0; i < parameters_.size(); ++i)
    if (parameters_[i].name == name) return static_cast<int>(i);
  return -1;
}

void Model::set_parameter(std::string_view name, double value) {
  const int i = parameter_index(name);
  if (i < 0) throw std::invalid_argument(std::string(name) + ": not a parameter of " + std::string(this->name()));
  values_[i] = value;
}

double Model::small_fraction(double u) const { return values_[phi_mid_] + values_[phi_amp_] * u; }

std::vector<OutputField> Model::output_fields() const { return {{"c_small", "small-grain volume fraction"}}; }

void Model::output_field(int, double, const double* y, double* out) const {
  for (int i = 0; i < grid_.cells; ++i) out[i] = small_fraction(y[fields() * i]);
}

}  // namespace drumseg::continuum
