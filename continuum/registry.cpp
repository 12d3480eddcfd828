#include "continuum/registry.hpp"

#include <stdexcept>

namespace drumseg::continuum {

namespace {

struct Entry {
  const char* name;
  std::unique_ptr<Model> (*make)(const Grid&);
};

const Entry kModels[] = {
    {"cahn_hilliard", make_cahn_hilliard},
    {"aranson_tsimring", make_aranson_tsimring},
    {"core_mediated", make_core_mediated},
    {"radial_core", make_radial_core},
};

}  // namespace

std::vector<std::string> model_names() {
  std::vector<std::string> names;
  for (const Entry& e : kModels) names.emplace_back(e.name);
  return names;
}

std::unique_ptr<Model> make_model(const std::string& name, const Grid& grid) {
  for (const Entry& e : kModels)
    if (name == e.name) return e.make(grid);
  std::string known;
  for (const Entry& e : kModels) known += (known.empty() ? "" : ", ") + std::string(e.name);
  throw std::invalid_argument("unknown model \"" + name + "\" (known: " + known + ")");
}

}  // namespace drumseg::continuum
