#pragma once
// Helpers shared by the simulator's tests: quiet sensors, scenes and constructed boxes.

#include <string>

#include "binpick/sim/world.hpp"

namespace binpick::sim::testing {

/// Options with sensors that add no noise, so geometry can be checked exactly;
/// a 640 x 480 colour camera keeps the tests quick.
inline SimOptions noiseless() {
  SimOptions o;
  o.rig.rgb_width = 640;
  o.rig.rgb_height = 480;
  o.tof.noise_percent_at_1m = 0.0;
  o.tof.noise_floor_mm = 0.0;
  o.tof.random_dropout = 0.0;
  o.tof.glossy_dropout = 0.0;
  o.tof.multipath_mm = 0.0;
  o.rgb.read_noise = 0.0;
  o.rgb.shot_noise = 0.0;
  return o;
}

/// Default options with the scene's arrangement, box count and seed.
inline SimOptions scene(const std::string& arrangement, int boxes, int seed) {
  SimOptions options;
  options.scene.arrangement = arrangement;
  options.scene.boxes = boxes;
  options.scene.seed = seed;
  return options;
}

/// An upright box in the bin frame, resting with its underside at `bottom`.
inline Box upright_box(int id, const Eigen::Vector3d& size, const Eigen::Vector2d& xy, double bottom = 0.0,
                       double yaw = 0.0) {
  Box box;
  box.id = id;
  box.size = size;
  box.T_bin_box.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  box.T_bin_box.translation() = Eigen::Vector3d(xy.x(), xy.y(), bottom + size.z() / 2.0);
  box.surface = Surface::minimal;
  box.appearance_seed = static_cast<std::uint32_t>(id * 977);
  return box;
}

}  // namespace binpick::sim::testing
