// Measures of a noise-free field's oscillation (a continuum model's limit cycle): when its bands
// have saturated, its period and its amplitude. The significance is the analysis's own
// (oscillation.hpp); these say what the oscillation is once it is there.
#pragma once

#include "fields/space_time.hpp"

namespace drumseg::fields {

// The band amplitude of each frame: the rms of c about the frame's mean along z, pooled over the
// trailing `span` rotations (a breathing pattern's rms dips twice a period; pooled over more than a
// period it does not). The saturated regime starts at the first frame from which it stays at or above
// `share` of its value in the last frame; returns that frame's rotation.
double saturation_start(const SpaceTimeField& c, double span, double share = 0.9);

// The period (rotations) from the field's autocorrelation in time, each slice's mean removed, pooled
// over slices: the lag of its first maximum after its first minimum, refined by a parabola through
// three lags. 0 when there is none within half the record.
double autocorrelation_period(const SpaceTimeField& c);

// In each slice the amplitude of the sinusoid of `period` (least squares over the largest whole number
// of periods from the first frame, where cos and sin are orthogonal), rms over the slices. Frames must
// be equally spaced and cover at least one period.
double oscillation_amplitude(const SpaceTimeField& c, double period);

}  // namespace drumseg::fields
