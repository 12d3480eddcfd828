#include "apps/figures.hpp"

#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace drumseg::apps {

// PLplot defaults to white ink on black; paper figures want the reverse.
std::unique_ptr<plstream> open_png(const std::string& path, int width, int height) {
  auto pls = std::make_unique<plstream>();
  pls->sdev("pngcairo");
  pls->sfnam(path.c_str());
  pls->spage(0, 0, width, height, 0, 0);
  pls->scol0(background, 255, 255, 255);
  pls->scol0(ink, 0, 0, 0);
  pls->scol0(small_colour, 230, 120, 20);
  pls->scol0(large_colour, 40, 90, 200);
  pls->scol0(wall_colour, 120, 120, 120);
  pls->init();
  return pls;
}

void write_cross_section(const fields::h5::File& run, const std::string& png_path) {
  const auto snaps = run.children("/snapshots");
  if (snaps.empty()) throw std::runtime_error(run.path() + ": no snapshots to draw");
  const std::string g = "/snapshots/" + snaps.back();
  const auto x = run.read<double>(g + "/x"), y = run.read<double>(g + "/y"), z = run.read<double>(g + "/z");
  const auto sp = run.read<std::uint8_t>(g + "/species");
  // A compact copy keeps no radii: they are the species'.
  std::vector<double> r;
  if (run.exists(g + "/radius")) {
    r = run.read<double>(g + "/radius");
  } else {
    const double radii[2] = {run.attr_double("/scene", "grains.small_radius"), run.attr_double("/scene", "grains.large_radius")};
    for (const std::uint8_t s : sp) r.push_back(radii[s == 0 ? 0 : 1]);
  }
  const double rd = run.attr_double("/scene", "drum.radius");
  const double cut = 0.5 * run.attr_double("/scene", "drum.length");
  const double rotation = run.attr_double(g, "rotations");

  auto pls = open_png(png_path, 800, 820);
  pls->adv(0);
  pls->vpas(0.14, 0.92, 0.08, 0.88, 1.0);
  pls->wind(-rd * 1e3, rd * 1e3, -rd * 1e3, rd * 1e3);
  pls->col0(ink);
  pls->box("bcnst", 0, 0, "bcnstv", 0, 0);
  std::ostringstream title;
  title.precision(1);
  title << std::fixed << "plane z = l/2 at rotation " << rotation;
  pls->lab("x [mm]", "y [mm]", title.str().c_str());
  pls->col0(wall_colour);
  pls->arc(0, 0, rd * 1e3, rd * 1e3, 0, 360, 0, false);
  // Each sphere the plane cuts shows as the disc of the cut, radius sqrt(R^2 - dz^2).
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double dz = z[i] - cut;
    if (std::abs(dz) >= r[i]) continue;
    const double rc = std::sqrt(r[i] * r[i] - dz * dz) * 1e3;
    pls->col0(sp[i] == 0 ? small_colour : large_colour);
    pls->arc(x[i] * 1e3, y[i] * 1e3, rc, rc, 0, 360, 0, true);
  }
  pls->col0(small_colour);
  pls->mtex("t", 0.6, 0.0, 0.0, "small grains");
  pls->col0(large_colour);
  pls->mtex("t", 0.6, 1.0, 1.0, "large grains");
}

}  // namespace drumseg::apps
