// binpick-evaluate: detections against the recordings' truth.yaml: recall and
// precision of the pickable top faces, rank 0 free, centre / normal / long-axis
// errors, overall and per surface type, pooled over every recording given (an
// evaluation set is many simulated recordings, one per seed). Judges
// DIR/<frame>.json written by binpick-detect, or runs the pipeline itself;
// --per-frame lists every detection with the truth box it matched and every
// pickable box missed, to find the frames worth a look.

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "tool_support.hpp"
#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "binpick/config/config.hpp"
#include "binpick/recording/recording.hpp"
#include "binpick/vision/evaluation.hpp"
#include "binpick/vision/pipeline.hpp"

namespace po = boost::program_options;
using namespace binpick;

namespace {

nlohmann::ordered_json stats_json(const vision::ErrorStats& s) {
  return {{"count", s.count},
          {"centre_mean_mm", s.centre_mean_mm},
          {"centre_max_mm", s.centre_max_mm},
          {"normal_mean_deg", s.normal_mean_deg},
          {"normal_max_deg", s.normal_max_deg},
          {"axis_mean_deg", s.axis_mean_deg},
          {"axis_max_deg", s.axis_max_deg}};
}

// Found / pickable, then the errors of the boxes found (mean / max).
std::string stats_line(const std::string& name, const vision::ErrorStats& s, int pickable) {
  char line[256];
  std::snprintf(line, sizeof line,
                "%-10s %4d / %4d  centre %6.2f / %6.2f mm  normal %5.2f / %5.2f deg  axis %5.2f / %5.2f deg",
                name.c_str(), s.count, pickable, s.centre_mean_mm, s.centre_max_mm, s.normal_mean_deg, s.normal_max_deg,
                s.axis_mean_deg, s.axis_max_deg);
  return line;
}

// One line for the frame, one per detection (matches are in rank order, one per candidate).
void print_frame(const std::string& name, const vision::FrameEvaluation& evaluation,
                 const std::vector<BoxCandidate>& candidates) {
  std::printf("frame %s  pickable %d  detections %d  found %d  false %d  rank-0 %s\n", name.c_str(),
              evaluation.pickable, evaluation.detections, evaluation.true_positives, evaluation.false_positives,
              evaluation.rank0_free ? "free" : "NOT FREE");
  for (std::size_t k = 0; k < evaluation.matches.size() && k < candidates.size(); ++k) {
    const vision::FaceMatch& match = evaluation.matches[k];
    const Eigen::Vector3d at_mm = 1000.0 * candidates[k].T_base_face.translation();
    // A match that is not a true positive is of the wrong size, a second detection of the box or a box
    // not pickable.
    const char* verdict = match.box_id < 0 ? "no box"
                          : !match.size_ok ? "wrong size"
                          : match.pickable ? "found"
                                           : "dup/unpickable";
    std::printf(
        "  rank %2d  box %3d %-14s centre %6.2f mm  normal %5.2f deg  axis %5.2f deg  at %.0f %.0f %.0f mm"
        "  face %.0f x %.0f mm\n",
        match.rank, match.box_id, verdict, match.centre_error_mm, match.normal_error_deg, match.axis_error_deg,
        at_mm.x(), at_mm.y(), at_mm.z(), 1000.0 * candidates[k].face_length_m, 1000.0 * candidates[k].face_width_m);
  }
  for (const int id : evaluation.missed) std::printf("  missed   box %3d\n", id);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> recording_paths;
  std::string detections_dir, profile, config_path, json_path;
  bool per_frame = false;
  po::options_description flags(
      "Usage: binpick-evaluate RECORDING... [--detections DIR | --profile paper|fast] [--config FILE] [--json OUT] "
      "[--per-frame]\n"
      "Compares detections with truth.yaml (pickable top faces, rank 0, pose errors per surface type), pooled\n"
      "over every RECORDING given");
  flags.add_options()("help,h", "this text")(
      "detections", po::value(&detections_dir),
      "judge DIR/<frame>.json from binpick-detect instead of running the pipeline (one RECORDING only)")(
      "profile", po::value(&profile), "paper or fast (default: perception.profile of --config, else fast)")(
      "config", po::value(&config_path), "binpickd YAML configuration")("json", po::value(&json_path),
                                                                        "also write the summary as JSON")(
      "per-frame", po::bool_switch(&per_frame),
      "print each frame's counts, each detection (rank, matched truth box, errors, position) and each "
      "pickable box missed");
  po::options_description hidden;
  hidden.add_options()("recording", po::value(&recording_paths));
  po::variables_map vm;
  if (const auto status =
          tools::parse_command_line(argc, argv, "binpick-evaluate", flags, hidden, "recording", -1, vm)) {
    return *status;
  }
  if (recording_paths.empty()) {
    std::cerr << "binpick-evaluate: no RECORDING given\n\n" << flags << '\n';
    return 2;
  }
  if (!detections_dir.empty() && recording_paths.size() > 1) {
    // DIR/<frame>.json names frames, not recordings: two recordings' frame_000000 would collide.
    std::cerr << "binpick-evaluate: --detections judges one RECORDING, " << recording_paths.size() << " given\n";
    return 2;
  }
  try {
    const config::Config configuration = tools::tool_configuration(config_path, profile);
    vision::EvaluationSummary summary;
    std::vector<double> totals;
    const bool interactive = isatty(STDERR_FILENO) != 0;
    for (std::size_t r = 0; r < recording_paths.size(); ++r) {
      const std::string& recording_path = recording_paths[r];
      const recording::RecordingReader reader(recording_path);
      std::unique_ptr<vision::Pipeline> pipeline;
      if (detections_dir.empty()) {
        pipeline = std::make_unique<vision::Pipeline>(configuration.perception, reader.info().calibration);
      }
      int judged = 0;
      const auto& names = reader.frame_names();
      // Frame names repeat across recordings: with several, --per-frame names the recording too.
      const std::string prefix = recording_paths.size() > 1 ? recording_path + ":" : "";
      for (std::size_t k = 0; k < names.size(); ++k) {
        const recording::RecordedFrame frame = reader.read_frame(names[k]);
        if (!frame.truth) continue;
        std::vector<BoxCandidate> candidates;
        if (pipeline) {
          const vision::DetectionResult result = pipeline->detect(frame.frames);
          totals.push_back(result.total_ms());
          candidates = result.candidates;
        } else {
          const std::filesystem::path file = std::filesystem::path(detections_dir) / (names[k] + ".json");
          std::ifstream in(file);
          if (!in) throw std::runtime_error(file.string() + ": cannot be read");
          std::stringstream text;
          text << in.rdbuf();
          candidates = vision::candidates_from_detection_json(text.str(), file.string());
        }
        const vision::FrameEvaluation evaluation = vision::evaluate_frame(candidates, *frame.truth);
        summary.add(evaluation);
        ++judged;
        if (per_frame) print_frame(prefix + names[k], evaluation, candidates);
        if (interactive) {
          std::cerr << "\rbinpick-evaluate: recording " << (r + 1) << "/" << recording_paths.size() << ", frame "
                    << (k + 1) << "/" << names.size() << std::flush;
        }
      }
      if (judged == 0) throw std::runtime_error(recording_path + ": no frame has a truth.yaml");
    }
    if (interactive) std::cerr << '\n';
    std::sort(totals.begin(), totals.end());
    const double median_ms = totals.empty() ? 0.0 : totals[totals.size() / 2];
    std::printf("frames %d  pickable %d  detections %d  recall %.4f  precision %.4f  rank-0 not free %d\n",
                summary.frames, summary.pickable, summary.detections, summary.recall(), summary.precision(),
                summary.rank0_failures);
    if (!totals.empty())
      std::printf("median detection time %.1f ms (%s profile)\n", median_ms, configuration.perception.profile.c_str());
    // Every surface with a pickable box, found or not, so a surface whose boxes were all missed shows.
    const auto found_on = [&summary](const std::string& surface) {
      const auto found = summary.by_surface.find(surface);
      return found == summary.by_surface.end() ? vision::ErrorStats{} : found->second;
    };
    std::printf("%s\n", stats_line("all", summary.overall, summary.pickable).c_str());
    for (const auto& [surface, pickable] : summary.pickable_by_surface) {
      std::printf("%s\n", stats_line(surface, found_on(surface), pickable).c_str());
    }
    if (!json_path.empty()) {
      nlohmann::ordered_json out;
      out["frames"] = summary.frames;
      out["pickable"] = summary.pickable;
      out["detections"] = summary.detections;
      out["recall"] = summary.recall();
      out["precision"] = summary.precision();
      out["rank0_failures"] = summary.rank0_failures;
      if (!totals.empty()) out["median_ms"] = median_ms;
      out["overall"] = stats_json(summary.overall);
      for (const auto& [surface, pickable] : summary.pickable_by_surface) {
        out["by_surface"][surface] = stats_json(found_on(surface));
        out["by_surface"][surface]["pickable"] = pickable;
      }
      std::ofstream(json_path) << out.dump(2) << '\n';
    }
  } catch (const std::exception& error) {
    std::cerr << "binpick-evaluate: " << error.what() << '\n';
    return 1;
  }
  return 0;
}
