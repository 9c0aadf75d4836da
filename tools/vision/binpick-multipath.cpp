// binpick-multipath: measures the bin walls' multipath on a recording of the
// empty bin (binpick-record, a few frames, depth averaging on): every floor
// reading's range against the calibrated floor, fitted as a bias that falls
// off from the walls. Prints the fit and the perception.multipath section to
// paste into the configuration; --png draws the residual against the distance
// to the nearest wall with the fitted curve.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "tool_support.hpp"
#include <boost/program_options.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <unistd.h>

#include "binpick/recording/recording.hpp"
#include "binpick/vision/fusion.hpp"
#include "binpick/vision/multipath.hpp"

namespace po = boost::program_options;
using namespace binpick;

namespace {

/// Residual (mm) against the distance to the wall (mm): the measured means as dots, the fit as a line.
cv::Mat plot(const vision::WallMultipathFit& fit) {
  constexpr int kWidth = 800, kHeight = 480, kLeft = 70, kRight = 20, kTop = 40, kBottom = 60;
  cv::Mat image(kHeight, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  const double max_d_mm = 1000.0 * fit.profile_step_m * static_cast<double>(fit.profile_mm.size());
  double low = -1.0, high = std::max(1.0, fit.wall_bias_mm + fit.floor_offset_mm);
  for (std::size_t k = 0; k < fit.profile_mm.size(); ++k) {
    if (fit.profile_count[k] == 0) continue;
    low = std::min(low, fit.profile_mm[k]);
    high = std::max(high, fit.profile_mm[k]);
  }
  low = std::floor(low) - 0.5;
  high = std::ceil(high) + 0.5;
  const auto x_of = [&](double d_mm) {
    return kLeft + static_cast<int>(std::lround(d_mm / max_d_mm * (kWidth - kLeft - kRight)));
  };
  const auto y_of = [&](double e_mm) {
    return kTop + static_cast<int>(std::lround((high - e_mm) / (high - low) * (kHeight - kTop - kBottom)));
  };
  const cv::Scalar grey(200, 200, 200), black(0, 0, 0), blue(200, 80, 0), red(0, 0, 220);
  for (int e = static_cast<int>(low); e <= static_cast<int>(high); ++e) {
    cv::line(image, {kLeft, y_of(e)}, {kWidth - kRight, y_of(e)}, e == 0 ? black : grey, 1);
    cv::putText(image, std::to_string(e), {10, y_of(e) + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1);
  }
  for (int d = 0; d <= static_cast<int>(max_d_mm); d += 50) {
    cv::line(image, {x_of(d), kTop}, {x_of(d), kHeight - kBottom}, grey, 1);
    cv::putText(image, std::to_string(d), {x_of(d) - 12, kHeight - kBottom + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black,
                1);
  }
  cv::putText(image, "distance to the nearest wall (mm)", {kWidth / 2 - 150, kHeight - 15}, cv::FONT_HERSHEY_SIMPLEX,
              0.55, black, 1);
  cv::putText(image, "floor range residual (mm): measured (dots), fit (line)", {kLeft, 25}, cv::FONT_HERSHEY_SIMPLEX,
              0.55, black, 1);
  for (std::size_t k = 0; k < fit.profile_mm.size(); ++k) {
    if (fit.profile_count[k] == 0) continue;
    const double d_mm = 1000.0 * fit.profile_step_m * (static_cast<double>(k) + 0.5);
    cv::circle(image, {x_of(d_mm), y_of(fit.profile_mm[k])}, 3, blue, cv::FILLED);
  }
  if (fit.decay_m > 0.0) {
    std::vector<cv::Point> curve;
    for (double d_mm = 0.0; d_mm <= max_d_mm; d_mm += 1.0) {
      curve.emplace_back(x_of(d_mm),
                         y_of(fit.floor_offset_mm + fit.wall_bias_mm * std::exp(-d_mm / 1000.0 / fit.decay_m)));
    }
    cv::polylines(image, curve, false, red, 2);
  }
  return image;
}

}  // namespace

int main(int argc, char** argv) {
  std::string recording_path, png_path;
  po::options_description flags(
      "Usage: binpick-multipath RECORDING [--png OUT]\n"
      "Measures the bin walls' multipath on a recording of the empty bin and prints the perception.multipath "
      "configuration");
  flags.add_options()("help,h", "this text")("png", po::value(&png_path),
                                             "also draw the floor's residual against the distance to the wall");
  po::options_description hidden;
  hidden.add_options()("recording", po::value(&recording_path));
  po::variables_map vm;
  if (const auto status =
          tools::parse_command_line(argc, argv, "binpick-multipath", flags, hidden, "recording", 1, vm)) {
    return *status;
  }
  if (recording_path.empty()) {
    std::cerr << "binpick-multipath: no RECORDING given\n\n" << flags << '\n';
    return 2;
  }
  try {
    const recording::RecordingReader reader(recording_path);
    const CellCalibration& calibration = reader.info().calibration;
    if (!calibration.bin) throw std::runtime_error(recording_path + "/recording.yaml: no bin: the floor is unknown");
    const bool interactive = isatty(STDERR_FILENO) != 0;
    std::vector<cv::Mat> depth;
    const auto& names = reader.frame_names();
    for (std::size_t k = 0; k < names.size(); ++k) {
      const recording::RecordedFrame frame = reader.read_frame(names[k]);
      const double unit =
          frame.frames.depth.depth_unit_m > 0.0 ? frame.frames.depth.depth_unit_m : calibration.depth_unit_m;
      depth.push_back(vision::depth_to_metres(frame.frames.depth.depth, unit, vision::DepthRangeOptions{}));
      if (interactive) std::cerr << "\rbinpick-multipath: " << (k + 1) << "/" << names.size() << std::flush;
    }
    if (interactive) std::cerr << '\n';
    const vision::WallMultipathFit fit = vision::fit_wall_multipath(depth, calibration);
    if (!fit.ok) throw std::runtime_error(recording_path + ": " + fit.why_not);
    std::printf("frames %zu  floor readings %d  residual rms %.2f mm\n", depth.size(), fit.points, fit.rms_mm);
    std::printf("bias at the walls %.2f mm, falling to 1/e over %.0f mm (%.2f mm at 20 mm, %.2f mm at 50 mm)\n",
                fit.wall_bias_mm, 1000.0 * fit.decay_m, fit.wall_bias_mm * std::exp(-0.02 / fit.decay_m),
                fit.wall_bias_mm * std::exp(-0.05 / fit.decay_m));
    std::printf(
        "floor offset %+.2f mm away from the walls%s\n", fit.floor_offset_mm,
        std::abs(fit.floor_offset_mm) > 2.0 ? " (more than 2 mm: check the hand-eye calibration's height)" : "");
    std::printf("\nperception:\n  multipath:\n    wall_bias_mm: %.2f\n    decay_m: %.3f\n",
                std::max(0.0, fit.wall_bias_mm), fit.decay_m > 0.0 ? fit.decay_m : 0.05);
    if (!png_path.empty() && !cv::imwrite(png_path, plot(fit))) {
      throw std::runtime_error(png_path + ": cannot be written");
    }
  } catch (const std::exception& error) {
    std::cerr << "binpick-multipath: " << error.what() << '\n';
    return 1;
  }
  return 0;
}
