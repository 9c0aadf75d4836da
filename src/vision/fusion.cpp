#include "binpick/vision/fusion.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "parallel.hpp"

namespace binpick::vision {

cv::Mat depth_to_metres(const cv::Mat& depth_counts, double depth_unit_m, const DepthRangeOptions& options) {
  if (depth_counts.empty() || depth_counts.type() != CV_16UC1) {
    return cv::Mat(depth_counts.size(), CV_32FC1, cv::Scalar(0.0f));
  }
  cv::Mat out(depth_counts.size(), CV_32FC1);
  for (int v = 0; v < depth_counts.rows; ++v) {
    const auto* in = depth_counts.ptr<std::uint16_t>(v);
    auto* row = out.ptr<float>(v);
    // Every pixel written, without a branch (vectorised): 0 where there is no usable reading.
    for (int u = 0; u < depth_counts.cols; ++u) {
      const double z = in[u] * depth_unit_m;
      row[u] = in[u] != 0 && z >= options.min_m && z <= options.max_m ? static_cast<float>(z) : 0.0f;
    }
  }
  return out;
}

Fusion::Fusion(const CellCalibration& calibration) : calibration_(calibration) {
  const CameraIntrinsics& depth = calibration_.depth;
  if (depth.width <= 0 || depth.height <= 0 || depth.fx <= 0.0 || depth.fy <= 0.0) {
    throw std::invalid_argument("fusion: the calibration has no usable depth intrinsics (depth.width/height/K)");
  }
  const auto n = static_cast<std::size_t>(depth.width) * static_cast<std::size_t>(depth.height);
  base_rays_.resize(n);
  rgb_rays_.resize(n);
  for (int v = 0; v < depth.height; ++v) {
    for (int u = 0; u < depth.width; ++u) {
      const Eigen::Vector3d ray = depth.unproject({u, v});
      const auto i = static_cast<std::size_t>(v * depth.width + u);
      base_rays_[i] = calibration_.T_base_depth.linear() * ray;
      rgb_rays_[i] = calibration_.T_rgb_depth.linear() * ray;
    }
  }
}

OrganizedCloud Fusion::fuse(const cv::Mat& depth_m, const cv::Mat& bgr, const cv::Mat& labels) const {
  const CameraIntrinsics& rgb = calibration_.rgb;
  OrganizedCloud cloud;
  cloud.width = calibration_.depth.width;
  cloud.height = calibration_.depth.height;
  const std::size_t n = base_rays_.size();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cloud.points.assign(n, Eigen::Vector3f(nan, nan, nan));
  cloud.rgb_pixels.assign(n, cv::Point2f(-1.0f, -1.0f));
  cloud.colors.assign(n, cv::Vec3b(0, 0, 0));
  cloud.labels.assign(n, -1);
  if (depth_m.type() != CV_32FC1 || depth_m.cols != cloud.width || depth_m.rows != cloud.height) return cloud;
  const bool have_rgb = !bgr.empty() && bgr.type() == CV_8UC3 && rgb.fx > 0.0;
  const bool have_labels = have_rgb && labels.type() == CV_32SC1 && labels.size() == bgr.size();
  const Eigen::Vector3d base_origin = calibration_.T_base_depth.translation();
  const Eigen::Vector3d rgb_origin = calibration_.T_rgb_depth.translation();
  detail::for_each_index(cloud.height, [&](int v) {
    const float* row = depth_m.ptr<float>(v);
    for (int u = 0; u < cloud.width; ++u) {
      const float z = row[u];
      if (!(z > 0.0f)) continue;
      const std::size_t i = static_cast<std::size_t>(v * cloud.width + u);
      cloud.points[i] = (base_rays_[i] * static_cast<double>(z) + base_origin).cast<float>();
      if (!have_rgb) continue;
      const Eigen::Vector3d p_rgb = rgb_rays_[i] * static_cast<double>(z) + rgb_origin;
      if (p_rgb.z() <= 0.0) continue;
      const Eigen::Vector2d pixel = rgb.project(p_rgb);
      const int pu = static_cast<int>(std::lround(pixel.x()));
      const int pv = static_cast<int>(std::lround(pixel.y()));
      if (pu < 0 || pv < 0 || pu >= bgr.cols || pv >= bgr.rows) continue;
      cloud.rgb_pixels[i] = cv::Point2f(static_cast<float>(pixel.x()), static_cast<float>(pixel.y()));
      cloud.colors[i] = bgr.at<cv::Vec3b>(pv, pu);
      if (have_labels) cloud.labels[i] = labels.at<int>(pv, pu);
    }
  });
  cloud.valid_count = cv::countNonZero(depth_m > 0.0f);
  return cloud;
}

}  // namespace binpick::vision
