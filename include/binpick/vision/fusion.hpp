#pragma once
// Fusion of the ToF depth grid with the RGB image through the calibration:
// every depth pixel is unprojected with the depth intrinsics, moved into the
// RGB camera with T_rgb_depth and projected with the RGB intrinsics and
// distortion (no homography: that only holds for one plane), so every 3D point
// gets a colour and a segment label; then it is moved to the robot base with
// T_base_depth. The result stays organized on the depth grid.

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "binpick/core/schema.hpp"
#include "binpick/core/types.hpp"

namespace binpick::vision {

/// A point cloud on the depth sensor's pixel grid, in the robot base frame.
struct OrganizedCloud {
  int width = 0;
  int height = 0;
  std::vector<Eigen::Vector3f> points;  ///< base frame (m); NaN where there is no measurement
  std::vector<cv::Point2f> rgb_pixels;  ///< projection into the RGB image; (-1, -1) when outside it
  std::vector<cv::Vec3b> colors;        ///< BGR at the projection; black when outside
  std::vector<int> labels;              ///< RGB segment owning the projection, or -1
  int valid_count = 0;

  std::size_t size() const { return points.size(); }
  bool valid(std::size_t index) const { return !std::isnan(points[index].x()); }
  int index(int u, int v) const { return v * width + u; }
};

/// Depth counts to metres, with the sensor's working range applied.
struct DepthRangeOptions {
  double min_m = 0.2;  ///< nearer measurements are dropped (lens flare, the gripper)
  double max_m = 3.0;  ///< farther measurements are dropped (multipath, beyond the bin)

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("min_m", min_m, "Depth readings nearer than this are ignored (m).", schema::range(0.0, 10.0));
    v.field("max_m", max_m, "Depth readings farther than this are ignored (m).", schema::range(0.01, 20.0));
  }
};

/// CV_16UC1 counts -> CV_32FC1 metres, 0 where there is no usable reading.
cv::Mat depth_to_metres(const cv::Mat& depth_counts, double depth_unit_m, const DepthRangeOptions& options);

class Fusion {
 public:
  /// Precomputes the depth rays in the base and RGB frames; throws std::invalid_argument when the calibration has no
  /// depth camera.
  explicit Fusion(const CellCalibration& calibration);

  /// `depth_m` is CV_32FC1 metres at the depth resolution (0 = none). `bgr` may be
  /// empty (no colours); `labels` is CV_32SC1 at the RGB size or empty (all -1).
  OrganizedCloud fuse(const cv::Mat& depth_m, const cv::Mat& bgr, const cv::Mat& labels) const;

  const CellCalibration& calibration() const { return calibration_; }

 private:
  CellCalibration calibration_;
  /// Per depth pixel, its ray at z = 1 turned into the base and the RGB camera frames: a reading z
  /// lies at ray * z + the frame's translation of the depth camera.
  std::vector<Eigen::Vector3d> base_rays_;
  std::vector<Eigen::Vector3d> rgb_rays_;
};

}  // namespace binpick::vision
