// The model registry: models are found by the names the model files use (`model = "..."`).
// A new model is one file that defines its factory plus one line in registry.cpp.
#pragma once

#include "continuum/model.hpp"

#include <memory>
#include <string>
#include <vector>

namespace drumseg::continuum {

std::unique_ptr<Model> make_cahn_hilliard(const Grid& grid);
std::unique_ptr<Model> make_aranson_tsimring(const Grid& grid);
std::unique_ptr<Model> make_core_mediated(const Grid& grid);
std::unique_ptr<Model> make_radial_core(const Grid& grid);

// Throws std::invalid_argument naming the known models for an unknown name.
std::unique_ptr<Model> make_model(const std::string& name, const Grid& grid);
std::vector<std::string> model_names();

}  // namespace drumseg::continuum
