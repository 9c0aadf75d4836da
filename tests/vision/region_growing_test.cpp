// Region growing on the organized grid: a noisier sensor than the limits were set for breaks a
// flat top into fragments; the noise scale widens the limits by the square root of the ratio.
#include "region_grid.hpp"
#include <gtest/gtest.h>

#include "binpick/vision/organized.hpp"

namespace binpick::vision {
namespace {

using testing::RegionGrid;

/// The share of the grid's pixels in the largest region grown on a flat top with `noise_m` of noise.
double largest_region_share(double noise_m, double noise_scale) {
  RegionGrid grid([](int, int) { return 1.0; }, noise_m, 11);
  grid.cloud.labels.assign(grid.cloud.size(), -1);
  const Eigen::Vector3d sensor(0.13, 0.1, 2.2);
  const std::vector<Eigen::Vector3f> normals =
      OrganizedNormals(OrganizedNormalsOptions{}).compute(grid.cloud, sensor, noise_scale);
  const Regions regions = RegionGrower(RegionGrowingOptions{}).grow(grid.cloud, normals, noise_scale);
  std::size_t largest = 0;
  for (const auto& pixels : regions.pixels) largest = std::max(largest, pixels.size());
  return static_cast<double>(largest) / static_cast<double>(grid.cloud.size());
}

TEST(RegionGrowing, ANoisierFrameWidensTheLimitsByTheSquareRootOfItsNoise) {
  const RegionGrowingOptions options;
  EXPECT_EQ(growth_noise_scale(options, 0.0), 1.0);    // not measured
  EXPECT_EQ(growth_noise_scale(options, 0.007), 1.0);  // an averaged capture
  EXPECT_EQ(growth_noise_scale(options, options.noise_reference_m), 1.0);
  EXPECT_NEAR(growth_noise_scale(options, 2.25 * options.noise_reference_m), 1.5, 1e-12);
  EXPECT_EQ(growth_noise_scale(options, 1.0), 2.0);
  RegionGrowingOptions fixed;
  fixed.noise_reference_m = 0.0;
  EXPECT_EQ(growth_noise_scale(fixed, 0.03), 1.0);
}

TEST(RegionGrowing, ANoisyFlatTopStaysOneRegionWithTheNoiseScale) {
  // 10 mm of unsmoothed noise on a 6.5 mm grid: neighbours leave each other's tangent planes by more
  // than 12 mm and their normals differ by more than 20 deg too often for one region to grow.
  EXPECT_LT(largest_region_share(0.010, 1.0), 0.3);
  EXPECT_GT(largest_region_share(0.010, 1.6), 0.7);
  EXPECT_GT(largest_region_share(0.004, 1.0), 0.9);  // the noise the limits were set for
}

}  // namespace
}  // namespace binpick::vision
