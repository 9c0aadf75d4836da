// binpick-segment and binpick-evaluate-segments from the command line: the
// files they write and the errors they name.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "segmentation_scenes.hpp"
#include "tool_run.hpp"
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

namespace binpick::vision {
namespace {

namespace fs = std::filesystem;

using testing::run;
using testing::ToolRun;

class SegmentTools : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("binpick_segment_tools_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    const testing::CartonScene scene = testing::packed_cartons(3, 4, {110, 150}, 2.0, 0.0);
    image_ = dir_ / "pallet.png";
    cv::imwrite(image_.string(), scene.bgr);
    // LabelMe truth for the evaluation tool.
    nlohmann::json shapes = nlohmann::json::array();
    for (const auto& face : scene.faces) {
      nlohmann::json points = nlohmann::json::array();
      for (const cv::Point2f& p : face) points.push_back({p.x, p.y});
      shapes.push_back({{"label", "upper_face"}, {"points", points}, {"shape_type", "polygon"}});
    }
    std::ofstream(dir_ / "pallet.json") << nlohmann::json{{"imagePath", "pallet.png"},
                                                          {"imageWidth", scene.bgr.cols},
                                                          {"imageHeight", scene.bgr.rows},
                                                          {"shapes", shapes}};
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::string segment_tool() { return std::string(BINPICK_BIN_DIR) + "/binpick-segment"; }
  static std::string evaluate_tool() { return std::string(BINPICK_BIN_DIR) + "/binpick-evaluate-segments"; }

  fs::path dir_;
  fs::path image_;
};

TEST_F(SegmentTools, WritesSegmentsJsonAndOverlay) {
  const fs::path json = dir_ / "out.json";
  const fs::path png = dir_ / "out.png";
  for (const char* profile : {"fast", "paper"}) {
    const ToolRun r = run(segment_tool() + " " + image_.string() + " --profile " + profile + " --json " +
                          json.string() + " --png " + png.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::ifstream in(json);
    const nlohmann::json doc = nlohmann::json::parse(in);
    EXPECT_EQ(doc.at("format"), "binpick-segments/1");
    EXPECT_EQ(doc.at("image"), "pallet.png");
    if (std::string(profile) == "fast") {
      EXPECT_EQ(doc.at("segments").size(), 12u);
    }
    const cv::Mat overlay = cv::imread(png.string());
    EXPECT_EQ(overlay.cols, 1024);
  }
}

TEST_F(SegmentTools, MissingImageNamesThePath) {
  const ToolRun r =
      run(segment_tool() + " " + (dir_ / "no_such.png").string() + " --json " + (dir_ / "o.json").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find((dir_ / "no_such.png").string()), std::string::npos) << r.output;
}

TEST_F(SegmentTools, BadRoiNamesTheFlag) {
  for (const char* roi : {"1,2,3", "0,0,-5,10", "x,0,10,10", "0,0,5000,10"}) {
    const ToolRun r =
        run(segment_tool() + " " + image_.string() + " --roi " + roi + " --json " + (dir_ / "o.json").string());
    EXPECT_EQ(r.exit_code, 2) << roi << ": " << r.output;
    EXPECT_NE(r.output.find("--roi"), std::string::npos) << roi << ": " << r.output;
  }
}

TEST_F(SegmentTools, MissingJsonFlagAndUnknownProfileAreUsageErrors) {
  ToolRun r = run(segment_tool() + " " + image_.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--json"), std::string::npos) << r.output;
  r = run(segment_tool() + " " + image_.string() + " --profile quick --json " + (dir_ / "o.json").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--profile"), std::string::npos) << r.output;
}

TEST_F(SegmentTools, EvaluatorScoresAgainstLabelMe) {
  const fs::path scores = dir_ / "scores.json";
  const ToolRun r = run(evaluate_tool() + " " + image_.string() + " --json " + scores.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("recall 1.000 (12/12)"), std::string::npos) << r.output;
  std::ifstream in(scores);
  const nlohmann::json doc = nlohmann::json::parse(in);
  ASSERT_EQ(doc.size(), 1u);
  EXPECT_EQ(doc[0].at("format"), "binpick-segment-score/1");
  EXPECT_EQ(doc[0].at("matched"), 12);

  // Scoring a segments file instead of segmenting.
  const fs::path segments = dir_ / "paper.json";
  ASSERT_EQ(run(segment_tool() + " " + image_.string() + " --profile paper --json " + segments.string()).exit_code, 0);
  const ToolRun scored = run(evaluate_tool() + " " + image_.string() + " --segments " + segments.string());
  EXPECT_EQ(scored.exit_code, 0) << scored.output;
  EXPECT_NE(scored.output.find("recall"), std::string::npos);
}

TEST_F(SegmentTools, EvaluatorNamesAMissingTruthFile) {
  fs::remove(dir_ / "pallet.json");
  const ToolRun r = run(evaluate_tool() + " " + image_.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find((dir_ / "pallet.json").string()), std::string::npos) << r.output;
}

}  // namespace
}  // namespace binpick::vision
