#pragma once
// Sub-pixel colour reads shared by the stages that sample the RGB image along
// lines projected from the face's plane (edge fit, seam search).

#include <array>

#include <opencv2/core.hpp>

namespace binpick::vision::detail {

/// Bilinear B, G, R at a sub-pixel position; false outside the image.
inline bool colour_at(const cv::Mat& bgr, const cv::Point2d& uv, std::array<float, 3>& out) {
  if (uv.x < 0.0 || uv.y < 0.0 || uv.x >= bgr.cols - 1 || uv.y >= bgr.rows - 1) return false;
  const int u0 = static_cast<int>(uv.x);
  const int v0 = static_cast<int>(uv.y);
  const auto fu = static_cast<float>(uv.x - u0);
  const auto fv = static_cast<float>(uv.y - v0);
  const cv::Vec3b* top = bgr.ptr<cv::Vec3b>(v0) + u0;
  const cv::Vec3b* bottom = bgr.ptr<cv::Vec3b>(v0 + 1) + u0;
  for (int ch = 0; ch < 3; ++ch) {
    const float upper = (1.0f - fu) * top[0][ch] + fu * top[1][ch];
    const float lower = (1.0f - fu) * bottom[0][ch] + fu * bottom[1][ch];
    out[static_cast<std::size_t>(ch)] = (1.0f - fv) * upper + fv * lower;
  }
  return true;
}

}  // namespace binpick::vision::detail
