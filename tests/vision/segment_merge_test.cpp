// SegmentMerger on a hand-made grid without RGB segments: two regions of one level box whose planes
// the noise turned apart are joined by their heights; two boxes of one height meeting in an L, and
// two levels a box's height apart, are not.

#include <array>
#include <cmath>
#include <functional>

#include "region_grid.hpp"
#include <gtest/gtest.h>

#include "binpick/vision/organized.hpp"

namespace binpick::vision {
namespace {

using namespace testing;  // the grid's size and pitch

using Cell = std::function<bool(int, int)>;

/// The grid at height(u, v) with regions 0 and 1 where `in_a` and `in_b` hold (the rest in none), and
/// for each a plane through its pixels' centroid, tilted by `tilt_deg` about the grid's v axis.
struct TwoRegions : RegionGrid {
  std::vector<Plane> planes;

  TwoRegions(const std::function<double(int, int)>& height, const Cell& in_a, const Cell& in_b,
             std::array<double, 2> tilt_deg)
      : RegionGrid(height, 0.0005, 3) {
    regions.pixels.assign(2, {});
    regions.id.assign(cloud.points.size(), -1);
    for (int v = 0; v < kHeight; ++v) {
      for (int u = 0; u < kWidth; ++u) {
        const int region = in_a(u, v) ? 0 : in_b(u, v) ? 1 : -1;
        if (region < 0) continue;
        regions.pixels[static_cast<std::size_t>(region)].push_back(cloud.index(u, v));
        regions.id[static_cast<std::size_t>(cloud.index(u, v))] = region;
      }
    }
    for (std::size_t r = 0; r < 2; ++r) {
      Plane plane;
      for (const int i : regions.pixels[r]) plane.centroid += cloud.points[static_cast<std::size_t>(i)].cast<double>();
      plane.centroid /= static_cast<double>(regions.pixels[r].size());
      const double tilt = tilt_deg[r] * M_PI / 180.0;
      plane.normal = Eigen::Vector3d(std::sin(tilt), 0.0, std::cos(tilt));
      planes.push_back(plane);
    }
  }

  int merge(const SegmentMergeOptions& options = {}) {
    return SegmentMerger(options, Eigen::Vector3d::UnitZ()).merge(cloud, 0, planes, regions);
  }
};

// A 20 x 9 pixel top (130 x 58 mm) at 100 mm, its last 6 columns a region of their own 3 mm lower,
// the two planes 9 deg apart: one box, as over a box's dark print end.
const Cell kTopStart = [](int u, int v) { return u >= 6 && u < 20 && v >= 10 && v < 19; };
const Cell kTopEnd = [](int u, int v) { return u >= 20 && u < 26 && v >= 10 && v < 19; };
double top_height(int u, int) { return u < 20 ? 0.100 : 0.097; }

TEST(SegmentMerge, TwoPartsOfOneLevelTopWhosePlanesDifferAreJoined) {
  TwoRegions grid(top_height, kTopStart, kTopEnd, {4.5, -4.5});
  ASSERT_EQ(grid.merge(), 1);
  ASSERT_EQ(grid.regions.pixels.size(), 1u);
  EXPECT_EQ(grid.regions.pixels[0].size(), 20u * 9u);

  SegmentMergeOptions normals_only;
  normals_only.level_tilt_deg = 0.0;
  TwoRegions apart(top_height, kTopStart, kTopEnd, {4.5, -4.5});
  EXPECT_EQ(apart.merge(normals_only), 0);
  EXPECT_EQ(apart.regions.pixels.size(), 2u);
}

TEST(SegmentMerge, TwoLevelBoxesMeetingInAnLOrAtTwoHeightsStayApart) {
  // A 24 x 6 pixel box and a 6 x 18 one against its end, both at 100 mm: together an L.
  const Cell bar = [](int u, int v) { return u >= 2 && u < 26 && v >= 4 && v < 10; };
  const Cell upright = [](int u, int v) { return u >= 26 && u < 32 && v >= 4 && v < 22; };
  TwoRegions l_shape([](int, int) { return 0.100; }, bar, upright, {4.5, -4.5});
  EXPECT_EQ(l_shape.merge(), 0);
  SegmentMergeOptions any_shape;
  any_shape.min_level_fill = 0.0;
  TwoRegions joined([](int, int) { return 0.100; }, bar, upright, {4.5, -4.5});
  EXPECT_EQ(joined.merge(any_shape), 1);  // only the shape kept them apart

  // One top's two parts, the second 12 mm higher: two boxes' heights, not one box's noise.
  TwoRegions steps([](int u, int) { return u < 20 ? 0.100 : 0.112; }, kTopStart, kTopEnd, {4.5, -4.5});
  EXPECT_EQ(steps.merge(), 0);

  // Leaning by 15 deg each, beyond level_tilt_deg: compared by their planes, which differ.
  TwoRegions leaning(top_height, kTopStart, kTopEnd, {15.0, 24.0});
  EXPECT_EQ(leaning.merge(), 0);
}

}  // namespace
}  // namespace binpick::vision
