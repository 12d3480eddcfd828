#include "apps/plot_kit.hpp"

#include "apps/figures.hpp"

#include <algorithm>
#include <sstream>

namespace drumseg::apps::plot {

namespace {

// Colour map 0 entries past figures.hpp's, for curves and origins.
constexpr int first_series_colour = 5;
constexpr int series_colours = 6;
const int series_rgb[series_colours][3] = {{220, 170, 0}, {30, 90, 200}, {130, 130, 130},
                                           {200, 40, 40}, {40, 160, 70}, {150, 60, 170}};

}  // namespace

std::unique_ptr<plstream> page(const std::string& png, int width, int height) {
  auto pls = open_png(png, width, height);
  for (int k = 0; k < series_colours; ++k)
    pls->scol0(first_series_colour + k, series_rgb[k][0], series_rgb[k][1], series_rgb[k][2]);
  pls->adv(0);
  return pls;
}

int series(int k) { return first_series_colour + k % series_colours; }

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s.precision(digits);
  s << std::fixed << v;
  return s.str();
}

void grey_map(plstream& pls) {
  PLFLT pos[2] = {0, 1}, r[2] = {1, 0}, g[2] = {1, 0}, b[2] = {1, 0};
  pls.scmap1n(256);
  pls.scmap1l(true, 2, pos, r, g, b, nullptr);
}

void draw_image(plstream& pls, const fields::SpaceTimeField& f, const std::vector<double>& v, double lo, double hi) {
  const auto nz = static_cast<PLINT>(f.n_z()), nt = static_cast<PLINT>(f.n_t());
  std::vector<std::vector<PLFLT>> columns(f.n_z(), std::vector<PLFLT>(f.n_t()));
  std::vector<const PLFLT*> rows;
  for (std::size_t j = 0; j < f.n_z(); ++j) {
    for (std::size_t i = 0; i < f.n_t(); ++i) columns[j][i] = v[i * f.n_z() + j];
    rows.push_back(columns[j].data());
  }
  const double r0 = f.rotations.front(), r1 = f.rotations.back();
  // imagefr, not image: image scales the colours to the data's own range whatever lo and hi say,
  // so that a colour bar drawn from lo to hi would mislabel them. Every datum is drawn (z from the
  // data's range); values beyond lo and hi take the map's end colours.
  const auto [least, most] = std::minmax_element(v.begin(), v.end());
  const double z0 = v.empty() ? lo : std::min(lo, *least), z1 = v.empty() ? hi : std::max(hi, *most);
  pls.imagefr(rows.data(), nz, nt, 0, f.length * cm, r0, r1, z0, z1, lo, hi, nullptr, nullptr);
}

void space_time_axes(plstream& pls, const fields::SpaceTimeField& f) {
  pls.vpor(0.13, 0.84, 0.1, 0.9);
  pls.wind(0, f.length * cm, f.rotations.front(), f.rotations.back());
}

void grey_bar(plstream& pls, double lo, double hi, const char* label) {
  pls.vpor(0.87, 0.9, 0.1, 0.9);
  pls.wind(0, 1, lo, hi);
  std::vector<PLFLT> column(64);
  for (std::size_t i = 0; i < column.size(); ++i) column[i] = lo + (hi - lo) * static_cast<double>(i) / 63.0;
  const PLFLT* rows[2] = {column.data(), column.data()};  // PLplot draws no image one column wide
  pls.image(rows, 2, 64, 0, 1, lo, hi, lo, hi, 0, 1, lo, hi);
  pls.col0(ink);
  pls.box("bc", 0, 0, "bcmstv", 0, 0);
  pls.mtex("r", 4.0, 0.5, 0.5, label);
}

void plot_series(plstream& pls, const std::vector<double>& x, const std::vector<double>& y, int colour) {
  std::vector<PLFLT> xs(x.begin(), x.end()), ys(y.begin(), y.end());
  pls.col0(colour);
  pls.line(static_cast<PLINT>(xs.size()), xs.data(), ys.data());
}

void vertical_line(plstream& pls, double x, double y0, double y1, int colour, int style) {
  PLFLT xs[2] = {x, x}, ys[2] = {y0, y1};
  pls.col0(colour);
  pls.lsty(style);
  pls.line(2, xs, ys);
  pls.lsty(1);
}

void top_legend(plstream& pls, const std::vector<std::pair<std::string, int>>& entries, double base) {
  for (std::size_t k = 0; k < entries.size(); ++k) {
    pls.col0(entries[k].second);
    pls.mtex("t", base + 1.4 * static_cast<double>(entries.size() - 1 - k), 0.0, 0.0, entries[k].first.c_str());
  }
  pls.col0(ink);
}

void frame_axes(plstream& pls, double x0, double x1, double y0, double y1, const char* xl, const char* yl,
                const char* ybox) {
  pls.vpor(0.12, 0.95, 0.1, 0.8);
  pls.wind(x0, x1, y0, y1);
  pls.col0(ink);
  pls.box("bcnst", 0, 0, ybox, 0, 0);
  pls.lab(xl, yl, "");
}

}  // namespace drumseg::apps::plot
