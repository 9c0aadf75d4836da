// binpick-sim: writes recordings of the virtual cell (recording-format.md)
// with ground truth; --sequence writes the frames of a bin being emptied by
// perfect picks, judged like the real ones.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

#include <boost/program_options.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <unistd.h>

#include "binpick/config/config.hpp"
#include "binpick/recording/recording.hpp"
#include "binpick/sim/world.hpp"
#include "binpick/sim/world_file.hpp"

namespace po = boost::program_options;
using namespace binpick;

namespace {

struct Progress {
  bool interactive = isatty(STDERR_FILENO) != 0;
  void show(int done, int total, const std::string& what) const {
    if (!interactive) return;
    std::fprintf(stderr, "\r  frame %d/%d  %s        ", done, total, what.c_str());
    std::fflush(stderr);
  }
  void finish() const {
    if (interactive) std::fprintf(stderr, "\n");
  }
};

// The box a perfect pipeline would take first: the highest pickable top face;
// when every free box is partly hidden (overhangs), the free box seen best.
int next_pick(const recording::FrameTruth& truth) {
  int best = -1;
  double best_z = -1e9;
  int fallback = -1;
  double fallback_visible = -1.0;
  for (const recording::TruthBox& box : truth.boxes) {
    const bool free = std::none_of(truth.boxes.begin(), truth.boxes.end(), [&](const recording::TruthBox& other) {
      return std::find(other.rests_on.begin(), other.rests_on.end(), box.id) != other.rests_on.end();
    });
    if (free && box.visible_top_fraction > fallback_visible) {
      fallback_visible = box.visible_top_fraction;
      fallback = box.id;
    }
    if (!recording::is_pickable(box, truth)) continue;
    const double z = recording::top_face(box).T_base_face.translation().z();
    if (z > best_z) {
      best_z = z;
      best = box.id;
    }
  }
  return best >= 0 ? best : fallback;
}

// The first frame side by side: colour image and false-colour depth (black: no measurement).
cv::Mat preview(const FrameSet& frames) {
  cv::Mat rgb;
  cv::resize(frames.rgb.bgr, rgb, cv::Size(640, 480), 0, 0, cv::INTER_AREA);
  const cv::Mat& depth = frames.depth.depth;
  cv::Mat valid = depth > 0;
  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(depth, &lo, &hi, nullptr, nullptr, valid);
  cv::Mat scaled;
  depth.convertTo(scaled, CV_8U, 255.0 / std::max(1.0, hi - lo), -lo * 255.0 / std::max(1.0, hi - lo));
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), ~valid);
  cv::resize(colour, colour, cv::Size(625, 480), 0, 0, cv::INTER_NEAREST);
  cv::Mat out;
  cv::hconcat(rgb, colour, out);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  po::options_description options(
      "binpick-sim: recordings of the virtual cell with ground truth (recording-format.md)\n\nOptions");
  // clang-format off
  options.add_options()
    ("help,h", "print this help and exit")
    ("config,c", po::value<std::string>(), "configuration file; its sim section is the starting point")
    ("scene", po::value<std::string>(), "single, adjacent, stacked, tilted, cluttered or plate (sim.scene.arrangement)")
    ("boxes", po::value<int>(), "number of boxes (sim.scene.boxes)")
    ("seed", po::value<int>(), "seed of scene and noise (sim.scene.seed)")
    ("frames", po::value<int>()->default_value(0), "frames to write (default 1); with --sequence the most frames (default: until the bin is empty)")
    ("depth-frames", po::value<int>()->default_value(1), "ToF frames averaged into each frame's depth, as a capture with sensors.pairing.depth_frames takes it (1..16)")
    ("out,o", po::value<std::string>(), "recording folder to create")
    ("surface", po::value<std::string>(), "none, minimal, high, glossy or mixed (sim.scene.surface)")
    ("no-barcodes", "print no barcodes")
    ("barcode-module-mm", po::value<double>(), "narrow bar width of printed barcodes")
    ("tof-noise", po::value<double>(), "ToF depth noise at 1 m, % of distance (sim.tof.noise_percent_at_1m)")
    ("no-tof-noise", "an ideal ToF sensor: no noise, no dropouts, no multipath (flying pixels remain)")
    ("multipath-mm", po::value<double>(), "multipath bias at the walls (sim.tof.multipath_mm)")
    ("rgb-noise", po::value<double>(), "colour read noise, 8-bit counts (sim.rgb.read_noise)")
    ("bayer", "deliver the colour image through a Bayer mosaic")
    ("no-distortion", "undistorted lenses on both sensors")
    ("charuco", "lay a ChArUco calibration board on the bin floor")
    ("plate-orientation", po::value<int>(), "verification plate orientation 0..8")
    ("calibration-error-mm", po::value<double>(), "hand-eye translation error to inject")
    ("calibration-error-deg", po::value<double>(), "hand-eye rotation error to inject")
    ("sequence", "empty the bin: after each frame the highest free box is picked and the rest settles")
    ("preview", po::value<std::string>(), "also write a PNG of the first frame: colour and false-colour depth")
    ("barcode-views", "with --sequence: also write barcode_view.png (the scanner's image of the picked box)")
    ("world", po::value<std::string>(), "render the bin saved in this file (cell.virtual_world_file: the bin as binpickd --sim left it) instead of a new scene");
  // clang-format on
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, options), vm);
    po::notify(vm);
  } catch (const po::error& error) {
    std::cerr << "binpick-sim: " << error.what() << " (see --help)\n";
    return 2;
  }
  if (vm.count("help")) {
    std::cout << options << "\n";
    return 0;
  }
  if (!vm.count("out")) {
    std::cerr << "binpick-sim: --out DIR is required (see --help)\n";
    return 2;
  }

  try {
    sim::SimOptions sim =
        vm.count("config") ? config::load_file(vm["config"].as<std::string>()).sim : sim::SimOptions{};
    if (vm.count("scene")) sim.scene.arrangement = vm["scene"].as<std::string>();
    if (vm.count("boxes")) sim.scene.boxes = vm["boxes"].as<int>();
    if (vm.count("seed")) sim.scene.seed = vm["seed"].as<int>();
    if (vm.count("surface")) sim.scene.surface = vm["surface"].as<std::string>();
    if (vm.count("no-barcodes")) sim.scene.barcodes = false;
    if (vm.count("barcode-module-mm")) sim.scene.barcode_module_mm = vm["barcode-module-mm"].as<double>();
    if (vm.count("charuco")) sim.scene.charuco = true;
    if (vm.count("plate-orientation")) sim.scene.plate_orientation = vm["plate-orientation"].as<int>();
    if (vm.count("tof-noise")) sim.tof.noise_percent_at_1m = vm["tof-noise"].as<double>();
    if (vm.count("no-tof-noise")) {
      sim.tof.noise_percent_at_1m = 0.0;
      sim.tof.noise_floor_mm = 0.0;
      sim.tof.random_dropout = 0.0;
      sim.tof.glossy_dropout = 0.0;
      sim.tof.multipath_mm = 0.0;
    }
    if (vm.count("multipath-mm")) sim.tof.multipath_mm = vm["multipath-mm"].as<double>();
    if (vm.count("rgb-noise")) sim.rgb.read_noise = vm["rgb-noise"].as<double>();
    if (vm.count("bayer")) sim.rgb.bayer = true;
    if (vm.count("no-distortion")) {
      sim.rig.rgb_dist = {0, 0, 0, 0, 0};
      sim.rig.tof_dist = {0, 0, 0, 0, 0};
    }
    if (vm.count("calibration-error-mm"))
      sim.calibration_error.translation_mm = vm["calibration-error-mm"].as<double>();
    if (vm.count("calibration-error-deg"))
      sim.calibration_error.rotation_deg = vm["calibration-error-deg"].as<double>();
    schema::validate(sim, "sim");

    const bool sequence = vm.count("sequence") > 0;
    int frames = vm["frames"].as<int>();
    if (frames < 0) throw std::invalid_argument("--frames must not be negative");
    if (!sequence && frames == 0) frames = 1;
    const int depth_frames = vm["depth-frames"].as<int>();
    if (depth_frames < 1 || depth_frames > 16) throw std::invalid_argument("--depth-frames must be 1 to 16");

    sim::World world =
        vm.count("world") ? sim::World(sim, sim::load_world_boxes(vm["world"].as<std::string>())) : sim::World(sim);
    recording::RecordingInfo info;
    info.source = "sim";
    info.calibration = world.calibration();
    recording::RecordingWriter writer(vm["out"].as<std::string>(), info);
    const Progress progress;
    const auto start = std::chrono::system_clock::now();
    int written = 0;
    int picks = 0;
    for (int frame = 0; sequence ? (frames == 0 || frame < frames) : frame < frames; ++frame) {
      const auto stamp =
          static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                         (start + std::chrono::milliseconds(1500 * frame)).time_since_epoch())
                                         .count());
      recording::RecordedFrame record;
      record.frames = world.render(frame, stamp, depth_frames);
      record.truth = world.truth();
      record.notes["scene"] = sim.scene.arrangement;
      record.notes["seed"] = std::to_string(sim.scene.seed);
      int picked = -1;
      if (sequence) {
        picked = next_pick(*record.truth);
        if (picked >= 0) record.notes["next_pick"] = std::to_string(picked);
      }
      if (frame == 0 && vm.count("preview")) cv::imwrite(vm["preview"].as<std::string>(), preview(record.frames));
      const std::string name = writer.write_frame(record);
      ++written;
      progress.show(written, sequence && frames == 0 ? world.item_count() + written : frames,
                    sequence ? std::to_string(world.item_count()) + " boxes left" : "");
      if (!sequence) continue;
      if (picked < 0) break;  // empty, or nothing free to pick
      if (vm.count("barcode-views")) {
        const cv::Mat view = world.render_barcode_view(picked, frame);
        if (!view.empty()) {
          cv::imwrite((writer.directory() / "frames" / name / "barcode_view.png").string(), view);
        }
      }
      const sim::PickDecision decision = world.pick(world.ideal_pick(picked));
      if (!decision.success()) {
        std::cerr << "\nbinpick-sim: the judge refused a perfect pick: " << decision.reason << "\n";
        break;
      }
      ++picks;
      if (world.item_count() == 0) {
        // The empty bin is the last frame.
        recording::RecordedFrame empty;
        empty.frames = world.render(frame + 1, stamp + 1'500'000'000ULL, depth_frames);
        empty.truth = world.truth();
        empty.notes["scene"] = sim.scene.arrangement;
        writer.write_frame(empty);
        ++written;
        break;
      }
    }
    progress.finish();
    std::cout << "binpick-sim: wrote " << written << " frame(s)"
              << (sequence ? ", " + std::to_string(picks) + " pick(s)" : "") << " to " << writer.directory().string()
              << "\n";
    return 0;
  } catch (const schema::ConfigError& error) {
    std::cerr << "binpick-sim: " << error.what() << "\n";
    return 2;
  } catch (const std::exception& error) {
    std::cerr << "binpick-sim: " << error.what() << "\n";
    return 1;
  }
}
