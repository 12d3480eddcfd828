#include "fields/space_time.hpp"

#include <numeric>
#include <stdexcept>
#include <string>

namespace drumseg::fields {

void SpaceTimeField::check(const char* what) const {
  if (z.empty() || rotations.empty()) throw std::invalid_argument(std::string(what) + ": empty field");
  if (values.size() != z.size() * rotations.size())
    throw std::invalid_argument(std::string(what) + ": field holds " + std::to_string(values.size()) +
                                " values, expected " + std::to_string(rotations.size()) + " x " +
                                std::to_string(z.size()));
  if (!(length > 0)) throw std::invalid_argument(std::string(what) + ": drum length must be positive");
}

SpaceTimeField frames_between(const SpaceTimeField& f, double from, double to) {
  SpaceTimeField out;
  out.z = f.z;
  out.length = f.length;
  for (std::size_t i = 0; i < f.n_t(); ++i) {
    if (f.rotations[i] < from || f.rotations[i] > to) continue;
    out.rotations.push_back(f.rotations[i]);
    const auto r = f.row(i);
    out.values.insert(out.values.end(), r.begin(), r.end());
  }
  return out;
}

std::vector<std::uint8_t> binary_space_time(const SpaceTimeField& c) {
  std::vector<std::uint8_t> pixels(c.values.size());
  for (std::size_t i = 0; i < c.n_t(); ++i) {
    const auto r = c.row(i);
    const double mean = std::accumulate(r.begin(), r.end(), 0.0) / static_cast<double>(r.size());
    for (std::size_t j = 0; j < r.size(); ++j) pixels[i * c.n_z() + j] = r[j] > mean ? 1 : 0;
  }
  return pixels;
}

}  // namespace drumseg::fields
