// cells, frames, noise_u, margin, replicas, exceeding the margin, exceeding 10
// written by: build/bench/selection_margin 40 RAW.csv TABLE.inc (grid points 0-2; stopped in 3)
// and: build/bench/selection_margin 40 RAW.csv TABLE.inc 4
{12, 28, 0.1395, 0.000, 40, 2, 0},
{12, 56, 0.1378, 0.000, 40, 0, 0},
{24, 28, 0.1421, 0.607, 40, 2, 0},
{12, 28, 0.0697, 0.000, 40, 1, 0},
