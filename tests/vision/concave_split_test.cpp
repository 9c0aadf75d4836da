// ConcaveSplitter on a hand-made grid: a box top that grew over a ledge of a
// neighbour a few millimetres lower (the smoothed depth erased the step, the
// measured depth keeps it) is cut along its rectangle's axis; the same shape at
// one height (a box with a notch) is not.

#include <algorithm>

#include <gtest/gtest.h>

#include "binpick/vision/organized.hpp"

namespace binpick::vision {
namespace {

constexpr int kWidth = 60, kHeight = 40;
constexpr double kPitch = 0.0065;  // a ToF pixel at the bin

OrganizedCloud grid() {
  OrganizedCloud cloud;
  cloud.width = kWidth;
  cloud.height = kHeight;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cloud.points.assign(static_cast<std::size_t>(kWidth * kHeight), Eigen::Vector3f(nan, nan, nan));
  return cloud;
}

void set(OrganizedCloud& cloud, int u, int v, double z) {
  cloud.points[static_cast<std::size_t>(cloud.index(u, v))] =
      Eigen::Vector3f(static_cast<float>(u * kPitch), static_cast<float>(v * kPitch), static_cast<float>(z));
}

/// One region on the bin floor: a 30 x 20 pixel top at 0.100 m with an 8 x 4 pixel ledge above its
/// left end at `ledge_measured_m` in the measured depth (0.0995 m in the smoothed one).
struct LedgeScene {
  OrganizedCloud smoothed = grid();
  OrganizedCloud measured = grid();
  Regions regions;
  std::vector<Plane> planes;

  explicit LedgeScene(double ledge_measured_m) {
    regions.id.assign(static_cast<std::size_t>(kWidth * kHeight), -1);
    regions.pixels.emplace_back();
    std::vector<Eigen::Vector3f> points;
    const auto add = [&](int u, int v, double smoothed_z, double measured_z) {
      set(smoothed, u, v, smoothed_z);
      set(measured, u, v, measured_z);
      regions.pixels[0].push_back(smoothed.index(u, v));
      regions.id[static_cast<std::size_t>(smoothed.index(u, v))] = 0;
      points.push_back(smoothed.points[static_cast<std::size_t>(smoothed.index(u, v))]);
    };
    for (int v = 0; v < kHeight; ++v) {  // the bin floor around it, in no region
      for (int u = 0; u < kWidth; ++u) {
        set(smoothed, u, v, 0.0);
        set(measured, u, v, 0.0);
      }
    }
    for (int v = 15; v < 35; ++v) {
      for (int u = 15; u < 45; ++u) add(u, v, 0.100, 0.100);
    }
    for (int v = 11; v < 15; ++v) {
      for (int u = 15; u < 23; ++u) add(u, v, 0.0995, ledge_measured_m);
    }
    planes.push_back(fit_plane(points, Eigen::Vector3d::UnitZ()));
  }
};

ConcaveSplitOptions options() {
  ConcaveSplitOptions o;
  o.max_fill = 0.9;  // the ledge is small: the fill limit is not what is tested
  return o;
}

TEST(ConcaveSplit, ALedgeOfALowerNeighbourIsCutOffAlongTheRectangle) {
  LedgeScene scene(0.095);
  EXPECT_EQ(ConcaveSplitter(options(), {}).split(scene.smoothed, scene.measured, scene.planes, scene.regions), 1);
  ASSERT_EQ(scene.regions.pixels.size(), 2U);
  const auto smaller = std::min_element(scene.regions.pixels.begin(), scene.regions.pixels.end(),
                                        [](const auto& a, const auto& b) { return a.size() < b.size(); });
  // The ledge's 32 pixels, less the row the one-pixel cut runs along at most.
  EXPECT_GE(smaller->size(), 24U);
  EXPECT_LE(smaller->size(), 32U);
  for (const int i : *smaller) EXPECT_LT(i / kWidth, 15) << "pixel " << i << " is not on the ledge";
}

TEST(ConcaveSplit, TheSameShapeAtOneHeightIsOneBoxWithANotch) {
  LedgeScene scene(0.100);
  EXPECT_EQ(ConcaveSplitter(options(), {}).split(scene.smoothed, scene.measured, scene.planes, scene.regions), 0);
  ConcaveSplitOptions any_step = options();
  any_step.min_axis_step_m = 0.0;
  EXPECT_EQ(ConcaveSplitter(any_step, {}).split(scene.smoothed, scene.measured, scene.planes, scene.regions), 1);
}

}  // namespace
}  // namespace binpick::vision
