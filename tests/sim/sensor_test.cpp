#include <cmath>

#include "sim_test_support.hpp"
#include <gtest/gtest.h>
#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

#include "binpick/sim/world.hpp"

namespace binpick::sim {
namespace {

using testing::noiseless;
using testing::upright_box;

// The ToF pixel that sees a point of the bin frame.
cv::Point tof_pixel(const World& world, const Eigen::Vector3d& in_bin) {
  const CellCalibration& c = world.true_calibration();
  const Eigen::Vector3d in_depth = c.T_base_depth.inverse() * (world.bin().T_base_bin * in_bin);
  const Eigen::Vector2d pixel = c.depth.project(in_depth);
  return {static_cast<int>(std::lround(pixel.x())), static_cast<int>(std::lround(pixel.y()))};
}

double depth_mm(const FrameSet& frames, cv::Point p) { return frames.depth.depth.at<std::uint16_t>(p); }

TEST(TofModel, AFlatFloorReadsTheCameraHeightEverywhere) {
  // Z along the optical axis of a plane square to it is constant, even through a distorting lens.
  const World world(noiseless(), {});
  ASSERT_TRUE(world.true_calibration().depth.has_distortion());
  const FrameSet frames = world.render();
  int checked = 0;
  for (double x = -0.25; x <= 0.25; x += 0.025) {
    for (double y = -0.15; y <= 0.15; y += 0.025) {
      EXPECT_NEAR(depth_mm(frames, tof_pixel(world, {x, y, 0.0})), 1200.0, 1.0) << x << ", " << y;
      ++checked;
    }
  }
  EXPECT_GT(checked, 200);
}

TEST(TofModel, ABoxTopReadsItsHeight) {
  const World world(noiseless(), {upright_box(1, {0.3, 0.2, 0.137}, {0.05, -0.02})});
  const FrameSet frames = world.render();
  for (double dx : {-0.1, 0.0, 0.1}) {
    for (double dy : {-0.06, 0.0, 0.06}) {
      EXPECT_NEAR(depth_mm(frames, tof_pixel(world, {0.05 + dx, -0.02 + dy, 0.137})), 1200.0 - 137.0, 1.0);
    }
  }
}

TEST(TofModel, ATiltedPlaneReadsThePlane) {
  // The verification plate tilted 20 deg about x: depth follows the plane point by point.
  SimOptions options = noiseless();
  options.scene.arrangement = "plate";
  options.scene.plate_orientation = 5;  // roll +20 deg, pitch 0
  const World world(options);
  const FrameSet frames = world.render();
  const CellCalibration& c = world.true_calibration();
  const recording::TopFace face = recording::top_face(world.truth().boxes[0]);
  const Transform T_depth_face = c.T_base_depth.inverse() * face.T_base_face;
  for (double u : {-0.1, 0.0, 0.1}) {
    for (double v : {-0.06, 0.0, 0.06}) {
      const Eigen::Vector3d point = T_depth_face * Eigen::Vector3d(u, v, 0.0);
      const Eigen::Vector2d pixel = c.depth.project(point);
      // The pixel centre's ray meets the plane at a slightly different point: intersect exactly.
      const Eigen::Vector3d ray = c.depth.unproject({std::round(pixel.x()), std::round(pixel.y())});
      const Eigen::Vector3d n = T_depth_face.linear().col(2);
      const double z = n.dot(T_depth_face.translation()) / n.dot(ray);
      EXPECT_NEAR(frames.depth.depth.at<std::uint16_t>(static_cast<int>(std::round(pixel.y())),
                                                       static_cast<int>(std::round(pixel.x()))),
                  z * 1000.0, 1.5)
          << u << ", " << v;
    }
  }
}

TEST(TofModel, NoiseIsNoKinderThanTheDatasheet) {
  // pmd pico flexx: depth noise <= 1 % of distance. The default model must not be quieter.
  SimOptions options;
  options.rig.rgb_width = 640;  // the colour image plays no part here
  options.rig.rgb_height = 480;
  const World world(options, {});
  std::vector<double> samples;
  for (int frame = 0; frame < 8; ++frame) {
    const FrameSet frames = world.render(frame);
    const cv::Point p = tof_pixel(world, {0.05, 0.05, 0.0});
    for (int dy = -4; dy <= 4; ++dy)
      for (int dx = -4; dx <= 4; ++dx) {
        const double d = frames.depth.depth.at<std::uint16_t>(p.y + dy, p.x + dx);
        if (d > 0) samples.push_back(d);
      }
  }
  double mean = 0.0;
  for (double s : samples) mean += s;
  mean /= static_cast<double>(samples.size());
  double variance = 0.0;
  for (double s : samples) variance += (s - mean) * (s - mean);
  const double sigma = std::sqrt(variance / static_cast<double>(samples.size() - 1));
  EXPECT_NEAR(mean, 1200.0 + 0.0, 6.0);  // unbiased away from the walls (multipath fades within centimetres)
  EXPECT_GE(sigma, 0.01 * 1200.0);
  EXPECT_LE(sigma, 0.03 * 1200.0);
}

TEST(TofModel, DepthEdgesGiveFlyingPixels) {
  // Between a 150 mm tall box top (1050 mm) and the floor (1200 mm) some pixels read in between.
  const World world(noiseless(), {upright_box(1, {0.2, 0.2, 0.15}, {0.0, 0.0}, 0.0, 0.3)});
  const FrameSet frames = world.render();
  int between = 0;
  for (int y = 0; y < frames.depth.depth.rows; ++y)
    for (int x = 0; x < frames.depth.depth.cols; ++x) {
      const int d = frames.depth.depth.at<std::uint16_t>(y, x);
      if (d > 1060 && d < 1190) ++between;
    }
  EXPECT_GT(between, 10);
}

TEST(TofModel, GlossySurfacesAndWeakReturnsDropOut) {
  SimOptions options = noiseless();
  options.tof.glossy_dropout = 0.3;
  Box glossy = upright_box(1, {0.25, 0.2, 0.1}, {0.0, 0.0});
  glossy.surface = Surface::glossy;
  const World world(options, {glossy});
  const FrameSet frames = world.render();
  int lost = 0;
  int total = 0;
  for (double x = -0.1; x <= 0.1; x += 0.01)
    for (double y = -0.08; y <= 0.08; y += 0.01) {
      ++total;
      if (depth_mm(frames, tof_pixel(world, {x, y, 0.1})) == 0) ++lost;
    }
  EXPECT_GT(lost, total / 5);
  // Below the amplitude threshold (dark, far or grazing) a pixel reads nothing.
  SimOptions dark = noiseless();
  dark.tof.min_amplitude = 0.9;
  const World dim(dark, {upright_box(1, {0.25, 0.2, 0.1}, {0.0, 0.0})});
  EXPECT_EQ(depth_mm(dim.render(), tof_pixel(dim, {0.0, 0.0, 0.1})), 0.0);
}

TEST(TofModel, MultipathLengthensRangesNearWalls) {
  SimOptions options = noiseless();
  options.tof.multipath_mm = 6.0;
  const World world(options, {});
  const FrameSet frames = world.render();
  const double near_wall = depth_mm(frames, tof_pixel(world, {0.29, 0.0, 0.0}));
  const double centre = depth_mm(frames, tof_pixel(world, {0.0, 0.0, 0.0}));
  EXPECT_NEAR(centre, 1200.0, 1.0);
  EXPECT_GT(near_wall, 1203.0);
}

TEST(TofModel, AmplitudeFallsWithAlbedoAndDistance) {
  SimOptions options = noiseless();
  const World world(options, {upright_box(1, {0.2, 0.2, 0.2}, {0.15, 0.0})});
  const FrameSet frames = world.render();
  const double box_top = frames.depth.amplitude.at<std::uint16_t>(tof_pixel(world, {0.15, 0.0, 0.2}));
  const double floor = frames.depth.amplitude.at<std::uint16_t>(tof_pixel(world, {-0.15, 0.0, 0.0}));
  EXPECT_GT(box_top, floor) << "cardboard near the sensor returns more than the dark floor far away";
  EXPECT_GT(floor, 0.0);
}

TEST(Calibration, InjectedErrorShowsInTheReportedCalibrationOnly) {
  SimOptions options = noiseless();
  options.calibration_error.translation_mm = 4.0;
  options.calibration_error.rotation_deg = 0.5;
  options.calibration_error.focal_percent = 1.0;
  const World world(options, {});
  const CellCalibration& truth = world.true_calibration();
  const CellCalibration& reported = world.calibration();
  const Transform error = reported.T_base_depth * truth.T_base_depth.inverse();
  EXPECT_NEAR(rad_to_deg(Eigen::AngleAxisd(error.linear()).angle()), 0.5, 1e-9);
  EXPECT_NEAR(error.translation().norm() * 1000.0, 4.0, 1e-6);
  EXPECT_NEAR(std::abs(reported.rgb.fx / truth.rgb.fx - 1.0), 0.01, 1e-12);
  const World exact(noiseless(), {});
  EXPECT_TRUE(exact.calibration().T_base_depth.isApprox(exact.true_calibration().T_base_depth));
}

TEST(Calibration, TheCamerasLookDownFromTheConfiguredHeight) {
  const World world(SimOptions{}, {});
  const CellCalibration& c = world.true_calibration();
  const Eigen::Vector3d tof_in_bin = world.bin().T_base_bin.inverse() * c.T_base_depth.translation();
  EXPECT_NEAR(tof_in_bin.z(), 1.2, 1e-12);
  EXPECT_NEAR((c.T_base_depth.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-12);
  EXPECT_EQ(c.rgb.width, 2048);
  EXPECT_EQ(c.depth.width, 224);
  EXPECT_EQ(c.depth.height, 172);
  EXPECT_NEAR(rad_to_deg(2.0 * std::atan(c.depth.width / 2.0 / c.depth.fx)), 62.0, 1e-9);
}

TEST(RgbModel, BayerDeliveryKeepsTheColours) {
  SimOptions plain = noiseless();
  SimOptions bayer = plain;
  bayer.rgb.bayer = true;
  const World a(plain, {upright_box(1, {0.3, 0.2, 0.1}, {0.0, 0.0})});
  const World b(bayer, {upright_box(1, {0.3, 0.2, 0.1}, {0.0, 0.0})});
  const cv::Mat x = a.render().rgb.bgr;
  const cv::Mat y = b.render().rgb.bgr;
  ASSERT_EQ(y.type(), CV_8UC3);
  const cv::Scalar mean_x = cv::mean(x);
  const cv::Scalar mean_y = cv::mean(y);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean_x[c], mean_y[c], 3.0) << "channel " << c;
  EXPECT_GT(cv::norm(x, y, cv::NORM_INF), 0.0);
}

TEST(RgbModel, TwoCartonsPressedTogetherShowTheirRoundedEdgesAsADarkLine) {
  // Two plain boxes touching along x = 0, no gap: their folded edges turn away from the light, so the
  // line between them is darker than either top; with sharp edges it is not.
  const auto seam_and_tops = [](double edge_round_mm) {
    SimOptions options = noiseless();
    options.rig.rgb_width = 2048;  // 0.5 mm pixels, as the cell's camera
    options.rig.rgb_height = 1536;
    options.rgb.blur_sigma_px = 0.0;
    options.rgb.edge_round_mm = edge_round_mm;
    Box left = upright_box(1, {0.12, 0.10, 0.08}, {-0.06, 0.0});
    Box right = upright_box(2, {0.12, 0.10, 0.08}, {0.06, 0.0});
    left.surface = right.surface = Surface::none;
    const World world(options, {left, right});
    cv::Mat grey;
    cv::cvtColor(world.render().rgb.bgr, grey, cv::COLOR_BGR2GRAY);
    const CellCalibration& c = world.true_calibration();
    const auto pixel = [&](double x, double y) {
      const Eigen::Vector3d in_rgb =
          c.T_rgb_depth * (c.T_base_depth.inverse() * (world.bin().T_base_bin * Eigen::Vector3d(x, y, 0.08)));
      const Eigen::Vector2d uv = c.rgb.project(in_rgb);
      return cv::Point(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
    };
    // The darkest pixel across the seam, and the darker of the two tops 20 mm from it.
    int seam = 255;
    const cv::Point at = pixel(0.0, 0.02);
    for (int dx = -4; dx <= 4; ++dx) seam = std::min<int>(seam, grey.at<std::uint8_t>(at.y, at.x + dx));
    const int tops = std::min(grey.at<std::uint8_t>(pixel(-0.02, 0.02)), grey.at<std::uint8_t>(pixel(0.02, 0.02)));
    return std::make_pair(seam, tops);
  };
  const auto [rounded_seam, rounded_tops] = seam_and_tops(2.0);
  EXPECT_LT(rounded_seam, 0.8 * rounded_tops);
  const auto [sharp_seam, sharp_tops] = seam_and_tops(0.0);
  EXPECT_GT(sharp_seam, 0.95 * sharp_tops);
}

TEST(RgbModel, ACharucoBoardIsDetected) {
  SimOptions options = noiseless();
  options.scene.arrangement = "single";
  options.scene.charuco = true;
  options.scene.boxes = 1;
  options.scene.seed = 3;
  const World world(options);
  const cv::Mat image = world.render().rgb.bgr;
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> corners;
  cv::aruco::detectMarkers(image, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_5X5_100), corners, ids);
  // 7 x 5 squares carry 17 markers; a box may hide a few.
  EXPECT_GE(ids.size(), 10u);
}

}  // namespace
}  // namespace binpick::sim
