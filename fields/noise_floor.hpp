// What a random mixture gives, at a DEM run's own slice contents: the noise of each slice's
// small-grain count and the value of Delta_seg (and its halves) that noise alone produces.
//
// The random mixture keeps each slice's solid volume V (its grains as counted, n_S v_S + n_L v_L)
// and gives its grains their species at random with the run's number fraction p of small grains:
// the slice then holds V / vbar grains on average (vbar = p v_S + (1 - p) v_L), n_S has mean
// p V / vbar, and its variance is (V / v_S)^2 times fields/slice_noise.hpp's random-mixture
// variance of the volume fraction at V / vbar grains. Equal sizes give the binomial N p (1 - p).
#pragma once

#include "fields/space_time.hpp"

#include <vector>

namespace drumseg::fields {

struct MixtureNoise {
  SpaceTimeField mean, sd;  // per frame and slice: the random mixture's n_S, mean and standard deviation
};

// From the small and large counts of a DEM run and the two species' grain volumes (any unit).
MixtureNoise mixture_noise(const SpaceTimeField& n_small, const SpaceTimeField& n_large, double v_small,
                           double v_large);

struct SegregationFloor {
  std::vector<double> total, left, right;  // per frame: the random mixture's expected Delta_seg
};

// The expected Delta_seg of the random mixture: each slice's n_S normal with the mixture's mean and
// sd, E|n_S - nbar| / nbar in closed form (the folded normal), nbar the mean of the slices' means,
// integrated over the slices as fields/metrics.hpp integrates the data (halves cut mid-slice count
// in part).
SegregationFloor segregation_floor(const MixtureNoise& noise);

}  // namespace drumseg::fields
