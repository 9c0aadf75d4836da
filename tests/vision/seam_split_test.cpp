// SeamSplitter: one depth face over two boxes of the same height is cut along
// the dark seam between them, also when the face's axes (from a coarse depth
// outline) cross the seam a few degrees obliquely or dark print hides part of
// it, and not along the bars of a barcode printed across one box; a line of
// another hue as bright as the boxes is a seam too, a band's edge or a white print line is not.
#include <cmath>

#include "synthetic_scene.hpp"
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "binpick/vision/organized.hpp"

namespace binpick::vision {
namespace {

using testing::flat_box;
using testing::render_scene;
using testing::Scene;

/// Two 150 x 120 x 100 mm boxes touching along their short sides (1 mm gap), the pair turned by `yaw_deg`.
Scene touching_pair(double yaw_deg) {
  const double yaw = deg_to_rad(yaw_deg);
  const Eigen::Vector2d along(std::cos(yaw), std::sin(yaw));
  const double half_pitch = (0.150 + 0.001) / 2.0;
  return render_scene("touching pair",
                      {flat_box(1, -half_pitch * along.x(), -half_pitch * along.y(), yaw_deg, {0.150, 0.120, 0.100}),
                       flat_box(2, half_pitch * along.x(), half_pitch * along.y(), yaw_deg, {0.150, 0.120, 0.100})});
}

/// The face a depth outline gives for the pair: one rectangle over both, its axes `turn_deg` off the boxes'.
Face merged_face(const Scene& scene, double turn_deg) {
  const Transform& T = scene.boxes.front().T_base_box;
  Face face;
  face.T_base_face.linear() = T.linear() * Eigen::AngleAxisd(deg_to_rad(turn_deg), Eigen::Vector3d::UnitZ()).matrix();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& box : scene.boxes) centre += box.T_base_box.translation() / static_cast<double>(scene.boxes.size());
  face.T_base_face.translation() = centre + T.linear().col(2) * (scene.boxes.front().size.z() / 2.0);
  face.length_m = 0.301;
  face.width_m = 0.120;
  return face;
}

/// One 250 x 150 x 100 mm box turned 10 deg, and its top face as a depth outline gives it, turned `turn_deg`.
Scene one_box() { return render_scene("one box", {flat_box(1, 0.0, 0.0, 10.0, {0.250, 0.150, 0.100})}); }

Face whole_top(const Scene& scene, double turn_deg) {
  Face face = merged_face(scene, turn_deg);
  face.length_m = 0.250;
  face.width_m = 0.150;
  return face;
}

double distance_to_nearest_box_centre(const Face& part, const Scene& scene) {
  double best = 1e9;
  for (const auto& box : scene.boxes) {
    const Eigen::Vector3d top = box.T_base_box.translation() + Eigen::Vector3d(0.0, 0.0, box.size.z() / 2.0);
    best = std::min(best, (part.T_base_face.translation() - top).head<2>().norm());
  }
  return best;
}

/// The face was cut into `count` parts, each centred on a box's top within `tolerance` (m).
void expect_parts_on_boxes(const std::vector<Face>& parts, const Scene& scene, std::size_t count,
                           double tolerance = 0.003) {
  ASSERT_EQ(parts.size(), count);
  for (const Face& part : parts) EXPECT_LT(distance_to_nearest_box_centre(part, scene), tolerance);
}

TEST(SeamSplit, CutsAFaceOverTwoBoxesAtTheSeam) {
  const Scene scene = touching_pair(15.0);
  const std::vector<Face> parts =
      SeamSplitter({}, scene.calibration).split(merged_face(scene, 0.0), scene.frames.rgb.bgr);
  ASSERT_EQ(parts.size(), 2U);
  for (const Face& part : parts) {
    EXPECT_LT(distance_to_nearest_box_centre(part, scene), 0.003);
    EXPECT_NEAR(part.length_m, 0.150, 0.003);
    EXPECT_TRUE(part.rgb_outline);
  }
}

TEST(SeamSplit, EachPartIsCutAgainUpToMaxCuts) {
  // Four 70 x 120 x 100 mm boxes in a row (1 mm gaps), one depth face over them: three seams, and
  // each part of a cut is searched again.
  constexpr int kBoxes = 4;
  constexpr double kPitch = 0.071;
  const Eigen::Vector2d along(std::cos(deg_to_rad(15.0)), std::sin(deg_to_rad(15.0)));
  std::vector<testing::SceneBox> boxes;
  for (int i = 0; i < kBoxes; ++i) {
    const double at = (i - (kBoxes - 1) / 2.0) * kPitch;
    boxes.push_back(flat_box(i + 1, at * along.x(), at * along.y(), 15.0, {0.070, 0.120, 0.100}));
  }
  const Scene scene = render_scene("row of four", boxes);
  Face face = merged_face(scene, 0.0);
  face.length_m = kBoxes * kPitch - 0.001;
  const std::vector<Face> parts = SeamSplitter({}, scene.calibration).split(face, scene.frames.rgb.bgr);
  expect_parts_on_boxes(parts, scene, 4);
  SeamSplitOptions one_cut;
  one_cut.max_cuts = 1;
  EXPECT_EQ(SeamSplitter(one_cut, scene.calibration).split(face, scene.frames.rgb.bgr).size(), 2U);
}

TEST(SeamSplit, FindsASeamThatCrossesTheFaceAxesObliquely) {
  const Scene scene = touching_pair(15.0);
  const Face face = merged_face(scene, 2.5);
  SeamSplitOptions straight_only;
  straight_only.max_slope_deg = 0.0;
  straight_only.min_span_share = 0.8;
  // Square to the face's axes the seam drifts 4 mm across the face: too far to be seen on 80 % of the lines.
  EXPECT_EQ(SeamSplitter(straight_only, scene.calibration).split(face, scene.frames.rgb.bgr).size(), 1U);
  SeamSplitOptions oblique = straight_only;
  oblique.max_slope_deg = SeamSplitOptions{}.max_slope_deg;
  const std::vector<Face> parts = SeamSplitter(oblique, scene.calibration).split(face, scene.frames.rgb.bgr);
  expect_parts_on_boxes(parts, scene, 2, 0.004);
}

TEST(SeamSplit, LeavesASingleBoxWhole) {
  const Scene scene = one_box();
  const Face face = whole_top(scene, 1.0);
  EXPECT_EQ(SeamSplitter({}, scene.calibration).split(face, scene.frames.rgb.bgr).size(), 1U);
}

TEST(SeamSplit, ASeamOneImagePixelWideIsSeenBetweenTheSamples) {
  // Boxes pressed together leave a crack narrower than the 0.5 mm an image pixel spans at the bin: a
  // line one pixel wide, 40 grey levels dark, across the face 20 mm off its centre. Samples every
  // millimetre read it only where one falls within about half a pixel of it.
  Scene scene = one_box();
  const Face face = whole_top(scene, 0.0);
  const Transform T_rgb_base = rgb_from_base(scene.calibration);
  const Eigen::Vector3d x = face.T_base_face.linear().col(0);
  const Eigen::Vector3d y = face.T_base_face.linear().col(1);
  Eigen::Vector2d from, to;
  ASSERT_TRUE(project_to_rgb(scene.calibration.rgb, T_rgb_base,
                             face.T_base_face.translation() + x * 0.02 - y * (0.5 * face.width_m), from));
  ASSERT_TRUE(project_to_rgb(scene.calibration.rgb, T_rgb_base,
                             face.T_base_face.translation() + x * 0.02 + y * (0.5 * face.width_m), to));
  cv::Mat& image = scene.frames.rgb.bgr;
  cv::LineIterator crack(image,
                         cv::Point(static_cast<int>(std::lround(from.x())), static_cast<int>(std::lround(from.y()))),
                         cv::Point(static_cast<int>(std::lround(to.x())), static_cast<int>(std::lround(to.y()))), 8);
  for (int k = 0; k < crack.count; ++k, ++crack) {
    cv::Vec3b& pixel = image.at<cv::Vec3b>(crack.pos());
    for (int c = 0; c < 3; ++c) pixel[c] = cv::saturate_cast<std::uint8_t>(pixel[c] - 40);
  }
  const std::vector<Face> parts = SeamSplitter({}, scene.calibration).split(face, image);
  ASSERT_EQ(parts.size(), 2U);
  // 145 and 105 mm of the 250 mm side, each 150 mm wide.
  EXPECT_NEAR(std::min(parts[0].width_m, parts[1].width_m), 0.105, 0.002);
  EXPECT_NEAR(std::max(parts[0].width_m, parts[1].width_m), 0.145, 0.002);
}

}  // namespace
}  // namespace binpick::vision

namespace binpick::vision {
namespace {

/// Paints bars across the face (running along its y axis) at the x offsets (m) and widths given, dark
/// unless told, as a barcode across the box: polygons of the bars' corners projected into the colour
/// image. The bars reach from `across.first` to `across.second` of the face's width, both from its centre.
void paint_bars(Scene& scene, const Face& face, const std::vector<std::pair<double, double>>& bars,
                std::pair<double, double> across = {-0.45, 0.45}, const cv::Scalar& colour = {20, 20, 20}) {
  const Transform T_rgb_base = rgb_from_base(scene.calibration);
  const Eigen::Vector3d x = face.T_base_face.linear().col(0);
  const Eigen::Vector3d y = face.T_base_face.linear().col(1);
  const Eigen::Vector3d c = face.T_base_face.translation();
  for (const auto& [at, width] : bars) {
    std::vector<cv::Point> corners;
    for (const auto& [dx, dy] :
         {std::pair{0.0, across.first}, {1.0, across.first}, {1.0, across.second}, {0.0, across.second}}) {
      Eigen::Vector2d uv;
      ASSERT_TRUE(
          project_to_rgb(scene.calibration.rgb, T_rgb_base, c + x * (at + dx * width) + y * (dy * face.width_m), uv));
      corners.emplace_back(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
    }
    cv::fillConvexPoly(scene.frames.rgb.bgr, corners, colour);
  }
}

TEST(SeamSplit, ASeamUnderDarkPrintOverAThirdOfItsLengthIsStillCut) {
  // Print runs over the edge of one box into the next: a dark block 30 mm wide over the seam, across
  // 30 % of the face, hides it from 5 of the 15 sample lines.
  Scene scene = touching_pair(15.0);
  const Face face = merged_face(scene, 0.0);
  paint_bars(scene, face, {{-0.015, 0.030}}, {-0.45, -0.15});
  const std::vector<Face> parts = SeamSplitter({}, scene.calibration).split(face, scene.frames.rgb.bgr);
  expect_parts_on_boxes(parts, scene, 2);
  SeamSplitOptions whole_span;
  whole_span.min_span_share = 0.8;
  EXPECT_EQ(SeamSplitter(whole_span, scene.calibration).split(face, scene.frames.rgb.bgr).size(), 1U);
}

TEST(SeamSplit, ADarkBarAmongTheBarsOfABarcodeIsNoSeam) {
  Scene scene = one_box();
  Face face = whole_top(scene, 0.0);
  // One dark line of 1.5 mm across the box is cut as a seam would be ...
  Scene one_line = scene;
  one_line.frames.rgb.bgr = scene.frames.rgb.bgr.clone();
  paint_bars(one_line, face, {{0.010, 0.0015}});
  EXPECT_EQ(SeamSplitter({}, one_line.calibration).split(face, one_line.frames.rgb.bgr).size(), 2U);
  // ... but among the bars of a barcode (0.8 mm bars every 3.5 mm over 40 mm) it is a print pattern.
  std::vector<std::pair<double, double>> barcode{{0.010, 0.0015}};
  for (int bar = 0; bar < 12; ++bar) barcode.emplace_back(-0.0105 + 0.0035 * bar, 0.0008);
  paint_bars(scene, face, barcode);
  EXPECT_EQ(SeamSplitter({}, scene.calibration).split(face, scene.frames.rgb.bgr).size(), 1U);
  SeamSplitOptions no_pattern_check;
  no_pattern_check.max_pattern_changes = 1000;
  EXPECT_EQ(SeamSplitter(no_pattern_check, scene.calibration).split(face, scene.frames.rgb.bgr).size(), 2U);
}

/// The box's colour beside the lines the tests paint (x = 4 mm, y = 20 mm on the face: off the label at
/// its centre), with blue and red moved apart by `shift` (the grey level kept).
cv::Scalar other_hue_as_bright(const Scene& scene, const Face& face, double shift) {
  Eigen::Vector2d uv;
  EXPECT_TRUE(project_to_rgb(scene.calibration.rgb, rgb_from_base(scene.calibration),
                             face.T_base_face * Eigen::Vector3d(0.004, 0.020, 0.0), uv));
  const cv::Vec3b box = scene.frames.rgb.bgr.at<cv::Vec3b>(static_cast<int>(uv.y()), static_cast<int>(uv.x()));
  EXPECT_GE(box[2], shift) << "the box's red leaves no room for the shift";
  EXPECT_LE(box[0] + shift, 255.0) << "the box's blue leaves no room for the shift";
  return {box[0] + shift, static_cast<double>(box[1]), box[2] - shift};
}

/// Print as a carton carries it: dark bars 1.5 mm wide every `period` (m) along the face's x over
/// [from, to), none within `clear` of x = 0, across the middle half of the face's width: seen on fewer
/// sample lines than a seam must be, but on most of them.
void paint_print(Scene& scene, const Face& face, double from, double to, double period, double clear) {
  constexpr double kBar = 0.0015;
  std::vector<std::pair<double, double>> bars;
  for (double at = from; at + kBar <= to; at += period) {
    if (at + kBar <= -clear || at >= clear) bars.emplace_back(at, kBar);
  }
  paint_bars(scene, face, bars, {-0.25, 0.25});
}

TEST(SeamSplit, TheSeamBetweenTwoPrintedBoxesIsCutAcrossTheirPrint) {
  // Bars every 6 mm over both boxes, none within 4.5 mm of the seam (where its sides are read): two
  // or so on each side within 15 mm of it on every sample line, more strong changes than a seam may
  // have, but it runs across the whole face with print on both sides.
  Scene scene = touching_pair(15.0);
  const Face face = merged_face(scene, 0.0);
  paint_print(scene, face, -0.1395, 0.140, 0.006, 0.0045);
  const std::vector<Face> parts = SeamSplitter({}, scene.calibration).split(face, scene.frames.rgb.bgr);
  expect_parts_on_boxes(parts, scene, 2);
  SeamSplitOptions no_full_span_rule;
  no_full_span_rule.full_span_changes = no_full_span_rule.max_pattern_changes;
  EXPECT_EQ(SeamSplitter(no_full_span_rule, scene.calibration).split(face, scene.frames.rgb.bgr).size(), 1U);
}

TEST(SeamSplit, TheLastBarOfAPrintPatternIsNoSeam) {
  // A dark bar across the whole box closing dense print (a bar every 3 mm) on one side only, as the
  // last bar of a barcode does.
  Scene scene = one_box();
  const Face face = whole_top(scene, 0.0);
  paint_bars(scene, face, {{0.010, 0.0015}});
  paint_print(scene, face, -0.035, 0.0065, 0.003, 0.0);
  EXPECT_EQ(SeamSplitter({}, scene.calibration).split(face, scene.frames.rgb.bgr).size(), 1U);
  SeamSplitOptions no_side_check;
  no_side_check.max_pattern_changes = no_side_check.full_span_changes;
  EXPECT_EQ(SeamSplitter(no_side_check, scene.calibration).split(face, scene.frames.rgb.bgr).size(), 2U);
}

TEST(SeamSplit, AGapShowingAnotherHueAsBrightAsTheBoxesIsASeam) {
  // Boxes pressed together: the floor seen through the gap between them is no darker than they are,
  // only bluer.
  Scene scene = one_box();
  Face face = whole_top(scene, 0.0);
  paint_bars(scene, face, {{0.010, 0.0015}}, {-0.45, 0.45}, other_hue_as_bright(scene, face, 60.0));
  EXPECT_EQ(SeamSplitter({}, scene.calibration).split(face, scene.frames.rgb.bgr).size(), 2U);
  SeamSplitOptions grey_only;
  grey_only.min_colour_valley = 255.0;
  EXPECT_EQ(SeamSplitter(grey_only, scene.calibration).split(face, scene.frames.rgb.bgr).size(), 1U);
}

TEST(SeamSplit, AWhitePrintLineIsNoSeam) {
  // A thin white line of print across one box differs from both sides in every channel, as a gap
  // showing another hue does, but it is lighter than both: the gap between two boxes is lit less
  // than the tops beside it.
  Scene scene = one_box();
  Face face = whole_top(scene, 0.0);
  paint_bars(scene, face, {{0.010, 0.0015}}, {-0.45, 0.45}, {235, 235, 235});
  EXPECT_EQ(SeamSplitter({}, scene.calibration).split(face, scene.frames.rgb.bgr).size(), 1U);
  SeamSplitOptions unchecked;
  unchecked.max_light_rise = 255.0;
  EXPECT_EQ(SeamSplitter(unchecked, scene.calibration).split(face, scene.frames.rgb.bgr).size(), 2U);
}

TEST(SeamSplit, AColourLineOverHalfTheBoxIsPrintAndItsPartsAreJoinedAgain) {
  // A line of another hue across the middle 58 % of one box's width: seen on 11 of the 15 sample
  // lines over the middle 80 %, it is cut; read again from end to end of the parts' common side it
  // shows on fewer than recheck_share of the lines and is no darker than its sides: print.
  Scene scene = one_box();
  Face face = whole_top(scene, 0.0);
  paint_bars(scene, face, {{0.010, 0.0015}}, {-0.29, 0.29}, other_hue_as_bright(scene, face, 60.0));
  const std::vector<Face> joined = SeamSplitter({}, scene.calibration).split(face, scene.frames.rgb.bgr);
  ASSERT_EQ(joined.size(), 1U);
  EXPECT_EQ(joined[0].length_m, face.length_m);  // the face itself, as if never cut
  EXPECT_FALSE(joined[0].rgb_outline);
  SeamSplitOptions never_joined;
  never_joined.recheck_share = 0.0;
  never_joined.recheck_light_share = 0.0;
  EXPECT_EQ(SeamSplitter(never_joined, scene.calibration).split(face, scene.frames.rgb.bgr).size(), 2U);
  // The same line over the whole width is a seam (a gap showing the floor's hue).
  Scene across = one_box();
  paint_bars(across, face, {{0.010, 0.0015}}, {-0.5, 0.5}, other_hue_as_bright(across, face, 60.0));
  EXPECT_EQ(SeamSplitter({}, across.calibration).split(face, across.frames.rgb.bgr).size(), 2U);
}

/// How far the nearer end (along the face's x) of each part lies from x = `at` on the face.
std::vector<double> ends_from(const std::vector<Face>& parts, const Face& face, double at) {
  const Transform face_from_base = face.T_base_face.inverse();
  std::vector<double> distances;
  for (const Face& part : parts) {
    const double centre = (face_from_base * part.T_base_face.translation()).x();
    const bool turned = std::abs(part.T_base_face.linear().col(0).dot(face.T_base_face.linear().col(0))) < 0.5;
    const double half = (turned ? part.width_m : part.length_m) / 2.0;
    distances.push_back(std::min(std::abs(centre - half - at), std::abs(centre + half - at)));
  }
  return distances;
}

TEST(SeamSplit, AHueLineOverMostOfABoxIsJoinedAndTheSeamBesideItIsCut) {
  // A line of another hue across the middle 72 % of one box's width, 25 mm beside the seam (a line of
  // a weaker hue across the whole width: the floor seen through the gap). The stronger line is cut
  // first, and the seam is then too near it for a part of its own. Read again, the line shows on
  // about 0.72 of the lines and is as light as its sides: print. Joined, the face is cut again
  // without it, at the seam.
  Scene scene = one_box();
  const Face face = whole_top(scene, 0.0);
  constexpr double kSeam = 0.030, kPrint = 0.005, kHalfBar = 0.00075;
  paint_bars(scene, face, {{kSeam, 2 * kHalfBar}}, {-0.5, 0.5}, other_hue_as_bright(scene, face, 60.0));
  paint_bars(scene, face, {{kPrint, 2 * kHalfBar}}, {-0.36, 0.36}, other_hue_as_bright(scene, face, 90.0));
  const std::vector<Face> parts = SeamSplitter({}, scene.calibration).split(face, scene.frames.rgb.bgr);
  ASSERT_EQ(parts.size(), 2U);
  for (const double end : ends_from(parts, face, kSeam + kHalfBar)) EXPECT_LT(end, 0.002);
  // Without the light rule the line stays cut, and the seam beside it is not.
  SeamSplitOptions dark_rule_only;
  dark_rule_only.recheck_light_share = 0.0;
  const std::vector<Face> at_print = SeamSplitter(dark_rule_only, scene.calibration).split(face, scene.frames.rgb.bgr);
  ASSERT_EQ(at_print.size(), 2U);
  for (const double end : ends_from(at_print, face, kPrint + kHalfBar)) EXPECT_LT(end, 0.002);
}

/// Depth points on the face's plane every 6 mm (a ToF pixel's pitch) where x (face frame) lies in [from, to).
std::vector<Eigen::Vector3f> support_between(const Face& face, double from, double to) {
  std::vector<Eigen::Vector3f> points;
  for (double x = -face.length_m / 2.0; x < face.length_m / 2.0; x += 0.006) {
    if (x < from || x >= to) continue;
    for (double y = -face.width_m / 2.0; y < face.width_m / 2.0; y += 0.006) {
      points.push_back((face.T_base_face * Eigen::Vector3d(x, y, 0.0)).cast<float>());
    }
  }
  return points;
}

TEST(SeamSplit, AColourLineWithTheFaceOnOneSideOnlyIsNoSeam) {
  // The edge of a higher box lying over the face shows its side as a band of another colour; the
  // face's depth points stop there.
  Scene scene = one_box();
  Face face = whole_top(scene, 0.0);
  paint_bars(scene, face, {{0.010, 0.0015}}, {-0.45, 0.45}, other_hue_as_bright(scene, face, 60.0));
  face.support = support_between(face, -1.0, 0.008);
  EXPECT_EQ(SeamSplitter({}, scene.calibration).split(face, scene.frames.rgb.bgr).size(), 1U);
  SeamSplitOptions unchecked;
  unchecked.support_offset_m = 0.0;
  EXPECT_EQ(SeamSplitter(unchecked, scene.calibration).split(face, scene.frames.rgb.bgr).size(), 2U);
  face.support = support_between(face, -1.0, 1.0);
  EXPECT_EQ(SeamSplitter({}, scene.calibration).split(face, scene.frames.rgb.bgr).size(), 2U);
}

TEST(SeamSplit, TheEdgesOfABandOfAnotherHueAreNoSeam) {
  // A tape 40 mm wide across the box: each of its edges differs from one side only.
  Scene scene = one_box();
  Face face = whole_top(scene, 0.0);
  paint_bars(scene, face, {{-0.020, 0.040}}, {-0.5, 0.5}, other_hue_as_bright(scene, face, 60.0));
  EXPECT_EQ(SeamSplitter({}, scene.calibration).split(face, scene.frames.rgb.bgr).size(), 1U);
}

}  // namespace
}  // namespace binpick::vision
