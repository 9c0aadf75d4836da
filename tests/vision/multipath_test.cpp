// The wall multipath model: its bias where the model puts it, a floor read through it made flat
// again, and the model's numbers measured back from the simulator's empty bin.

#include "binpick/vision/multipath.hpp"

#include <gtest/gtest.h>

#include "binpick/sim/world.hpp"
#include "binpick/vision/fusion.hpp"

namespace binpick::vision {
namespace {

/// A 100 x 80 depth camera 1.2 m above the floor of a 600 x 400 x 250 mm bin centred under it.
CellCalibration calibration_over_bin() {
  CellCalibration c;
  c.depth = {100, 80, 100.0, 100.0, 50.0, 40.0, {}};
  c.rgb = {1000, 800, 1000.0, 1000.0, 500.0, 400.0, {}};
  c.T_base_depth = Transform::Identity();
  c.T_base_depth.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  c.T_base_depth.translation() = Eigen::Vector3d(0.0, 0.0, 1.2);
  BinGeometry bin;
  bin.size = Eigen::Vector3d(0.6, 0.4, 0.25);
  c.bin = bin;
  return c;
}

/// The modelled bias (m) of a base-frame point: 4 mm at the walls, falling off over 50 mm.
double true_bias_m(const Eigen::Vector3d& p_base) {
  const double to_wall = std::min(0.3 - std::abs(p_base.x()), 0.2 - std::abs(p_base.y()));
  if (to_wall <= 0.0 || p_base.z() >= 0.25) return 0.0;
  return 0.004 * std::exp(-to_wall / 0.05);
}

TEST(WallMultipath, TheBiasIsTheWallsAndFallsOffFromThem) {
  const CellCalibration c = calibration_over_bin();
  const WallMultipathCorrector corrector(c, WallMultipathOptions{});
  ASSERT_TRUE(corrector.enabled());
  const Transform T_depth_base = c.T_base_depth.inverse();
  const auto bias_at = [&](double x, double y, double z) {
    return corrector.range_bias_m(T_depth_base * Eigen::Vector3d(x, y, z));
  };
  EXPECT_NEAR(bias_at(0.0, -0.1999, 0.05), 0.004, 2e-5);                // at a wall
  EXPECT_NEAR(bias_at(0.25, 0.0, 0.05), 0.004 * std::exp(-1.0), 2e-5);  // one decay length from it
  EXPECT_NEAR(bias_at(0.0, 0.0, 0.05), 0.004 * std::exp(-4.0), 2e-5);   // the centre: 200 mm from both
  EXPECT_EQ(bias_at(0.0, -0.21, 0.05), 0.0);                            // beyond the wall
  EXPECT_EQ(bias_at(0.0, -0.19, 0.26), 0.0);                            // above the rim
}

TEST(WallMultipath, AFloorSeenThroughTheBiasIsFlatAgain) {
  const CellCalibration c = calibration_over_bin();
  const WallMultipathCorrector corrector(c, WallMultipathOptions{});
  cv::Mat depth(c.depth.height, c.depth.width, CV_32FC1, cv::Scalar(0.0f));
  int inside = 0;
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      // The floor (1.2 m below the sensor) read farther by the bias of where the ray meets it.
      const Eigen::Vector3d ray = c.depth.unproject({u, v});
      const Eigen::Vector3d floor_point = c.T_base_depth * (ray * 1.2);
      const double bias = true_bias_m(floor_point);
      if (bias > 0.0) ++inside;
      depth.at<float>(v, u) = static_cast<float>(1.2 + bias / ray.norm());
    }
  }
  depth.at<float>(0, 0) = 0.0f;  // no reading: stays none
  const cv::Mat measured = depth.clone();
  EXPECT_EQ(corrector.correct(depth), inside);
  double worst_inside = 0.0;
  double largest_bias = 0.0;
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      const Eigen::Vector3d floor_point = c.T_base_depth * (c.depth.unproject({u, v}) * 1.2);
      if (true_bias_m(floor_point) > 0.0) {
        worst_inside = std::max(worst_inside, std::abs(static_cast<double>(depth.at<float>(v, u)) - 1.2));
        largest_bias = std::max(largest_bias, static_cast<double>(measured.at<float>(v, u)) - 1.2);
      } else {
        EXPECT_EQ(depth.at<float>(v, u), measured.at<float>(v, u)) << u << "," << v;  // outside the bin
      }
    }
  }
  EXPECT_GT(largest_bias, 0.003);  // the frame held the walls' bias
  // The correction reads the wall distance at the measured point, a little off the true one.
  EXPECT_LT(worst_inside, 1.5e-4);
}

TEST(WallMultipath, ChangesNothingWithoutABinOrABias) {
  CellCalibration c = calibration_over_bin();
  WallMultipathOptions none;
  none.wall_bias_mm = 0.0;
  cv::Mat depth(c.depth.height, c.depth.width, CV_32FC1, cv::Scalar(1.2f));
  EXPECT_FALSE(WallMultipathCorrector(c, none).enabled());
  EXPECT_EQ(WallMultipathCorrector(c, none).correct(depth), 0);
  c.bin.reset();
  EXPECT_FALSE(WallMultipathCorrector(c, WallMultipathOptions{}).enabled());
  EXPECT_EQ(WallMultipathCorrector(c, WallMultipathOptions{}).correct(depth), 0);
  EXPECT_EQ(cv::countNonZero(depth != 1.2f), 0);
}

/// Three captures of the world's bin, four ToF frames averaged in each, in metres.
std::vector<cv::Mat> depth_frames(const sim::World& world) {
  std::vector<cv::Mat> frames;
  for (int k = 0; k < 3; ++k) {
    const FrameSet frame = world.render(k, 0, 4);
    frames.push_back(depth_to_metres(frame.depth.depth, frame.depth.depth_unit_m, DepthRangeOptions{}));
  }
  return frames;
}

TEST(WallMultipath, TheSimulatorsEmptyBinGivesItsNumbersBack) {
  sim::SimOptions options;  // the default sensor: 4 mm at the walls over 50 mm, and its noise
  const sim::World world(options, {});
  const WallMultipathFit fit = fit_wall_multipath(depth_frames(world), world.calibration());
  ASSERT_TRUE(fit.ok) << fit.why_not;
  EXPECT_GT(fit.points, 10000);
  EXPECT_NEAR(fit.wall_bias_mm, options.tof.multipath_mm, 0.8);
  EXPECT_NEAR(fit.decay_m, options.tof.multipath_range_m, 0.015);
  EXPECT_LT(std::abs(fit.floor_offset_mm), 0.5);
  ASSERT_FALSE(fit.profile_mm.empty());
  ASSERT_GT(fit.profile_mm.size(), 2u);
  EXPECT_GT(fit.profile_mm[2], fit.profile_mm.back() + 2.0);  // 10-15 mm from the wall against the centre

  options.tof.multipath_mm = 0.0;
  const sim::World clean(options, {});
  const WallMultipathFit none = fit_wall_multipath(depth_frames(clean), clean.calibration());
  ASSERT_TRUE(none.ok) << none.why_not;
  // What it finds is the noise of the readings next to the wall's foot: nothing 2 cm from it.
  EXPECT_LT(std::abs(none.wall_bias_mm * std::exp(-0.02 / none.decay_m)), 0.3);
  EXPECT_LT(std::abs(none.floor_offset_mm), 0.5);
}

TEST(WallMultipath, NoFitWithoutTheFloor) {
  const CellCalibration c = calibration_over_bin();
  // Everything 10 cm above the floor: a full bin, or a wrong calibration.
  const std::vector<cv::Mat> frames{cv::Mat(c.depth.height, c.depth.width, CV_32FC1, cv::Scalar(1.1f))};
  const WallMultipathFit fit = fit_wall_multipath(frames, c);
  EXPECT_FALSE(fit.ok);
  EXPECT_EQ(fit.points, 0);
  EXPECT_NE(fit.why_not.find("floor readings"), std::string::npos);
  CellCalibration no_bin = c;
  no_bin.bin.reset();
  EXPECT_FALSE(fit_wall_multipath(frames, no_bin).ok);
}

}  // namespace
}  // namespace binpick::vision
