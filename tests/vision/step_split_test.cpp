// StepSplitter on a hand-made grid: a thin box on a larger one, merged into one
// region (in a single noisy frame the smoothing turns the step into a ramp), is
// cut by height and the upper box keeps its own region; one noisy level and the
// even slope of a leaning face are left whole.

#include <cmath>

#include "region_grid.hpp"
#include <gtest/gtest.h>

#include "binpick/vision/organized.hpp"

namespace binpick::vision {
namespace {

using namespace testing;  // the grid's size and pitch

/// One region over the whole grid with heights height(u, v) plus Gaussian noise (fixed seed).
struct Grid : testing::RegionGrid {
  template <class Height>
  Grid(Height height, double noise_m) : RegionGrid(height, noise_m, 7) {}
};

int split(Grid& grid, const StepSplitOptions& options = {}) {
  return StepSplitter(options, Eigen::Vector3d::UnitZ()).split(grid.cloud, grid.regions);
}

TEST(StepSplit, AThinBoxOnABoxBecomesARegionOfItsOwn) {
  // A 20 mm box (16 x 12 pixels) on a larger top at 0.1 m, 3 mm of smoothed noise.
  const auto on_top = [](int u, int v) { return u >= 12 && u < 28 && v >= 9 && v < 21; };
  Grid grid([&](int u, int v) { return on_top(u, v) ? 0.120 : 0.100; }, 0.003);
  ASSERT_EQ(split(grid), 1);
  ASSERT_EQ(grid.regions.pixels.size(), 2u);
  int wrong = 0;
  for (const int i : grid.regions.pixels[1]) {
    if (!on_top(i % kWidth, i / kWidth)) ++wrong;
  }
  EXPECT_GT(grid.regions.pixels[1].size(), 16u * 12u * 9 / 10);
  EXPECT_LE(wrong, 2);
  for (const int i : grid.regions.pixels[1]) EXPECT_EQ(grid.regions.id[static_cast<std::size_t>(i)], 1);
  EXPECT_EQ(grid.regions.pixels[0].size() + grid.regions.pixels[1].size(), static_cast<std::size_t>(kWidth * kHeight));

  StepSplitOptions off;
  off.enabled = false;
  Grid whole([&](int u, int v) { return on_top(u, v) ? 0.120 : 0.100; }, 0.003);
  EXPECT_EQ(split(whole, off), 0);
}

TEST(StepSplit, OneNoisyLevelAndALeaningFaceStayWhole) {
  Grid level([](int, int) { return 0.100; }, 0.009);  // its halves 14 mm apart: split by noise alone
  EXPECT_EQ(split(level), 0);
  // A face leaning by 12 deg along u: 45 mm from one end to the other.
  Grid leaning([](int u, int) { return 0.100 + u * kPitch * std::tan(12.0 * M_PI / 180.0); }, 0.003);
  EXPECT_EQ(split(leaning), 0);
  // Two levels closer than min_step_m are one face's noise and print, not two boxes.
  Grid small_step([](int u, int) { return u < 20 ? 0.100 : 0.108; }, 0.001);
  EXPECT_EQ(split(small_step), 0);
}

}  // namespace
}  // namespace binpick::vision
