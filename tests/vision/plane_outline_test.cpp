// The face frame from an outline and the region plane fit, on point sets
// large enough to take their fast paths (the hull pre-filter, the subsample).

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "binpick/vision/face.hpp"
#include "binpick/vision/organized.hpp"

namespace binpick::vision {
namespace {

// Points filling a rectangle turned by `angle` about z at height 0.3 m, plus a
// few stray points outside it: the stray ones are hull vertices.
std::vector<Eigen::Vector3d> filled_rectangle(int count, double angle, std::mt19937& rng) {
  std::uniform_real_distribution<double> along(-0.15, 0.15), across(-0.05, 0.05), stray(-0.2, 0.2);
  const Eigen::Vector2d x(std::cos(angle), std::sin(angle));
  const Eigen::Vector2d y(-x.y(), x.x());
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector2d p =
        k % 500 == 0 ? Eigen::Vector2d(stray(rng), stray(rng)) : Eigen::Vector2d(x * along(rng) + y * across(rng));
    points.emplace_back(0.5 + p.x(), 0.1 + p.y(), 0.3);
  }
  return points;
}

Plane horizontal_plane() {
  Plane plane;
  plane.centroid = Eigen::Vector3d(0.5, 0.1, 0.3);
  return plane;
}

TEST(FrameFromOutline, ManyPointsGiveTheMinimumRectangleOfAllOfThem) {
  std::mt19937 rng(7);
  for (const double angle : {0.0, 0.3, 0.785398, 1.2}) {
    const std::vector<Eigen::Vector3d> points = filled_rectangle(20000, angle, rng);
    Face face;
    frame_from_outline(points, horizontal_plane(), 0.0, face);
    // The reference: minAreaRect of every point, in the same millimetre frame (e1 = x, e2 = y).
    std::vector<cv::Point2f> flat;
    for (const auto& p : points) {
      flat.emplace_back(static_cast<float>((p.x() - 0.5) * 1000.0), static_cast<float>((p.y() - 0.1) * 1000.0));
    }
    const cv::RotatedRect rect = cv::minAreaRect(flat);
    const double longer = static_cast<double>(std::max(rect.size.width, rect.size.height)) / 1000.0;
    const double shorter = static_cast<double>(std::min(rect.size.width, rect.size.height)) / 1000.0;
    EXPECT_NEAR(face.length_m, longer, 1e-6) << "angle " << angle;
    EXPECT_NEAR(face.width_m, shorter, 1e-6) << "angle " << angle;
    EXPECT_NEAR(face.T_base_face.translation().x(), 0.5 + static_cast<double>(rect.center.x) / 1000.0, 1e-6);
    EXPECT_NEAR(face.T_base_face.translation().y(), 0.1 + static_cast<double>(rect.center.y) / 1000.0, 1e-6);
  }
}

TEST(FrameFromOutline, ManyPointsOnALineAreNotLost) {
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < 1000; ++k) points.emplace_back(0.4 + 0.0002 * k, 0.1, 0.3);
  Face face;
  frame_from_outline(points, horizontal_plane(), 0.0, face);
  EXPECT_NEAR(face.length_m, 0.1998, 1e-6);
  EXPECT_NEAR(face.width_m, 0.0, 1e-6);
}

// One region covering a w x h grid of points on a plane tilted 5 degrees, with 3 mm noise.
struct TiltedGrid {
  OrganizedCloud cloud;
  Regions regions;
  Eigen::Vector3d normal;

  TiltedGrid(int width, int height, std::mt19937& rng) {
    cloud.width = width;
    cloud.height = height;
    const double tilt = 5.0 * 3.14159265358979323846 / 180.0;
    normal = Eigen::Vector3d(std::sin(tilt), 0.0, std::cos(tilt));
    std::normal_distribution<double> noise(0.0, 0.003);
    regions.pixels.emplace_back();
    for (int v = 0; v < height; ++v) {
      for (int u = 0; u < width; ++u) {
        const double x = 0.006 * u, y = 0.006 * v;
        const double z = 0.2 - std::tan(tilt) * x + noise(rng);
        cloud.points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
        regions.pixels[0].push_back(cloud.index(u, v));
        regions.id.push_back(0);
      }
    }
    cloud.valid_count = width * height;
  }
};

TEST(PlaneFitter, ARegionLargerThanMaxPointsIsFittedOnASubsampleAsWell) {
  std::mt19937 rng(3);
  const TiltedGrid floor(200, 160, rng);  // 32000 points, like the bin floor
  PlaneFitOptions options;
  options.max_points = 6000;
  std::vector<Eigen::Vector3f> support;
  const Plane plane = PlaneFitter(options).fit(floor.cloud, floor.regions, 0, Eigen::Vector3d::UnitZ(), support);
  EXPECT_LE(support.size(), 6000u);
  EXPECT_GE(support.size(), 4000u);
  EXPECT_LT(std::acos(std::min(1.0, plane.normal.dot(floor.normal))) * 180.0 / 3.14159265358979323846, 0.05);
  EXPECT_NEAR(plane.rms_m, 0.003, 0.0005);
}

TEST(PlaneFitter, ARegionWithinMaxPointsUsesEveryInteriorPoint) {
  std::mt19937 rng(4);
  const TiltedGrid face(40, 30, rng);
  PlaneFitOptions options;
  options.refits = 0;
  std::vector<Eigen::Vector3f> support;
  PlaneFitter(options).fit(face.cloud, face.regions, 0, Eigen::Vector3d::UnitZ(), support);
  EXPECT_EQ(support.size(), static_cast<std::size_t>(38 * 28));  // the border ring is left out
}

TEST(FaceOutliner, ARegionLargerThanTheLimitIsOutlinedFromItsBorderAlike) {
  std::mt19937 rng(5);
  const TiltedGrid floor(200, 160, rng);  // 32000 pixels
  CellCalibration calibration;
  calibration.depth = {200, 160, 180.0, 180.0, 100.0, 80.0, {}};
  calibration.T_base_depth.translation() = Eigen::Vector3d(0.6, 0.48, 1.4);
  std::vector<Eigen::Vector3f> support;
  const Plane plane =
      PlaneFitter(PlaneFitOptions{}).fit(floor.cloud, floor.regions, 0, Eigen::Vector3d::UnitZ(), support);
  OutlineOptions every_pixel;
  every_pixel.use_rgb = false;
  every_pixel.border_only_above_px = 1000000;
  OutlineOptions border_only = every_pixel;
  border_only.border_only_above_px = 6000;
  // Mixed pixels sliding down the box side: the outer two rings lie 20 mm below the plane.
  TiltedGrid ramped = floor;
  for (int v = 0; v < 160; ++v) {
    for (int u = 0; u < 200; ++u) {
      if (std::min({u, v, 199 - u, 159 - v}) < 2)
        ramped.cloud.points[static_cast<std::size_t>(v * 200 + u)].z() -= 0.02f;
    }
  }
  for (const TiltedGrid* grid : std::initializer_list<const TiltedGrid*>{&floor, &ramped}) {
    const Face all = FaceOutliner(every_pixel, calibration).outline(grid->cloud, grid->regions.pixels[0], plane, {});
    const Face border = FaceOutliner(border_only, calibration).outline(grid->cloud, grid->regions.pixels[0], plane, {});
    const double inner = grid == &floor ? 1.194 : 1.170;  // the ramp is not the face's
    EXPECT_NEAR(all.length_m, inner / std::cos(5.0 * 3.14159265358979323846 / 180.0), 0.01);
    EXPECT_NEAR(border.length_m, all.length_m, 0.002);
    EXPECT_NEAR(border.width_m, all.width_m, 0.002);
    EXPECT_LT((border.T_base_face.translation() - all.T_base_face.translation()).norm(), 0.002);
  }
}

}  // namespace
}  // namespace binpick::vision
