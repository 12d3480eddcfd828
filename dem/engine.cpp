// The facade's backends (dem/engine.hpp) and the grains' arrays.
#include "dem/engine.hpp"

#include "dem/cpu_backend.hpp"
#include "dem/serial_backend.hpp"
#include "dem/slab_backend.hpp"

#include <stdexcept>

namespace drumseg::dem {

void Particles::resize(std::size_t n) {
  for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz, &radius,
                  &inv_mass, &inv_inertia})
    v->resize(n, 0.0);
  species.resize(n, small);
  id.resize(n, 0);
  label.resize(n, 0);
}

std::unique_ptr<Backend> make_backend(EngineConfig config) {
  if (config.backend == EngineConfig::BackendKind::serial) return std::make_unique<SerialBackend>(std::move(config));
  if (config.backend == EngineConfig::BackendKind::slab) {
#if DRUMSEG_HAVE_MPI
    return make_slab_backend(std::move(config));
#else
    throw std::invalid_argument("the slab backend needs MPI, and this drumseg was built without it (DRUMSEG_MPI=OFF)");
#endif
  }
  return std::make_unique<CpuBackend>(std::move(config));
}

}  // namespace drumseg::dem
