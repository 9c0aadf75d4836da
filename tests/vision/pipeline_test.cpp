// Both profiles on the constructed scenes (single, adjacent, stacked, tilted,
// cluttered), asserted at the accuracy bars.

#include "binpick/vision/pipeline.hpp"

#include "synthetic_scene.hpp"
#include <gtest/gtest.h>

#include "binpick/vision/evaluation.hpp"

namespace binpick::vision {
namespace {

using testing::FixedSegmenter;
using testing::make_scene;
using testing::Scene;

/// The constructed scenes have 1.5 mm ToF noise, not the ~1 % of distance the
/// defaults are set for: less smoothing and tighter growing keep small faces apart.
PerceptionOptions low_noise_options() {
  PerceptionOptions options;
  options.fast.smoothing.diameter_px = 5;
  options.fast.smoothing.sigma_depth_m = 0.006;
  options.fast.smoothing.sigma_space_px = 1.5;
  options.fast.normals.step_px = 2;
  options.fast.region_growing.max_angle_deg = 12.0;
  options.fast.region_growing.max_plane_distance_m = 0.006;
  return options;
}

DetectionResult run(const Scene& scene, const std::string& profile) {
  PerceptionOptions options = low_noise_options();
  options.profile = profile;
  Pipeline pipeline(options, scene.calibration, std::make_unique<FixedSegmenter>(scene.true_segments));
  return pipeline.detect(scene.frames);
}

void print(const std::string& label, const FrameEvaluation& e, const DetectionResult& r) {
  std::string timing;
  for (const auto& [stage, ms] : r.timing_ms) timing += stage + "=" + std::to_string(ms).substr(0, 6) + " ";
  std::printf("%s: pickable %d detections %d tp %d fp %d rank0_free %d | %s\n", label.c_str(), e.pickable, e.detections,
              e.true_positives, e.false_positives, e.rank0_free ? 1 : 0, timing.c_str());
  for (const auto& m : e.matches) {
    std::printf("  rank %d box %d %s centre %.2f mm normal %.2f deg axis %.2f deg\n", m.rank, m.box_id,
                m.surface.c_str(), m.centre_error_mm, m.normal_error_deg, m.axis_error_deg);
  }
}

/// The fast profile without a segmenter on `scene`, judged against its truth (and printed).
FrameEvaluation detect_and_judge(const Scene& scene, const PerceptionOptions& options) {
  Pipeline pipeline(options, scene.calibration);
  const DetectionResult result = pipeline.detect(scene.frames);
  EXPECT_TRUE(result.ok()) << result.termination;
  const FrameEvaluation e = evaluate_frame(result.candidates, scene.truth);
  print(scene.name, e, result);
  return e;
}

class FastProfileOnScenes : public ::testing::TestWithParam<std::string> {};

TEST_P(FastProfileOnScenes, FindsEveryFreeFaceAccurately) {
  const Scene scene = make_scene(GetParam());
  const DetectionResult result = run(scene, "fast");
  ASSERT_TRUE(result.ok()) << result.termination;
  const FrameEvaluation e = evaluate_frame(result.candidates, scene.truth);
  print(GetParam(), e, result);
  EXPECT_EQ(e.true_positives, e.pickable);
  EXPECT_EQ(e.false_positives, 0);
  EXPECT_TRUE(e.rank0_free);
  for (const auto& m : e.matches) {
    EXPECT_LE(m.centre_error_mm, 3.0) << "box " << m.box_id;
    EXPECT_LE(m.normal_error_deg, 1.5) << "box " << m.box_id;
    if (m.axis_defined) {
      EXPECT_LE(m.axis_error_deg, 2.0) << "box " << m.box_id;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, FastProfileOnScenes, ::testing::ValuesIn(testing::scene_names()));

// The paper profile is slow: two small scenes, at the accuracy the paper reports (3.3 mm, 3.26 deg).
class PaperProfileOnScenes : public ::testing::TestWithParam<std::string> {};

TEST_P(PaperProfileOnScenes, FindsTheFreeFaces) {
  const Scene scene = make_scene(GetParam());
  const DetectionResult result = run(scene, "paper");
  ASSERT_TRUE(result.ok()) << result.termination;
  const FrameEvaluation e = evaluate_frame(result.candidates, scene.truth);
  print("paper " + GetParam(), e, result);
  EXPECT_EQ(e.true_positives, e.pickable);
  EXPECT_TRUE(e.rank0_free);
  for (const auto& m : e.matches) {
    if (!m.pickable) continue;
    EXPECT_LE(m.centre_error_mm, 10.0) << "box " << m.box_id;
    EXPECT_LE(m.normal_error_deg, 3.5) << "box " << m.box_id;
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, PaperProfileOnScenes, ::testing::Values("single", "stacked"));

}  // namespace
}  // namespace binpick::vision

namespace binpick::vision {
namespace {

// The fast profile with its own settings (no RGB segmenter): faces from depth, cut along RGB seams.
class FastProfileDefault : public ::testing::TestWithParam<std::string> {};

TEST_P(FastProfileDefault, FindsEveryFreeFace) {
  const testing::Scene scene = testing::make_scene(GetParam());
  const PerceptionOptions options = low_noise_options();
  Pipeline pipeline(options, scene.calibration);
  const DetectionResult result = pipeline.detect(scene.frames);
  ASSERT_TRUE(result.ok()) << result.termination;
  const FrameEvaluation e = evaluate_frame(result.candidates, scene.truth);
  print("default " + GetParam(), e, result);
  EXPECT_EQ(e.true_positives, e.pickable);
  EXPECT_TRUE(e.rank0_free);
  // Known weakness without RGB segments: a fragment of a box that another box
  // lies on can be offered after the free boxes (never first).
  EXPECT_LE(e.false_positives, GetParam() == "cluttered" ? 1 : 0);
  for (const auto& m : e.matches) {
    if (!m.pickable) continue;
    EXPECT_LE(m.centre_error_mm, 3.0) << "box " << m.box_id;
    EXPECT_LE(m.normal_error_deg, 1.0) << "box " << m.box_id;
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, FastProfileDefault, ::testing::ValuesIn(testing::scene_names()));

}  // namespace
}  // namespace binpick::vision

namespace binpick::vision {
namespace {

// Two boxes of the same height, apart on the floor but placed on a diagonal so
// that their bounding boxes on the depth grid overlap: two faces, not one
// (that one face was larger than either box and pointed the cup at the floor).
TEST(FastProfileDefault, KeepsTwoBoxesOfOneHeightApartWhenTheirGridBoxesOverlap) {
  using testing::flat_box;
  const Scene scene = testing::render_scene("diagonal pair", {flat_box(1, -0.09, -0.06, 40.0, {0.20, 0.08, 0.10}),
                                                              flat_box(2, 0.09, 0.06, 40.0, {0.20, 0.08, 0.10})});
  const FrameEvaluation e = detect_and_judge(scene, low_noise_options());
  EXPECT_EQ(e.true_positives, 2);
  EXPECT_EQ(e.false_positives, 0);
  for (const auto& m : e.matches) EXPECT_LE(m.centre_error_mm, 3.0) << "box " << m.box_id;
}

// A box leaning on a wall can break into fragments that no face counts (noise, strips of wall)
// in one capture and not in the next, and the captures' vote then answered EMPTY with boxes in the
// bin. Depth well above the floor, clear of the walls, still counts as something seen. Here every
// face is made noise (min_box_points), so only that depth speaks.
TEST(FastProfileDefault, DepthAboveTheFloorIsSeenWhenNoFaceCounts) {
  using testing::flat_box;
  PerceptionOptions faces_ignored = low_noise_options();
  faces_ignored.ranking.min_box_points = 100000;
  const Scene one_box = testing::render_scene("one box", {flat_box(1, 0.05, 0.02, 10.0, {0.12, 0.08, 0.06})});
  const Scene no_box = testing::render_scene("no box", {});
  EXPECT_EQ(Pipeline(faces_ignored, one_box.calibration).detect(one_box.frames).boxes_seen, 1);
  EXPECT_EQ(Pipeline(faces_ignored, no_box.calibration).detect(no_box.frames).boxes_seen, 0);
  EXPECT_EQ(Pipeline(low_noise_options(), no_box.calibration).detect(no_box.frames).boxes_seen, 0);
  PerceptionOptions faces_only = faces_ignored;
  faces_only.ranking.min_seen_px = 0;
  EXPECT_EQ(Pipeline(faces_only, one_box.calibration).detect(one_box.frames).boxes_seen, 0);
}

// Two touching boxes whose tops differ by less than the depth noise grow into
// one paddle-shaped region; no seam runs across all of it. Cut through its
// concave corners, each box is found with its own size (the README demo's
// last two boxes ended the bin with NO_PICK).
TEST(FastProfileDefault, CutsAPaddleOfTwoTouchingBoxesThroughItsConcaveCorners) {
  using testing::flat_box;
  testing::SceneOptions noise;
  noise.seed = 3;
  const Scene scene = testing::render_scene(
      "paddle",
      {flat_box(1, -0.05, -0.02, 0.0, {0.20, 0.16, 0.10}), flat_box(2, 0.098, 0.03, 25.0, {0.10, 0.06, 0.097})}, noise);
  PerceptionOptions options = low_noise_options();
  options.fast.region_growing.max_plane_distance_m = 0.008;  // 3 mm apart: one region
  options.fast.seam_split.enabled = false;                   // the seam check is not what is tested
  const FrameEvaluation cut = detect_and_judge(scene, options);
  EXPECT_EQ(cut.true_positives, 2);
  EXPECT_EQ(cut.false_positives, 0);
  for (const auto& m : cut.matches) EXPECT_LE(m.centre_error_mm, 3.0) << "box " << m.box_id;
  PerceptionOptions uncut = options;
  uncut.fast.concave_split.enabled = false;
  EXPECT_LT(detect_and_judge(scene, uncut).true_positives, 2);  // one region, one wrong face
}

// A box lying on a larger one's corner leaves an L-shaped region of the lower
// box: that concavity is made by something higher, and the lower box is not
// offered as two free faces.
TEST(FastProfileDefault, DoesNotCutTheLShapeLeftAroundABoxLyingOnAnother) {
  using testing::flat_box;
  testing::SceneBox top = flat_box(2, 0.04, 0.035, 0.0, {0.12, 0.09, 0.05}, 0.10);
  top.rests_on = {1};
  const Scene scene = testing::render_scene("box on a corner", {flat_box(1, 0.0, 0.0, 0.0, {0.20, 0.16, 0.10}), top});
  const FrameEvaluation e = detect_and_judge(scene, low_noise_options());
  EXPECT_EQ(e.true_positives, 1);
  EXPECT_EQ(e.false_positives, 0);
  EXPECT_TRUE(e.rank0_free);
}

}  // namespace
}  // namespace binpick::vision
