#pragma once
// Rigid boxes at rest: overlap tests, where an upright box comes to rest when
// lowered at a place, whether its support holds it, and settling after a box
// is taken out. Everything in the bin frame (inner floor centre, z up), metres.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "binpick/sim/world.hpp"

namespace binpick::sim::physics {

constexpr double kContactTolerance = 1e-4;  ///< touching within 0.1 mm is contact, not penetration

std::array<Eigen::Vector3d, 8> corners(const Box& box);
/// Penetration depth of two boxes along the separating axis of least overlap; <= 0 when apart or touching.
double penetration(const Box& a, const Box& b);
/// An upright box has its z axis along the bin's z.
bool is_upright(const Box& box);
double top_z(const Box& box);
double bottom_z(const Box& box);
/// The box's outline seen from above (mm, convex, counter-clockwise).
std::vector<cv::Point2f> footprint_mm(const Box& box);

/// The bin's inner walls.
struct BinWalls {
  double half_length = 0.3;
  double half_width = 0.2;
  double height = 0.25;
};
/// True when every corner lies inside the bin walls and above the floor.
bool inside_bin(const Box& box, const BinWalls& walls, double clearance = 0.0005);

struct Rest {
  double bottom_z = 0.0;                                    ///< where the box's underside comes to rest
  std::vector<int> supports;                                ///< boxes touching its underside (empty: the floor)
  bool stable = false;                                      ///< its centre of mass lies over the support polygon
  bool on_tilted = false;                                   ///< it would land on a leaning box (refused)
  Eigen::Vector2d tip_direction = Eigen::Vector2d::Zero();  ///< where it topples when not stable
};

/// Lowers an upright box of `size`, turned by `yaw`, at `xy` until it touches
/// the floor or a box among `others` that is lower than `below_z` (use a
/// large value to drop from above). `ignore` is the box's own id.
Rest rest_upright(const std::vector<Box>& others, const Eigen::Vector3d& size, double yaw, const Eigen::Vector2d& xy,
                  int ignore, double below_z);

/// The box's yaw (angle of its x axis in the xy plane).
double yaw_of(const Box& box);
Transform upright_pose(double yaw, const Eigen::Vector2d& xy, double centre_z);

/// Static check of a box leaning against a vertical face or resting on an
/// edge: the share of friction needed at the floor (<= friction holds).
double lean_friction_needed(const Box& box, const Eigen::Vector3d& contact, const Eigen::Vector3d& contact_normal);

/// Settles every box whose support was lost, lowest first: drops upright
/// boxes, lays down leaning boxes whose prop is gone, and slides toppling
/// boxes off their support until they rest stably. rests_on is left for the
/// caller's update_supports() (the World runs it after every change).
SettleReport settle(std::vector<Box>& boxes, const BinWalls& walls);

/// True when `box` overlaps another of `boxes` (itself, by id, excepted) beyond the contact tolerance.
bool collides(const Box& box, const std::vector<Box>& boxes);

/// Recomputes rests_on of every upright box from contact (leaning boxes keep theirs).
void update_supports(std::vector<Box>& boxes);

}  // namespace binpick::sim::physics
