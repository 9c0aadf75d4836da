// FoldSplitter on a hand-made grid with the pipeline's own normals: a leaning box's top and the
// face beyond it, grown into one region round their common convex edge, are cut apart along the
// edge; a noisy level face, a leaning face and a gentle bend are left whole.

#include <cmath>

#include "region_grid.hpp"
#include <gtest/gtest.h>

#include "binpick/vision/organized.hpp"

namespace binpick::vision {
namespace {

using namespace testing;  // the grid's size and pitch
constexpr double kDegToRad = M_PI / 180.0;

/// One region over the whole grid with heights height(u, v) plus Gaussian noise (fixed seed),
/// and the normals the pipeline would compute for it, seen from 1 m above.
struct Grid : testing::RegionGrid {
  std::vector<Eigen::Vector3f> normals;

  template <class Height>
  Grid(Height height, double noise_m)
      : RegionGrid(height, noise_m, 11),
        normals(OrganizedNormals(OrganizedNormalsOptions{}).compute(cloud, Eigen::Vector3d(0.13, 0.1, 1.0))) {}
};

int split(Grid& grid, const FoldSplitOptions& options = {}) {
  return FoldSplitter(options).split(grid.cloud, grid.normals, grid.regions);
}

/// A leaning box's top (rising at `top_deg` towards u = kRidge) and a face beyond it falling at
/// `side_deg`, narrower, meeting at a convex edge (no steeper than 45 deg: steeper faces have
/// no normals on a 6.5 mm grid).
constexpr int kRidge = 26;
double ridge(int u, double top_deg, double side_deg) {
  const double at_ridge = 0.1 + kRidge * kPitch * std::tan(top_deg * kDegToRad);
  return u <= kRidge ? 0.1 + u * kPitch * std::tan(top_deg * kDegToRad)
                     : at_ridge - (u - kRidge) * kPitch * std::tan(side_deg * kDegToRad);
}

TEST(FoldSplit, TwoFacesMeetingAtAConvexEdgeAreCutApartThere) {
  Grid grid([](int u, int) { return ridge(u, 30.0, 40.0); }, 0.002);
  ASSERT_EQ(split(grid), 1);
  ASSERT_EQ(grid.regions.pixels.size(), 2u);
  // Each part lies on one side of the edge but for the pixels the normals blur across it; the
  // stencil does not reach the grid's last columns, which have no normals and belong to neither.
  int top_part = 0, side_part = 0;
  for (const std::vector<int>& part : grid.regions.pixels) {
    int top = 0, side = 0;
    for (const int i : part) (i % kWidth <= kRidge ? top : side)++;
    EXPECT_LE(std::min(top, side), 2 * kHeight) << "top " << top << " side " << side;
    (top > side ? top_part : side_part) = std::max(top, side);
  }
  EXPECT_GE(top_part, (kRidge + 1) * kHeight * 9 / 10);
  EXPECT_GE(side_part, (kWidth - kRidge - 1) * kHeight * 6 / 10);
  for (std::size_t r = 0; r < grid.regions.pixels.size(); ++r) {
    for (const int i : grid.regions.pixels[r])
      EXPECT_EQ(grid.regions.id[static_cast<std::size_t>(i)], static_cast<int>(r));
  }

  FoldSplitOptions off;
  off.enabled = false;
  Grid whole([](int u, int) { return ridge(u, 30.0, 40.0); }, 0.002);
  EXPECT_EQ(split(whole, off), 0);
}

TEST(FoldSplit, ALevelFaceALeaningFaceAndAGentleBendStayWhole) {
  Grid level([](int, int) { return 0.100; }, 0.006);
  EXPECT_EQ(split(level), 0);
  Grid leaning([](int u, int) { return 0.100 + u * kPitch * std::tan(40.0 * kDegToRad); }, 0.003);
  EXPECT_EQ(split(leaning), 0);
  // Two planes 20 deg apart (below min_angle_deg): a warped lid, not two faces.
  Grid bend([](int u, int) { return ridge(u, 10.0, 10.0); }, 0.002);
  EXPECT_EQ(split(bend), 0);
}

}  // namespace
}  // namespace binpick::vision
