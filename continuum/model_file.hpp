// A model file (examples/continuum/*.toml): the model's name, its parameters as plain top-level
// keys (the names the fit reports), and the [drum], [grid], [initial] and [solver] sections.
// Unknown keys and bad values are rejected with the key's path in one line (ModelFileError);
// `--set key=value` (or `section.key=value`) overrides any key before validation.
#pragma once

#include "continuum/integrate.hpp"
#include "continuum/model.hpp"

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace drumseg::continuum {

class ModelFileError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

enum class Shape { random, mode, step };

struct InitialSpec {
  Shape shape = Shape::random;
  double mean = 0.0;       // mean of the conserved field u
  double noise = 0.01;     // random: uniform in [-noise, noise] about the mean (mean kept exact)
  std::int64_t seed = 1;
  int mode = 1;            // mode: cos(mode pi z / length), the no-flux eigenmodes
  double amplitude = 1e-3; // mode: its amplitude; step: the step is mean -+ amplitude
};

struct ModelFile {
  std::string path;         // where it was read from (for messages)
  std::string source_text;  // as given, with the --set lines appended as comments
  std::string model;
  Grid grid;
  double rotation_rate = 0.5;  // rev/s, converts rotations to seconds
  InitialSpec initial;
  SolverSettings solver;
  double rotations = 100.0;      // simulated time
  double output_interval = 1.0;  // rotations between frames
  std::vector<std::pair<std::string, double>> parameters;  // every model parameter, defaults included

  std::unique_ptr<Model> make_model() const;
  std::vector<double> output_times() const;  // output_interval, 2 output_interval, ..., rotations
  // Every key with its value (canonical, complete), for /scene/toml and the /scene attributes.
  std::vector<std::pair<std::string, std::variant<double, std::string>>> keys() const;
  std::string canonical_toml() const;
};

ModelFile parse_model_file(const std::string& text, const std::vector<std::string>& overrides,
                           const std::string& origin);
ModelFile read_model_file(const std::string& path, const std::vector<std::string>& overrides = {});

// The initial state the file describes (deterministic for a seed).
std::vector<double> initial_state(const ModelFile& file, const Model& model);

}  // namespace drumseg::continuum
