#pragma once
// Sub-pixel colour reads shared by the stages that sample the RGB image along
// lines projected from the face's plane (edge fit, seam search).

#include <array>
#include <cstdint>
#include <cstring>

#include <opencv2/core.hpp>
#include <opencv2/core/hal/intrin.hpp>

namespace binpick::vision::detail {

/// Bilinear B, G, R between the four pixels from `top` and `bottom` (a row below), channel by channel.
/// Out of line: colour_at calls it at the image's right edge only, and inlined it would keep
/// colour_at itself from being inlined into the sampling loops.
[[gnu::noinline]] inline void blend_pixels(const cv::Vec3b* top, const cv::Vec3b* bottom, float fu, float fv,
                                           std::array<float, 3>& out) {
  for (int ch = 0; ch < 3; ++ch) {
    const float upper = (1.0f - fu) * top[0][ch] + fu * top[1][ch];
    const float lower = (1.0f - fu) * bottom[0][ch] + fu * bottom[1][ch];
    out[static_cast<std::size_t>(ch)] = (1.0f - fv) * upper + fv * lower;
  }
}

/// Bilinear B, G, R at a sub-pixel position; false outside the image.
inline bool colour_at(const cv::Mat& bgr, const cv::Point2d& uv, std::array<float, 3>& out) {
  if (uv.x < 0.0 || uv.y < 0.0 || uv.x >= bgr.cols - 1 || uv.y >= bgr.rows - 1) return false;
  const int u0 = static_cast<int>(uv.x);
  const int v0 = static_cast<int>(uv.y);
  const auto fu = static_cast<float>(uv.x - u0);
  const auto fv = static_cast<float>(uv.y - v0);
  const cv::Vec3b* top = bgr.ptr<cv::Vec3b>(v0) + u0;
  const cv::Vec3b* bottom = bgr.ptr<cv::Vec3b>(v0 + 1) + u0;
#if CV_SIMD128
  // The three channels at once, lane by lane the products and sums of blend_pixels. A pixel is
  // read as four bytes, the last one the next pixel's: not at the row's last two pixels.
  if (u0 + 2 < bgr.cols) {
    const auto load = [](const cv::Vec3b* pixel) {
      // Copied to an aligned buffer first: OpenCV's load reads the four bytes as one int.
      alignas(4) std::array<std::uint8_t, 4> four{};
      std::memcpy(four.data(), reinterpret_cast<const std::uint8_t*>(pixel), four.size());
      return cv::v_cvt_f32(cv::v_reinterpret_as_s32(cv::v_load_expand_q(four.data())));
    };
    const cv::v_float32x4 left_weight = cv::v_setall_f32(1.0f - fu), right_weight = cv::v_setall_f32(fu);
    const cv::v_float32x4 upper = left_weight * load(top) + right_weight * load(top + 1);
    const cv::v_float32x4 lower = left_weight * load(bottom) + right_weight * load(bottom + 1);
    const cv::v_float32x4 value = cv::v_setall_f32(1.0f - fv) * upper + cv::v_setall_f32(fv) * lower;
    std::array<float, cv::v_float32x4::nlanes> lanes{};
    cv::v_store(lanes.data(), value);
    out = {lanes[0], lanes[1], lanes[2]};
    return true;
  }
#endif
  blend_pixels(top, bottom, fu, fv, out);
  return true;
}

/// The grey level of a B, G, R colour: the three channels' mean, as the seam reads compare them.
inline float grey_of(const std::array<float, 3>& colour) { return (colour[0] + colour[1] + colour[2]) / 3.0f; }

}  // namespace binpick::vision::detail
