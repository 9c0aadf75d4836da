// The fast profile's first stage cuts the depth image to the bin: the cut must
// hold the whole bin (floor and rim) and drop the cell floor around it, and the
// pipeline must find the same boxes with it as without it.

#include "synthetic_scene.hpp"
#include <gtest/gtest.h>

#include "binpick/vision/evaluation.hpp"
#include "binpick/vision/organized.hpp"
#include "binpick/vision/pipeline.hpp"

namespace binpick::vision {
namespace {

constexpr double kNanZ = -99.0;  // marks the point without a reading below

/// Where a point of the bin frame lands in the depth image.
cv::Point2d depth_pixel(const CellCalibration& calibration, const Eigen::Vector3d& in_bin) {
  const Eigen::Vector3d q = calibration.T_base_depth.inverse() * calibration.bin->T_base_bin * in_bin;
  const Eigen::Vector2d uv = calibration.depth.project(q);
  return {uv.x(), uv.y()};
}

TEST(BinCrop, HoldsTheBinAndItsMarginAndLittleElse) {
  const CellCalibration calibration = testing::test_calibration();
  const BinCropOptions options;
  const BinCrop crop(options, calibration);
  const cv::Rect& roi = crop.roi();
  const Eigen::Vector3d& size = calibration.bin->size;
  for (const double z : {0.0, size.z()}) {
    for (const double sx : {-1.0, 1.0}) {
      for (const double sy : {-1.0, 1.0}) {
        const Eigen::Vector3d corner(sx * (size.x() / 2.0 + options.margin_m), sy * (size.y() / 2.0 + options.margin_m),
                                     z);
        const cv::Point2d uv = depth_pixel(calibration, corner);
        EXPECT_TRUE(roi.contains(cv::Point(static_cast<int>(uv.x), static_cast<int>(uv.y))))
            << "corner " << sx << " " << sy << " at z " << z << " -> " << uv;
      }
    }
  }
  // The test cell's ToF sees about three times the bin's area.
  EXPECT_LT(roi.area(), calibration.depth.width * calibration.depth.height / 2);
  EXPECT_GT(roi.area(), calibration.depth.width * calibration.depth.height / 8);
}

TEST(BinCrop, ZeroesEveryReadingOutsideAndCountsThem) {
  const CellCalibration calibration = testing::test_calibration();
  const BinCrop crop(BinCropOptions{}, calibration);
  cv::Mat depth(calibration.depth.height, calibration.depth.width, CV_32FC1, cv::Scalar(1.2f));
  depth.at<float>(0, 0) = 0.0f;  // already without a reading: not counted
  const int dropped = crop.apply(depth);
  const cv::Rect& roi = crop.roi();
  EXPECT_EQ(dropped, depth.rows * depth.cols - roi.area() - 1);
  EXPECT_EQ(cv::countNonZero(depth), roi.area());
  EXPECT_EQ(cv::countNonZero(depth(roi)), roi.area());
}

TEST(BinCrop, KeepsTheWholeFrameWhenDisabledOrWithoutABin) {
  CellCalibration calibration = testing::test_calibration();
  BinCropOptions disabled;
  disabled.enabled = false;
  const cv::Rect whole(0, 0, calibration.depth.width, calibration.depth.height);
  cv::Mat depth(calibration.depth.height, calibration.depth.width, CV_32FC1, cv::Scalar(1.2f));
  const BinCrop off(disabled, calibration);
  EXPECT_EQ(off.roi(), whole);
  EXPECT_EQ(off.apply(depth), 0);
  calibration.bin.reset();
  const BinCrop no_bin(BinCropOptions{}, calibration);
  EXPECT_EQ(no_bin.roi(), whole);
  EXPECT_EQ(no_bin.apply(depth), 0);
  EXPECT_EQ(cv::countNonZero(depth), depth.rows * depth.cols);
}

TEST(BinCrop, RejectsANegativeMargin) {
  BinCropOptions options;
  options.margin_m = -0.01;
  EXPECT_THROW(BinCrop(options, testing::test_calibration()), std::exception);
}

TEST(BinCrop, PointsOnTheWallsJoinNoRegion) {
  const CellCalibration calibration = testing::test_calibration();
  const Transform& T_base_bin = calibration.bin->T_base_bin;
  OrganizedCloud cloud;
  cloud.width = 5;
  cloud.height = 1;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (const Eigen::Vector3d& in_bin : {Eigen::Vector3d(0.0, 0.199, 0.1),     // a box top by the wall
                                        Eigen::Vector3d(0.0, 0.203, 0.1),     // the wall's inner face
                                        Eigen::Vector3d(-0.305, 0.0, 0.02),   // the wall at the floor
                                        Eigen::Vector3d(0.0, 0.21, 0.248),    // the rim's top
                                        Eigen::Vector3d(0.0, 0.0, kNanZ)}) {  // no reading
    cloud.points.push_back(in_bin.z() == kNanZ ? Eigen::Vector3f(nan, nan, nan) : (T_base_bin * in_bin).cast<float>());
  }
  const std::vector<Eigen::Vector3f> up(5, Eigen::Vector3f::UnitZ());
  std::vector<Eigen::Vector3f> normals = up;
  EXPECT_EQ(BinCrop(BinCropOptions{}, calibration).exclude_walls(cloud, normals), 2);
  EXPECT_TRUE(normals[0].allFinite());
  EXPECT_FALSE(normals[1].allFinite());
  EXPECT_FALSE(normals[2].allFinite());
  EXPECT_TRUE(normals[3].allFinite());
  BinCropOptions off;
  off.no_growth_on_walls = false;
  normals = up;
  EXPECT_EQ(BinCrop(off, calibration).exclude_walls(cloud, normals), 0);
  EXPECT_TRUE(normals[1].allFinite());
}

TEST(BinCrop, ABoxPressedAgainstAWallEndsAtTheWall) {
  // A box as tall as the wall's foot it stands against meets the wall's face at its own height.
  const CellCalibration calibration = testing::test_calibration();
  const Eigen::Vector3d size(0.12, 0.09, 0.15);
  const double against_wall_y = calibration.bin->size.y() / 2.0 - size.y() / 2.0;
  testing::SceneOptions noise;
  noise.seed = 3;
  const testing::Scene scene =
      testing::render_scene("against_wall", {testing::flat_box(1, 0.05, against_wall_y, 0.0, size)}, noise);
  // The simulated sensor's wall multipath is corrected (here there is none): the top reads flat up
  // to the wall, 2-4 mm higher there than without the correction, level with the wall's face.
  const DetectionResult result = Pipeline(PerceptionOptions{}, scene.calibration).detect(scene.frames);
  ASSERT_TRUE(result.ok());
  EXPECT_GT(result.counts.at("wall_points"), 0);
  ASSERT_EQ(result.candidates.size(), 1u);
  const BoxCandidate& offered = result.candidates[0];
  const Eigen::Vector3d top_centre = scene.boxes[0].T_base_box * Eigen::Vector3d(0.0, 0.0, size.z() / 2.0);
  EXPECT_LT((offered.T_base_face.translation() - top_centre).norm(), 0.003);
  EXPECT_LT(offered.face_width_m, size.y() + 0.006);
}

TEST(BinCrop, ThePipelineFindsTheSameBoxesWithAndWithoutIt) {
  const testing::Scene scene = testing::make_scene("cluttered", 7);
  PerceptionOptions cropped;
  PerceptionOptions whole = cropped;
  whole.fast.bin_crop.enabled = false;
  const DetectionResult with_crop = Pipeline(cropped, scene.calibration).detect(scene.frames);
  const DetectionResult without = Pipeline(whole, scene.calibration).detect(scene.frames);
  ASSERT_TRUE(with_crop.ok() && without.ok());
  EXPECT_GT(with_crop.counts.at("outside_bin"), 0);
  const FrameEvaluation a = evaluate_frame(with_crop.candidates, scene.truth);
  const FrameEvaluation b = evaluate_frame(without.candidates, scene.truth);
  EXPECT_GT(b.true_positives, 0);
  EXPECT_EQ(a.true_positives, b.true_positives);
  EXPECT_EQ(a.false_positives, b.false_positives);
  EXPECT_EQ(a.rank0_free, b.rank0_free);
}

}  // namespace
}  // namespace binpick::vision
