// The three integrators behind integrate() and solve(). Internal to continuum/.
#pragma once

#include "continuum/integrate.hpp"

namespace drumseg::continuum::detail {

// Sensitivities at an output time: s[parameter][unknown].
using SensitivitySink = std::function<void(double t, const std::vector<std::vector<double>>& s)>;

Statistics run_cvode(Model& model, const std::vector<double>& y0, double t0, const std::vector<double>& times,
                     const SolverSettings& settings, const FrameSink& frame,
                     const std::vector<int>& sensitivity_parameters, const SensitivitySink& sensitivities,
                     const std::vector<std::vector<double>>& initial_sensitivities);
Statistics run_arkode(Model& model, const std::vector<double>& y0, double t0, const std::vector<double>& times,
                      const SolverSettings& settings, const FrameSink& frame);
Statistics run_explicit(Model& model, std::vector<double> y, double t0, const std::vector<double>& times,
                        const SolverSettings& settings, const FrameSink& frame);

}  // namespace drumseg::continuum::detail
