// Detections against truth: a detection finds a pickable face when its centre is the nearest within
// match_distance_m and its size is the face's; a second detection of a face, or one of the wrong
// size, is false.
#include "binpick/vision/evaluation.hpp"

#include <gtest/gtest.h>

namespace binpick::vision {
namespace {

recording::TruthBox box_at(int id, double x, double y) {
  recording::TruthBox box;
  box.id = id;
  box.size = Eigen::Vector3d(0.10, 0.08, 0.06);
  box.T_base_box.translation() = Eigen::Vector3d(x, y, 0.03);
  return box;
}

BoxCandidate detection(double x, double y, double length, double width) {
  BoxCandidate candidate;
  candidate.T_base_face.translation() = Eigen::Vector3d(x, y, 0.06);
  candidate.face_length_m = length;
  candidate.face_width_m = width;
  return candidate;
}

TEST(EvaluateFrame, AFaceOverThreeBoxesDoesNotFindTheMiddleOne) {
  // Three boxes side by side along x: one detection of the right size on the first, one over all three
  // centred on the middle one.
  recording::FrameTruth truth;
  truth.boxes = {box_at(1, -0.10, 0.0), box_at(2, 0.0, 0.0), box_at(3, 0.10, 0.0)};
  const FrameEvaluation e =
      evaluate_frame({detection(-0.101, 0.0, 0.098, 0.081), detection(0.0, 0.0, 0.30, 0.08)}, truth);
  EXPECT_EQ(e.pickable, 3);
  EXPECT_EQ(e.true_positives, 1);
  EXPECT_EQ(e.false_positives, 1);
  ASSERT_EQ(e.matches.size(), 2U);
  EXPECT_TRUE(e.matches[0].size_ok);
  EXPECT_EQ(e.matches[1].box_id, 2);  // the nearest centre, but twice its length
  EXPECT_FALSE(e.matches[1].size_ok);
  EXPECT_NEAR(e.matches[1].size_error, 2.0, 1e-9);
  EXPECT_EQ(e.missed, (std::vector<int>{2, 3}));
  EvaluationOptions centre_only;
  centre_only.max_size_error = 10.0;
  EXPECT_EQ(evaluate_frame({detection(0.0, 0.0, 0.30, 0.08)}, truth, centre_only).true_positives, 1);
}

TEST(EvaluateFrame, ASecondDetectionOfAFaceIsFalse) {
  recording::FrameTruth truth;
  truth.boxes = {box_at(1, 0.0, 0.0)};
  const FrameEvaluation e =
      evaluate_frame({detection(0.001, 0.0, 0.10, 0.08), detection(-0.002, 0.001, 0.099, 0.079)}, truth);
  EXPECT_EQ(e.true_positives, 1);
  EXPECT_EQ(e.false_positives, 1);
  EXPECT_TRUE(e.rank0_free);
  EXPECT_TRUE(e.missed.empty());
}

TEST(EvaluationSummary, CountsPickableBoxesPerSurfaceFoundOrNot) {
  // Per surface type, found / pickable: a glossy box missed in both frames still shows as 0 of 2.
  recording::FrameTruth truth;
  truth.boxes = {box_at(1, -0.10, 0.0), box_at(2, 0.10, 0.0)};
  truth.boxes[0].surface = "none";
  truth.boxes[1].surface = "glossy";
  EvaluationSummary summary;
  for (int frame = 0; frame < 2; ++frame) summary.add(evaluate_frame({detection(-0.10, 0.0, 0.10, 0.08)}, truth));
  EXPECT_EQ(summary.pickable_by_surface, (std::map<std::string, int>{{"glossy", 2}, {"none", 2}}));
  EXPECT_EQ(summary.by_surface["none"].count, 2);
  EXPECT_EQ(summary.by_surface.count("glossy"), 0U);
}

}  // namespace
}  // namespace binpick::vision
