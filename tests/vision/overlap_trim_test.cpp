// OverlapTrimmer on hand-made faces: a face that overlaps a smaller snapped face of its level at an
// end strip is cut back to that face's side; faces at another level or tilt, a smaller face whose
// outline did not come from the image, an overlap within edge noise, a fragment across part of the
// face's end and one in its middle are left alone.

#include "binpick/vision/overlap_trim.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace binpick::vision {
namespace {

/// A level face at (x, y, z) with its long side along base x (or base y when `turned`).
Face face_at(double x, double y, double z, double length, double width, bool rgb_outline, bool turned = false) {
  Face face;
  face.T_base_face = Transform::Identity();
  face.T_base_face.translation() = Eigen::Vector3d(x, y, z);
  if (turned) face.T_base_face.linear() = Eigen::AngleAxisd(M_PI / 2.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  face.length_m = length;
  face.width_m = width;
  face.rgb_outline = rgb_outline;
  return face;
}

// Fresh adjacent seed 915: box 7 (141 mm, x 0.4035-0.5445) found 184 mm long over box 8's end,
// box 8 (0.5475-0.6885) found whole.
std::vector<Face> strip_over_neighbour() {
  return {face_at(0.494, 0.007, 0.013, 0.184, 0.079, true), face_at(0.618, 0.007, 0.013, 0.141, 0.077, true)};
}

TEST(OverlapTrim, CutsTheLargerFaceBackToTheSmallerOnesSide) {
  std::vector<Face> faces = strip_over_neighbour();
  const std::vector<int> cut = OverlapTrimmer({}).trim(faces, {0, 1});
  ASSERT_EQ(cut, std::vector<int>{0});
  // Box 8's face starts at 0.618 - 0.0705 = 0.5475; the other end of face 0 stays at 0.402.
  EXPECT_NEAR(faces[0].length_m, 0.5475 - 0.402, 1e-9);
  EXPECT_NEAR(faces[0].T_base_face.translation().x(), (0.402 + 0.5475) / 2.0, 1e-9);
  EXPECT_NEAR(faces[0].T_base_face.translation().y(), 0.007, 1e-9);
  EXPECT_DOUBLE_EQ(faces[0].width_m, 0.079);
  EXPECT_DOUBLE_EQ(faces[1].length_m, 0.141);
}

TEST(OverlapTrim, CutsAcrossTheWidthAndTurnsTheLongSide) {
  // A 150 x 110 face; a neighbour 120 x 60 (y 0.030-0.090) runs 25 mm into its +y side, across
  // 120 of its 150 mm: 150 x 85 is left, centred 12.5 mm lower in y.
  std::vector<Face> faces{face_at(0.0, 0.0, 0.0, 0.150, 0.110, true), face_at(0.0, 0.060, 0.0, 0.120, 0.060, true)};
  ASSERT_EQ(OverlapTrimmer({}).trim(faces, {0, 1}), std::vector<int>{0});
  EXPECT_NEAR(faces[0].length_m, 0.150, 1e-9);
  EXPECT_NEAR(faces[0].width_m, 0.085, 1e-9);
  EXPECT_NEAR(faces[0].T_base_face.translation().y(), -0.0125, 1e-9);

  // A 110 x 100 face whose +x end a neighbour (x 0.040-0.110) takes 15 mm of: 95 mm are left along
  // x, less than the 100 across, so its long side turns to base y.
  std::vector<Face> squat{face_at(0.0, 0.0, 0.0, 0.110, 0.100, true),
                          face_at(0.075, 0.0, 0.0, 0.080, 0.070, true, true)};
  ASSERT_EQ(OverlapTrimmer({}).trim(squat, {0, 1}), std::vector<int>{0});
  EXPECT_NEAR(squat[0].length_m, 0.100, 1e-9);
  EXPECT_NEAR(squat[0].width_m, 0.095, 1e-9);
  EXPECT_NEAR(squat[0].T_base_face.translation().x(), -0.0075, 1e-9);
  EXPECT_NEAR(std::abs(squat[0].T_base_face.linear().col(0).dot(Eigen::Vector3d::UnitY())), 1.0, 1e-9);
  EXPECT_NEAR(squat[0].T_base_face.linear().col(2).z(), 1.0, 1e-9);
}

TEST(OverlapTrim, LeavesFacesThatAreNotOneLevelOrNotSnapped) {
  const auto untouched = [](std::vector<Face> faces, const OverlapTrimOptions& options = {}) {
    const double length = faces[0].length_m;
    const bool none = OverlapTrimmer(options).trim(faces, {0, 1}).empty();
    return none && faces[0].length_m == length;
  };
  // The neighbour 30 mm higher (a box lying over the end: a covered face, not a strip).
  std::vector<Face> higher = strip_over_neighbour();
  higher[1].T_base_face.translation().z() += 0.030;
  EXPECT_TRUE(untouched(higher));
  // The neighbour tilted 35 deg (a box's side seen as a strip, fresh adjacent seed 501).
  std::vector<Face> tilted = strip_over_neighbour();
  tilted[1].T_base_face.linear() = Eigen::AngleAxisd(35.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_TRUE(untouched(tilted));
  // The neighbour's outline from depth alone: its side is not the seam.
  std::vector<Face> unsnapped = strip_over_neighbour();
  unsnapped[1].rgb_outline = false;
  EXPECT_TRUE(untouched(unsnapped));
  // 5 mm of overlap: two touching rectangles' edge noise.
  std::vector<Face> touching = strip_over_neighbour();
  touching[1].T_base_face.translation().x() = 0.494 + 0.092 + 0.0705 - 0.005;
  EXPECT_TRUE(untouched(touching));
  // A fragment across a third of the face's end (a label snapped as a face).
  std::vector<Face> fragment{face_at(0.0, 0.0, 0.0, 0.150, 0.110, true), face_at(0.0, 0.060, 0.0, 0.050, 0.060, true)};
  EXPECT_TRUE(untouched(fragment));
  // A smaller face in the middle of the larger one, not at its end.
  std::vector<Face> inside{face_at(0.0, 0.0, 0.0, 0.200, 0.100, false), face_at(0.0, 0.0, 0.0, 0.060, 0.060, true)};
  EXPECT_TRUE(untouched(inside));
  // Off.
  OverlapTrimOptions off;
  off.enabled = false;
  EXPECT_TRUE(untouched(strip_over_neighbour(), off));
}

}  // namespace
}  // namespace binpick::vision
