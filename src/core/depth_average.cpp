#include "binpick/core/depth_average.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace binpick {

DepthFrame average_depth_frames(const std::vector<DepthFrame>& frames, double max_spread_m) {
  if (frames.empty()) return {};
  const DepthFrame& first = frames.front();
  if (first.depth.empty() || first.depth.type() != CV_16UC1) return first;
  std::vector<const DepthFrame*> usable;
  for (const DepthFrame& frame : frames) {
    if (frame.depth.size() == first.depth.size() && frame.depth.type() == CV_16UC1 &&
        frame.depth_unit_m == first.depth_unit_m) {
      usable.push_back(&frame);
    }
  }
  if (usable.size() == 1) return first;
  DepthFrame out;
  out.stamp_ns = first.stamp_ns;
  out.depth_unit_m = first.depth_unit_m;
  out.depth = cv::Mat::zeros(first.depth.size(), CV_16UC1);
  const double spread_counts = first.depth_unit_m > 0.0 ? max_spread_m / first.depth_unit_m : 0.0;
  const std::size_t need = (usable.size() + 1) / 2;
  std::vector<std::uint16_t> readings;
  readings.reserve(usable.size());
  for (int v = 0; v < out.depth.rows; ++v) {
    auto* row = out.depth.ptr<std::uint16_t>(v);
    for (int u = 0; u < out.depth.cols; ++u) {
      readings.clear();
      for (const DepthFrame* frame : usable) {
        const std::uint16_t d = frame->depth.ptr<std::uint16_t>(v)[u];
        if (d != 0) readings.push_back(d);
      }
      if (readings.size() < need) continue;
      const auto middle = readings.begin() + static_cast<long>(readings.size() / 2);
      std::nth_element(readings.begin(), middle, readings.end());
      const double median = *middle;
      double sum = 0.0;
      int count = 0;
      for (const std::uint16_t d : readings) {
        if (std::abs(d - median) <= spread_counts) {
          sum += d;
          ++count;
        }
      }
      if (static_cast<std::size_t>(count) >= need) row[u] = static_cast<std::uint16_t>(std::lround(sum / count));
    }
  }
  // Amplitude: the mean over the frames that have one of the right size.
  cv::Mat sum;
  int amplitudes = 0;
  for (const DepthFrame* frame : usable) {
    if (frame->amplitude.size() != first.depth.size() || frame->amplitude.type() != CV_16UC1) continue;
    if (sum.empty()) sum = cv::Mat::zeros(first.depth.size(), CV_64FC1);
    cv::Mat as_double;
    frame->amplitude.convertTo(as_double, CV_64FC1);
    sum += as_double;
    ++amplitudes;
  }
  if (amplitudes > 0) sum.convertTo(out.amplitude, CV_16UC1, 1.0 / amplitudes);
  return out;
}

}  // namespace binpick
