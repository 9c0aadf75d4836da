// OrganizedNormals on hand-made grids: a face steeper than 45 deg, whose range steps more than
// max_depth_jump_m over the stencil, still gets its normals; where it meets a level face the
// level face's normals are not pulled towards it.

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "binpick/vision/organized.hpp"

namespace binpick::vision {
namespace {

constexpr int kWidth = 40, kHeight = 30;
constexpr double kPitch = 0.0065;  // a ToF pixel at the bin
constexpr double kDegToRad = M_PI / 180.0;
const Eigen::Vector3d kViewpoint(0.13, 0.1, 1.2);

template <class Height>
OrganizedCloud grid(Height height) {
  OrganizedCloud cloud;
  cloud.width = kWidth;
  cloud.height = kHeight;
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      cloud.points.emplace_back(static_cast<float>(u * kPitch), static_cast<float>(v * kPitch),
                                static_cast<float>(height(u)));
    }
  }
  cloud.valid_count = kWidth * kHeight;
  return cloud;
}

/// How many normals lie within `deg` of `expected`.
int within(const std::vector<Eigen::Vector3f>& normals, const Eigen::Vector3d& expected, double deg) {
  int count = 0;
  for (const Eigen::Vector3f& n : normals) {
    if (n.allFinite() && n.cast<double>().dot(expected) > std::cos(deg * kDegToRad)) ++count;
  }
  return count;
}

TEST(OrganizedNormals, AFaceSteeperThan45DegreesHasItsNormals) {
  const double slope = std::tan(55.0 * kDegToRad);  // 28 mm over the 3-pixel stencil
  const OrganizedCloud steep = grid([&](int u) { return 0.1 + u * kPitch * slope; });
  const Eigen::Vector3d expected = Eigen::Vector3d(-slope, 0.0, 1.0).normalized();
  const std::vector<Eigen::Vector3f> normals = OrganizedNormals(OrganizedNormalsOptions{}).compute(steep, kViewpoint);
  // All but the columns the stencil cannot span on both sides.
  EXPECT_GE(within(normals, expected, 1.0), (kWidth - 6) * kHeight);
  OrganizedNormalsOptions jump_only;
  jump_only.max_step_change_m = 0.0;
  EXPECT_EQ(within(OrganizedNormals(jump_only).compute(steep, kViewpoint), expected, 1.0), 0);
}

TEST(OrganizedNormals, AFoldStaysAFold) {
  // A level face meeting a 55 deg face at u = 20 (a box's top and the face of one leaning on it):
  // the steep face gets its normals, the level face's next to the fold are not pulled towards it
  // any more than without the steep rule (the two steps across the fold differ).
  const double slope = std::tan(55.0 * kDegToRad);
  const OrganizedCloud fold = grid([&](int u) { return u <= 20 ? 0.1 : 0.1 + (u - 20) * kPitch * slope; });
  const Eigen::Vector3d steep = Eigen::Vector3d(-slope, 0.0, 1.0).normalized();
  const auto tilt_deg = [](const Eigen::Vector3f& n, const Eigen::Vector3d& from) {
    return n.allFinite() ? std::acos(std::clamp(n.cast<double>().dot(from), -1.0, 1.0)) / kDegToRad : 180.0;
  };
  OrganizedNormalsOptions loose;
  loose.max_step_change_m = 0.03;
  const std::vector<Eigen::Vector3f> normals = OrganizedNormals(OrganizedNormalsOptions{}).compute(fold, kViewpoint);
  const std::vector<Eigen::Vector3f> blurred = OrganizedNormals(loose).compute(fold, kViewpoint);
  for (int v = 3; v < kHeight - 3; ++v) {
    const auto at = [&](int u) { return static_cast<std::size_t>(v * kWidth + u); };
    EXPECT_LT(tilt_deg(normals[at(19)], Eigen::Vector3d::UnitZ()), 15.0) << v;
    EXPECT_GT(tilt_deg(blurred[at(19)], Eigen::Vector3d::UnitZ()), 20.0) << v;  // the limit matters
    for (int u = 24; u < kWidth - 3; ++u) EXPECT_LT(tilt_deg(normals[at(u)], steep), 2.0) << u << "," << v;
  }
}

}  // namespace
}  // namespace binpick::vision
