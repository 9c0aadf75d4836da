#pragma once
// Scene generators: the arrangements of issue 3, each placing boxes only
// where they rest honestly (on the floor, on boxes, against a neighbour or a
// wall held by friction), never interpenetrating.

#include <cstdint>
#include <vector>

#include "physics.hpp"

#include "binpick/sim/options.hpp"
#include "binpick/sim/world.hpp"

namespace binpick::sim {

/// A small portable generator (the standard distributions differ between
/// library implementations; scenes must not).
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed * 0x9E3779B97F4A7C15ULL + 0x2545F4914F6CDD1DULL) {}
  std::uint64_t next();
  double uniform(double lo, double hi);  ///< [lo, hi)
  int integer(int lo, int hi);           ///< [lo, hi]
  bool chance(double p) { return uniform(0.0, 1.0) < p; }

 private:
  std::uint64_t state_;
};

/// The boxes of options.arrangement; ids count from 1. rests_on is as placed: the World recomputes it.
std::vector<Box> generate_scene(const SceneOptions& options, const physics::BinWalls& walls);

/// A random EAN-13 (with its check digit) or Code 128 payload.
std::string random_barcode(Random& random, Symbology symbology);

}  // namespace binpick::sim
