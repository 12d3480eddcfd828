// A fit record for the end-to-end tests, standing in for `drumseg fit`: the model file's own
// parameters as the "fitted" ones, its trajectory as the fitted field (equal to the observed
// one: the run file was solved from the same file), and the state at the file's end.
// Usage: drumseg_fit_fixture [--undetermined] RUN.h5 MODEL.toml [key=value ...]
// --undetermined records D0 as not determined by the data (what predict must refuse).
#include "continuum/model_file.hpp"
#include "coupling/fit_record.hpp"

#include <iostream>
#include <string>

int main(int argc, char** argv) {
  using namespace drumseg;
  const bool undetermined = argc > 1 && std::string(argv[1]) == "--undetermined";
  if (undetermined) --argc, ++argv;
  if (argc < 3) {
    std::cerr << "usage: drumseg_fit_fixture RUN.h5 MODEL.toml [key=value ...]\n";
    return 2;
  }
  try {
    const continuum::ModelFile file = continuum::read_model_file(argv[2], std::vector<std::string>(argv + 3, argv + argc));
    auto model = file.make_model();
    const auto times = file.output_times();
    const auto traj = continuum::solve(*model, continuum::initial_state(file, *model), 0.0, times, file.solver);
    coupling::FitRecord fit;
    fit.model = file.model;
    fit.cells = file.grid.cells;
    fit.length = file.grid.length;
    fit.parameters = file.parameters;
    fit.fitted = {"D0"};
    fit.values = {model->parameter_values()[continuum::kD0]};
    fit.stderrs = {0};
    fit.lower = fit.upper = fit.values;  // the file's own value: determined exactly
    fit.status = {undetermined ? "undetermined" : "determined"};
    fit.interval_method = "profile";
    fit.noise_model = "frame differences";
    fit.correlation = {1};
    fit.from_rotations = 0;
    fit.to_rotations = times.back();
    fit.holdout_from_rotations = fit.holdout_to_rotations = times.back();
    std::vector<double> row(file.grid.cells);
    for (std::size_t k = 0; k < traj.times.size(); ++k) {
      fit.rotations.push_back(traj.times[k]);
      model->output_field(0, traj.times[k], traj.y[k].data(), row.data());
      fit.fitted_field.insert(fit.fitted_field.end(), row.begin(), row.end());
    }
    fit.observed = fit.fitted_field;
    fit.residual.assign(fit.fitted_field.size(), 0.0);
    fit.observations = static_cast<long>(fit.residual.size());
    fit.aic = -1000;
    fit.bic = -990;
    fit.converged = true;
    fit.end_state = traj.y.back();
    fit.end_state_rotations = traj.times.back();
    fields::h5::File run = fields::h5::File::open(argv[1], fields::h5::File::Mode::read_write);
    coupling::write_fit(run, fit);
  } catch (const std::exception& e) {
    std::cerr << "drumseg_fit_fixture: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
