// binpick-detect, binpick-evaluate and binpick-multipath from the command line
// on simulator recordings: the files they write, what --per-frame lists (the
// boxes missed too), the errors they name.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tool_run.hpp"
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

namespace binpick::vision {
namespace {

namespace fs = std::filesystem;
using testing::run;
using testing::ToolRun;

std::string tool(const std::string& name) { return std::string(BINPICK_BIN_DIR) + "/" + name; }

class DetectionTools : public ::testing::Test {
 protected:
  // One recording of two frames of one box, made once for the suite.
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("binpick_detection_tools_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    const ToolRun sim =
        run(tool("binpick-sim") + " --scene single --seed 5 --frames 2 --out " + (root_ / "rec").string());
    ASSERT_EQ(sim.exit_code, 0) << sim.output;
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  static fs::path root_;
};
fs::path DetectionTools::root_;

TEST_F(DetectionTools, DetectWritesJsonAndOverlayPerFrameThatEvaluateJudges) {
  const fs::path out = root_ / "detections";
  const ToolRun detect = run(tool("binpick-detect") + " " + (root_ / "rec").string() + " --all --out " + out.string());
  ASSERT_EQ(detect.exit_code, 0) << detect.output;
  for (const std::string frame : {"000000", "000001"}) {
    std::ifstream in(out / (frame + ".json"));
    ASSERT_TRUE(in) << frame;
    const auto j = nlohmann::json::parse(in);
    EXPECT_EQ(j["format"], "binpick-detections/1");
    EXPECT_GE(j["detections"].size(), 1u) << frame;
    const cv::Mat overlay = cv::imread((out / (frame + ".png")).string());
    EXPECT_FALSE(overlay.empty()) << frame;
  }
  const fs::path summary = root_ / "summary.json";
  const ToolRun evaluate = run(tool("binpick-evaluate") + " " + (root_ / "rec").string() + " --detections " +
                               out.string() + " --per-frame --json " + summary.string());
  ASSERT_EQ(evaluate.exit_code, 0) << evaluate.output;
  // The single box is found in both frames, as rank 0, within a few millimetres.
  EXPECT_NE(evaluate.output.find("frame 000000  pickable 1  detections "), std::string::npos) << evaluate.output;
  EXPECT_NE(evaluate.output.find("frame 000001  pickable 1  detections "), std::string::npos) << evaluate.output;
  EXPECT_NE(evaluate.output.find("rank  0  box   1 found"), std::string::npos) << evaluate.output;
  EXPECT_EQ(evaluate.output.find("NOT FREE"), std::string::npos) << evaluate.output;
  std::ifstream in(summary);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["frames"], 2);
  EXPECT_EQ(j["pickable"], 2);
  EXPECT_DOUBLE_EQ(j["recall"].get<double>(), 1.0);
  EXPECT_LT(j["overall"]["centre_mean_mm"].get<double>(), 5.0);
  EXPECT_EQ(evaluate.output.find("missed"), std::string::npos) << evaluate.output;
  // With the detections taken out, --per-frame names the box each frame missed.
  const fs::path none = root_ / "no-detections";
  fs::create_directories(none);
  for (const std::string frame : {"000000", "000001"}) {
    std::ifstream detected(out / (frame + ".json"));
    auto emptied = nlohmann::json::parse(detected);
    emptied["detections"] = nlohmann::json::array();
    std::ofstream(none / (frame + ".json")) << emptied.dump();
  }
  const ToolRun blind = run(tool("binpick-evaluate") + " " + (root_ / "rec").string() + " --detections " +
                            none.string() + " --per-frame");
  ASSERT_EQ(blind.exit_code, 0) << blind.output;
  EXPECT_NE(blind.output.find("frame 000000  pickable 1  detections 0  found 0  false 0  rank-0 NOT FREE\n"
                              "  missed   box   1\n"),
            std::string::npos)
      << blind.output;
}

TEST_F(DetectionTools, EvaluatePoolsSeveralRecordingsAndNamesEachFrameWithItsRecording) {
  const fs::path second = root_ / "rec2";
  const ToolRun sim = run(tool("binpick-sim") + " --scene single --seed 6 --frames 1 --out " + second.string());
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const fs::path summary = root_ / "pooled.json";
  const ToolRun pooled = run(tool("binpick-evaluate") + " " + (root_ / "rec").string() + " " + second.string() +
                             " --per-frame --json " + summary.string());
  ASSERT_EQ(pooled.exit_code, 0) << pooled.output;
  // Three frames of one box each, two recordings: every frame line says which recording it is.
  EXPECT_NE(pooled.output.find("frame " + (root_ / "rec").string() + ":000001  pickable 1"), std::string::npos)
      << pooled.output;
  EXPECT_NE(pooled.output.find("frame " + second.string() + ":000000  pickable 1"), std::string::npos) << pooled.output;
  std::ifstream in(summary);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["frames"], 3);
  EXPECT_EQ(j["pickable"], 3);
  // Detections are files named by frame: two recordings would collide in one folder.
  const ToolRun judged = run(tool("binpick-evaluate") + " " + (root_ / "rec").string() + " " + second.string() +
                             " --detections " + (root_ / "detections").string());
  EXPECT_EQ(judged.exit_code, 2);
  EXPECT_NE(judged.output.find("--detections judges one RECORDING, 2 given"), std::string::npos) << judged.output;
}

/// binpick-evaluate's JSON summary of one simulated adjacent bin (ten cartons of one height pressed
/// together, one frame), detected with the defaults and `config` (a YAML of perception options) over them.
nlohmann::json judge_pressed_bin(const fs::path& root, int seed, const std::string& config) {
  const fs::path rec = root / ("adjacent-" + std::to_string(seed));
  if (!fs::exists(rec)) {
    const ToolRun sim = run(tool("binpick-sim") + " --scene adjacent --frames 1 --seed " + std::to_string(seed) +
                            " --out " + rec.string());
    EXPECT_EQ(sim.exit_code, 0) << sim.output;
  }
  const fs::path options = root / "options.yaml";
  std::ofstream(options) << config;
  const fs::path summary = root / "pressed.json";
  const ToolRun judged = run(tool("binpick-evaluate") + " " + rec.string() + " --config " + options.string() +
                             " --json " + summary.string());
  EXPECT_EQ(judged.exit_code, 0) << judged.output;
  std::ifstream in(summary);
  return nlohmann::json::parse(in);
}

TEST_F(DetectionTools, ASeamBesideBlackPrintIsNotJoinedAgainAsPrint) {
  // Fresh12 adjacent seed 1610: printed cartons of one height. Between two of them, black print on
  // one runs up to the seam over most of its length, and the cut there was read again as print (its
  // darkness measured on the lines' median grey, which the black lines set) and joined: 6 of the 10
  // found. Read over each line's own darker side, it is kept, and a print cut elsewhere is joined.
  const nlohmann::json pressed = judge_pressed_bin(root_, 1610, "perception: {}\n");
  EXPECT_GE(pressed["overall"]["count"].get<int>(), 8);
  EXPECT_LE(pressed["detections"].get<int>() - pressed["overall"]["count"].get<int>(), 1);
}

TEST_F(DetectionTools, TheBinWallsFootIsNotTakenForTheEndOfABoxBesideIt) {
  // Fresh adjacent seed 1008: low cartons 11-22 mm from the bin walls. The walls' foot, floor against
  // dark wall, lay on their ends' side search and pulled those ends out by 9-15 mm.
  const nlohmann::json across =
      judge_pressed_bin(root_, 1008, "perception: {fast: {edge_fit: {wall_foot_band_m: 0}}}\n");
  EXPECT_GT(across["overall"]["centre_max_mm"].get<double>(), 6.0);
  const nlohmann::json kept_off = judge_pressed_bin(root_, 1008, "perception: {}\n");
  EXPECT_EQ(kept_off["overall"]["count"], across["overall"]["count"]);
  EXPECT_LT(kept_off["overall"]["centre_max_mm"].get<double>(), 3.0);
  EXPECT_LT(kept_off["overall"]["centre_mean_mm"].get<double>(), 1.5);
  // Fresh adjacent seed 1401: a carton turned 1.7 deg against the wall 20 mm away, so the foot's
  // distance changes by 4 mm along its side; read line by line, the foot is still kept off.
  const nlohmann::json turned_across =
      judge_pressed_bin(root_, 1401, "perception: {fast: {edge_fit: {wall_foot_band_m: 0}}}\n");
  EXPECT_GT(turned_across["overall"]["centre_max_mm"].get<double>(), 6.0);
  const nlohmann::json turned = judge_pressed_bin(root_, 1401, "perception: {}\n");
  EXPECT_EQ(turned["overall"]["count"], turned_across["overall"]["count"]);
  EXPECT_LT(turned["overall"]["centre_max_mm"].get<double>(), 3.0);
}

TEST_F(DetectionTools, PressedCartonsGrownIntoOneRegionAreCutAlongTheSeamsBetweenThem) {
  // Regressions from the fresh adjacent sets (bench/perception_sets.sh). Seed 506: glossy cartons whose
  // region is not a rectangle; the cut through its corner along its rectangle, where the colour image
  // shows the seam, parts them (concave_split.side_axis_deg).
  const std::string defaults = "perception: {}\n";
  const nlohmann::json cut = judge_pressed_bin(root_, 506, defaults);
  EXPECT_EQ(cut["overall"]["count"], 10);
  EXPECT_EQ(cut["rank0_failures"], 0);
  // Cut through the corner along the sides read there, a slanted line, three faces a third too long
  // run over their neighbours' ends or the floor (and rank 0 is one of them). Cut back to the
  // neighbours' snapped sides (overlap_trim) and moved in off the floor (edge_fit.sunken_end_bands),
  // three more are found and rank 0 is a free box again.
  const nlohmann::json shape_only =
      judge_pressed_bin(root_, 506,
                        "perception: {fast: {concave_split: {side_axis_deg: 0}, "
                        "overlap_trim: {enabled: false}, edge_fit: {sunken_end_bands: 0}}}\n");
  EXPECT_LT(shape_only["overall"]["count"].get<int>(), 6);
  EXPECT_EQ(shape_only["rank0_failures"], 1);
  const nlohmann::json repaired =
      judge_pressed_bin(root_, 506, "perception: {fast: {concave_split: {side_axis_deg: 0}}}\n");
  EXPECT_GE(repaired["overall"]["count"].get<int>(), shape_only["overall"]["count"].get<int>() + 3);
  EXPECT_EQ(repaired["rank0_failures"], 0);
  // Seed 813: printed cartons, whose seams have the print of both boxes beside them
  // (seam_split.full_span_changes).
  EXPECT_EQ(judge_pressed_bin(root_, 813, defaults)["overall"]["count"], 10);
  const nlohmann::json print_refused =
      judge_pressed_bin(root_, 813, "perception: {fast: {seam_split: {full_span_changes: 8}}}\n");
  EXPECT_LT(print_refused["overall"]["count"].get<int>(), 5);
}

TEST_F(DetectionTools, ErrorsNameTheFileAndTheFlag) {
  const ToolRun missing =
      run(tool("binpick-detect") + " " + (root_ / "nowhere").string() + " --out " + (root_ / "x").string());
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find((root_ / "nowhere").string()), std::string::npos) << missing.output;
  const ToolRun both = run(tool("binpick-detect") + " " + (root_ / "rec").string() + " --all --frame 000000 --out " +
                           (root_ / "x").string());
  EXPECT_NE(both.exit_code, 0);
  EXPECT_NE(both.output.find("--frame and --all"), std::string::npos) << both.output;
  // Judging a folder without the detections names the file it could not read.
  fs::create_directories(root_ / "empty");
  const ToolRun judge =
      run(tool("binpick-evaluate") + " " + (root_ / "rec").string() + " --detections " + (root_ / "empty").string());
  EXPECT_EQ(judge.exit_code, 1);
  EXPECT_NE(judge.output.find((root_ / "empty" / "000000.json").string()), std::string::npos) << judge.output;
}

TEST_F(DetectionTools, MultipathMeasuresTheEmptyBinAndNamesAMissingRecording) {
  const fs::path world = root_ / "empty_world.json";
  std::ofstream(world) << R"({"format": "binpick-virtual-world/1", "boxes": []})";
  const ToolRun sim = run(tool("binpick-sim") + " --world " + world.string() + " --frames 2 --depth-frames 4 --out " +
                          (root_ / "empty_bin").string());
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const fs::path png = root_ / "multipath.png";
  const ToolRun fit = run(tool("binpick-multipath") + " " + (root_ / "empty_bin").string() + " --png " + png.string());
  ASSERT_EQ(fit.exit_code, 0) << fit.output;
  // The section to paste, with the simulated sensor's 4 mm at the walls.
  const std::size_t key = fit.output.find("wall_bias_mm: ");
  ASSERT_NE(key, std::string::npos) << fit.output;
  EXPECT_NEAR(std::stod(fit.output.substr(key + 14)), 4.0, 1.0) << fit.output;
  EXPECT_NE(fit.output.find("perception:\n  multipath:\n"), std::string::npos) << fit.output;
  EXPECT_FALSE(cv::imread(png.string()).empty());
  // One box leaves most of the floor: still measured, the box's readings left out as not floor.
  const ToolRun one_box = run(tool("binpick-multipath") + " " + (root_ / "rec").string());
  EXPECT_EQ(one_box.exit_code, 0) << one_box.output;
  const ToolRun missing = run(tool("binpick-multipath") + " " + (root_ / "nowhere").string());
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find((root_ / "nowhere").string()), std::string::npos) << missing.output;
}

}  // namespace
}  // namespace binpick::vision
