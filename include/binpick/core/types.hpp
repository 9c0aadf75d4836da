#pragma once
// The data that flows from the sensors to the robot. Images are OpenCV
// matrices; geometry is Eigen. Units: metres and radians inside the
// program, millimetres only on the robot wire.

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "binpick/core/transform.hpp"

namespace binpick {

/// Pinhole model with OpenCV plumb-bob distortion (k1, k2, p1, p2, k3).
struct CameraIntrinsics {
  int width = 0;
  int height = 0;
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  std::array<double, 5> dist{};

  cv::Matx33d camera_matrix() const { return {fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0}; }
  bool has_distortion() const;
  /// Projects a point in the camera frame (z forward) to pixel coordinates, with distortion.
  Eigen::Vector2d project(const Eigen::Vector3d& point) const;
  /// The ray through pixel (u, v) at depth z = 1, undistorting iteratively.
  Eigen::Vector3d unproject(const Eigen::Vector2d& pixel) const;
  /// The same model for an image resized by `scale` (pixel sizes scale, distortion does not).
  CameraIntrinsics scaled(double scale) const;
};

/// The bin's inner volume: origin at the inner floor centre, z up.
struct BinGeometry {
  Transform T_base_bin = Transform::Identity();
  Eigen::Vector3d size{0.600, 0.400, 0.300};  ///< inner length x, width y, wall height z (m)

  /// Whether `p_bin` (bin frame) lies over the inner floor grown by `margin_m` on every side (shrunk
  /// when negative), at any height.
  bool over_floor(const Eigen::Vector3d& p_bin, double margin_m = 0.0) const {
    return std::abs(p_bin.x()) <= size.x() / 2.0 + margin_m && std::abs(p_bin.y()) <= size.y() / 2.0 + margin_m;
  }
};

/// Everything that maps pixels to the robot: both cameras and the extrinsics.
struct CellCalibration {
  CameraIntrinsics rgb;
  CameraIntrinsics depth;
  double depth_unit_m = 0.001;                      ///< metres per depth count
  Transform T_rgb_depth = Transform::Identity();    ///< depth frame -> rgb frame
  Transform T_base_depth = Transform::Identity();   ///< depth frame -> robot base
  std::optional<BinGeometry> bin;
};

/// A colour image, BGR 8-bit, as the RGB camera delivered it (after demosaicing).
struct RgbFrame {
  cv::Mat bgr;                ///< CV_8UC3
  std::uint64_t stamp_ns = 0; ///< acquisition time, CLOCK_REALTIME or the camera's clock
};

/// An organized ToF frame: depth along the optical axis and the amplitude image.
struct DepthFrame {
  cv::Mat depth;              ///< CV_16UC1, counts of depth_unit_m; 0 = no measurement
  cv::Mat amplitude;          ///< CV_16UC1, optional (empty when the sensor has none)
  std::uint64_t stamp_ns = 0;
  double depth_unit_m = 0.001;
};

/// An RGB and a depth frame taken together for one detection.
struct FrameSet {
  std::string name;           ///< the frame folder's name in a recording, or a capture counter
  RgbFrame rgb;
  DepthFrame depth;
  /// |rgb.stamp_ns - depth.stamp_ns|, reported so that stale pairs can be refused.
  std::uint64_t skew_ns() const {
    return rgb.stamp_ns > depth.stamp_ns ? rgb.stamp_ns - depth.stamp_ns : depth.stamp_ns - rgb.stamp_ns;
  }
};

/// One box top face found by the pipeline, in the robot base frame.
struct BoxCandidate {
  Transform T_base_face = Transform::Identity();  ///< origin at face centre, z = outward normal, x = long side
  double face_length_m = 0.0;
  double face_width_m = 0.0;
  double height_m = 0.0;        ///< box height above what it stands on; 0 when unknown
  double confidence = 0.0;      ///< 0..1
  int layer = 0;                ///< 0 free on top, 1 a former parent whose child is gone
  bool free = true;             ///< nothing rests on it
  std::vector<cv::Point2f> mask_rgb_polygon;  ///< outline in full-resolution RGB pixels
};

/// What the robot receives: the suction tool frame at the target (robot-protocol.md PICK).
struct PickPose {
  std::uint32_t pick_id = 0;
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();
  std::array<double, 4> quaternion_wxyz{1.0, 0.0, 0.0, 0.0};
  double face_length_mm = 0.0;
  double face_width_mm = 0.0;
  double height_mm = 0.0;
  double confidence = 0.0;
  int layer = 0;
};

/// The pick pose for a candidate with the tool convention of the protocol.
PickPose make_pick_pose(const BoxCandidate& candidate, double reference_yaw_rad, std::uint32_t pick_id);

}  // namespace binpick
