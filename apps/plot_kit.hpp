// The drawing primitives the report's and the campaign's figures share (PLplot, colour map 0 of
// apps/figures.hpp and a cycle of series colours after it).
#pragma once

#include "fields/space_time.hpp"

#include <plplot/plstream.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace drumseg::apps::plot {

inline constexpr double cm = 100;  // metres to centimetres on the axes

// A PNG page with the series colours set, cleared for drawing.
std::unique_ptr<plstream> page(const std::string& png, int width = 900, int height = 700);
// Colour map 0 index of the k-th series (cycles through six).
int series(int k);
// v with a fixed number of decimals.
std::string fixed(double v, int digits);
// Colour map 1: 0 white to 1 black, as the paper's plots (black = rich in small grains).
void grey_map(plstream& pls);
// values[frame][slice] as an image over z (x, cm) and rotations (y), in the current window, colour
// map 1 spanning lo to hi (values beyond take its end colours).
void draw_image(plstream& pls, const fields::SpaceTimeField& f, const std::vector<double>& v, double lo, double hi);
// The viewport and window of a one-field space-time page.
void space_time_axes(plstream& pls, const fields::SpaceTimeField& f);
// A vertical grey bar from lo (white) to hi (black) at the right of a space-time page.
void grey_bar(plstream& pls, double lo, double hi, const char* label);
void plot_series(plstream& pls, const std::vector<double>& x, const std::vector<double>& y, int colour);
void vertical_line(plstream& pls, double x, double y0, double y1, int colour, int style);
// Legend entries as coloured lines of text stacked above the frame, left-aligned.
void top_legend(plstream& pls, const std::vector<std::pair<std::string, int>>& entries, double base = 0.6);
// A one-panel page's frame: viewport, window, box and labels.
void frame_axes(plstream& pls, double x0, double x1, double y0, double y1, const char* xl, const char* yl,
                const char* ybox = "bcnstv");

}  // namespace drumseg::apps::plot
