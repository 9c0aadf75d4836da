#pragma once
// Several depth frames of a still scene averaged into one: the ToF's range
// noise is temporal, so N frames divide it by about sqrt(N), and a pixel lost
// in one frame (glossy surfaces drop pixels at random) is read from the others.

#include <vector>

#include "binpick/core/types.hpp"

namespace binpick {

/// Per pixel: the mean of the readings within `max_spread_m` of their median,
/// where at least half the frames read the pixel (else 0, no measurement).
/// Amplitude: the mean of the frames'. Stamp: the first frame's (the one paired
/// with the colour frame). Frames of another size or depth unit than the first
/// are left out; an empty list gives an empty frame.
DepthFrame average_depth_frames(const std::vector<DepthFrame>& frames, double max_spread_m = 0.05);

}  // namespace binpick
