// binpick-detect: runs the perception pipeline on recorded frames and writes,
// per frame, the detections (binpick-detections/1 JSON) and an overlay a person
// can check at a glance: the masks, the rank numbers and the pose axes.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "tool_support.hpp"
#include <boost/program_options.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <unistd.h>

#include "binpick/config/config.hpp"
#include "binpick/recording/recording.hpp"
#include "binpick/vision/pipeline.hpp"

namespace po = boost::program_options;
using namespace binpick;

namespace {

cv::Point2f project_base(const CameraIntrinsics& rgb, const Transform& T_rgb_base, const Eigen::Vector3d& p) {
  const Eigen::Vector2d uv = rgb.project(T_rgb_base * p);
  return {static_cast<float>(uv.x()), static_cast<float>(uv.y())};
}

/// Masks filled translucent (green: offered first, blue: the others), rank numbers, tool axes.
cv::Mat overlay(const cv::Mat& bgr, const vision::DetectionResult& result, const CellCalibration& calibration,
                double reference_yaw_rad) {
  cv::Mat out =
      bgr.empty() ? cv::Mat(calibration.rgb.height, calibration.rgb.width, CV_8UC3, cv::Scalar::all(0)) : bgr.clone();
  cv::Mat fill = out.clone();
  std::vector<std::vector<cv::Point>> polygons(result.candidates.size());
  for (std::size_t rank = 0; rank < result.candidates.size(); ++rank) {
    std::vector<cv::Point>& polygon = polygons[rank];
    for (const auto& p : result.candidates[rank].mask_rgb_polygon) polygon.emplace_back(cvRound(p.x), cvRound(p.y));
    if (polygon.size() >= 3) {
      cv::fillPoly(fill, std::vector<std::vector<cv::Point>>{polygon},
                   rank == 0 ? cv::Scalar(0, 200, 0) : cv::Scalar(200, 120, 0));
    }
  }
  cv::addWeighted(fill, 0.35, out, 0.65, 0.0, out);
  const double thickness = std::max(2.0, out.cols / 700.0);
  const Transform T_rgb_base = vision::rgb_from_base(calibration);
  for (std::size_t rank = 0; rank < result.candidates.size(); ++rank) {
    const auto& c = result.candidates[rank];
    const std::vector<cv::Point>& polygon = polygons[rank];
    if (polygon.size() >= 2) {
      cv::polylines(out, std::vector<std::vector<cv::Point>>{polygon}, true, cv::Scalar(255, 255, 255),
                    static_cast<int>(thickness));
    }
    const Transform tool = tool_pose_from_face(c.T_base_face, reference_yaw_rad);
    const Eigen::Vector3d origin = tool.translation();
    const double axis_m = std::min(0.06, c.face_width_m / 2.0);
    const cv::Point2f o = project_base(calibration.rgb, T_rgb_base, origin);
    const cv::Point2f x = project_base(calibration.rgb, T_rgb_base, origin + tool.linear().col(0) * axis_m);
    const cv::Point2f y = project_base(calibration.rgb, T_rgb_base, origin + tool.linear().col(1) * axis_m);
    cv::arrowedLine(out, o, x, cv::Scalar(0, 0, 255), static_cast<int>(thickness), cv::LINE_AA, 0, 0.15);
    cv::arrowedLine(out, o, y, cv::Scalar(0, 255, 0), static_cast<int>(thickness), cv::LINE_AA, 0, 0.15);
    cv::circle(out, o, static_cast<int>(thickness * 2), cv::Scalar(255, 0, 0), cv::FILLED);
    const double scale = out.cols / 1000.0;
    cv::putText(out, std::to_string(rank), o + cv::Point2f(8.0f, -8.0f), cv::FONT_HERSHEY_SIMPLEX, scale,
                cv::Scalar(0, 0, 0), static_cast<int>(thickness * 2.5), cv::LINE_AA);
    cv::putText(out, std::to_string(rank), o + cv::Point2f(8.0f, -8.0f), cv::FONT_HERSHEY_SIMPLEX, scale,
                cv::Scalar(0, 255, 255), static_cast<int>(thickness), cv::LINE_AA);
  }
  return out;
}

/// One line per face: where it is (base frame, mm), its size and tilt, and the ranking's verdict.
void print_faces(std::ostream& out, const std::string& frame, const vision::PipelineTrace& trace) {
  for (std::size_t k = 0; k < trace.faces.size(); ++k) {
    const vision::Face& face = trace.faces[k];
    const Eigen::Vector3d c = face.T_base_face.translation() * 1000.0;
    const double tilt = rad_to_deg(std::acos(std::clamp(face.T_base_face.linear()(2, 2), -1.0, 1.0)));
    out << frame << " face " << k << ": centre [" << std::lround(c.x()) << ", " << std::lround(c.y()) << ", "
        << std::lround(c.z()) << "] mm, " << std::lround(face.length_m * 1000.0) << " x "
        << std::lround(face.width_m * 1000.0) << " mm, tilt " << std::lround(tilt) << " deg, "
        << (face.fold_deg > 0.0 ? "fold " + std::to_string(std::lround(face.fold_deg)) + " deg, " : "")
        << face.support.size() << " points, higher border " << std::lround(face.higher_border * 100.0) << " %, hidden "
        << std::lround(face.hidden_share * 100.0) << " %, "
        << (face.continued_side_m > 0.0
                ? "level past a higher side " + std::to_string(std::lround(face.continued_side_m * 1000.0)) + " mm, "
                : "")
        << (face.rgb_outline ? "RGB" : "depth") << " outline: " << (k < trace.verdicts.size() ? trace.verdicts[k] : "?")
        << '\n';
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string recording_path, frame, profile, config_path, out_dir;
  po::options_description flags(
      "Usage: binpick-detect RECORDING [--frame NAME | --all] [--profile paper|fast] [--config FILE] --out DIR\n"
      "Detects boxes in recorded frames; writes DIR/<frame>.json (binpick-detections/1) and DIR/<frame>.png");
  flags.add_options()("help,h", "this text")("frame", po::value(&frame), "one frame folder name (default: the first)")(
      "all", "every frame of the recording")("profile", po::value(&profile),
                                             "paper or fast (default: perception.profile of --config, else fast)")(
      "config", po::value(&config_path), "binpickd YAML configuration (perception.*, robot.reference_yaw_deg)")(
      "out", po::value(&out_dir), "output directory (created)")(
      "explain", "also print every face found, before the pick filters, and why each is offered or not");
  po::options_description hidden;
  hidden.add_options()("recording", po::value(&recording_path));
  po::variables_map vm;
  if (const auto status = tools::parse_command_line(argc, argv, "binpick-detect", flags, hidden, "recording", 1, vm)) {
    return *status;
  }
  if (recording_path.empty() || out_dir.empty()) {
    std::cerr << "binpick-detect: RECORDING and --out DIR are required\n\n" << flags << '\n';
    return 2;
  }
  if (vm.count("all") && !frame.empty()) {
    std::cerr << "binpick-detect: --frame and --all exclude each other\n";
    return 2;
  }
  try {
    const config::Config configuration = tools::tool_configuration(config_path, profile);
    const recording::RecordingReader reader(recording_path);
    std::vector<std::string> frames;
    if (vm.count("all")) {
      frames = reader.frame_names();
    } else if (!frame.empty()) {
      frames = {frame};
    } else if (!reader.frame_names().empty()) {
      frames = {reader.frame_names().front()};
    }
    if (frames.empty()) throw std::runtime_error(recording_path + ": the recording has no frames");
    const CellCalibration& calibration = reader.info().calibration;
    const vision::Pipeline pipeline(configuration.perception, calibration);
    const double yaw = deg_to_rad(configuration.robot.reference_yaw_deg);
    std::filesystem::create_directories(out_dir);
    const bool interactive = isatty(STDERR_FILENO) != 0;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const recording::RecordedFrame recorded = reader.read_frame(frames[k]);
      vision::PipelineTrace trace;
      const vision::DetectionResult result = pipeline.detect(recorded.frames, &trace);
      if (vm.count("explain")) print_faces(std::cout, frames[k], trace);
      const std::filesystem::path base = std::filesystem::path(out_dir) / frames[k];
      std::ofstream(base.string() + ".json") << vision::to_detection_json(frames[k], result, yaw);
      cv::imwrite(base.string() + ".png", overlay(recorded.frames.rgb.bgr, result, calibration, yaw));
      if (interactive) {
        std::cerr << "\rbinpick-detect: " << (k + 1) << "/" << frames.size() << " frame " << frames[k] << ": "
                  << result.candidates.size() << " picks, " << static_cast<int>(result.total_ms()) << " ms   "
                  << std::flush;
      }
      if (!result.ok()) std::cerr << "\nbinpick-detect: frame " << frames[k] << ": " << result.termination << '\n';
    }
    if (interactive) std::cerr << '\n';
  } catch (const std::exception& error) {
    std::cerr << "binpick-detect: " << error.what() << '\n';
    return 1;
  }
  return 0;
}
