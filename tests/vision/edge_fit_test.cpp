// EdgeFitter: a face rectangle from depth that is off by millimetres is moved
// to the box's edges in the RGB image, its plane is refitted inside them, and
// a plane that agrees with the floor within its own noise takes the floor's
// normal while a clearly tilted one keeps its own.
#include "binpick/vision/edge_fit.hpp"

#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "synthetic_scene.hpp"
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "binpick/vision/face.hpp"
#include "binpick/vision/fusion.hpp"
#include "binpick/vision/organized.hpp"
#include "binpick/vision/ranking.hpp"

namespace binpick::vision {
namespace {

using testing::flat_box;
using testing::render_scene;
using testing::Scene;
using testing::SceneBox;

/// The scene's first box's top face, as a depth outline would give it: shifted, grown and turned.
Face rough_face(const SceneBox& box, const Eigen::Vector2d& shift, double grow_m, double turn_deg) {
  Face face;
  const double turn = deg_to_rad(turn_deg);
  const Eigen::Matrix3d R = box.T_base_box.linear() * Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).matrix();
  face.T_base_face.linear() = R;
  face.T_base_face.translation() = box.T_base_box.translation() +
                                   box.T_base_box.linear().col(2) * (box.size.z() / 2.0) +
                                   Eigen::Vector3d(shift.x(), shift.y(), 0.0);
  face.length_m = box.size.x() + grow_m;
  face.width_m = box.size.y() + grow_m;
  face.confidence = 0.5;
  return face;
}

/// The scene's depth frame as an organized cloud in the base frame (no colour, no segments).
OrganizedCloud cloud_of(const Scene& scene) {
  const cv::Mat depth = depth_to_metres(scene.frames.depth.depth, scene.calibration.depth_unit_m, {});
  return Fusion(scene.calibration).fuse(depth, cv::Mat(), cv::Mat());
}

Eigen::Vector3d true_centre(const SceneBox& box) {
  return box.T_base_box.translation() + box.T_base_box.linear().col(2) * (box.size.z() / 2.0);
}

double axis_error_deg(const Face& face, const SceneBox& box) {
  const double c = std::abs(face.T_base_face.linear().col(0).dot(box.T_base_box.linear().col(0)));
  return rad_to_deg(std::acos(std::min(1.0, c)));
}

TEST(EdgeFit, MovesAnOffsetDepthRectangleOntoTheBoxEdges) {
  testing::SceneOptions options;
  options.depth_noise_m = 0.004;
  const Scene scene = render_scene("one box", {flat_box(1, 0.03, -0.02, 20.0, {0.18, 0.12, 0.1})}, options);
  const SceneBox& box = scene.boxes.front();
  const OrganizedCloud cloud = cloud_of(scene);
  const EdgeFitter fitter({}, scene.calibration);

  Face face = rough_face(box, {0.006, -0.005}, 0.010, 2.0);
  ASSERT_GT((face.T_base_face.translation() - true_centre(box)).norm(), 0.007);
  const EdgeFitReport report = fitter.fit(face, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0);
  EXPECT_EQ(report.sides_snapped, 4);
  EXPECT_GT(report.plane_points, 100);
  EXPECT_TRUE(face.rgb_outline);
  EXPECT_LT((face.T_base_face.translation() - true_centre(box)).head<2>().norm(), 0.0015);
  EXPECT_NEAR(face.length_m, box.size.x(), 0.002);
  EXPECT_NEAR(face.width_m, box.size.y(), 0.002);
  EXPECT_LT(axis_error_deg(face, box), 0.5);
  EXPECT_EQ(face.mask_rgb_polygon.size(), 4U);
}

// A nearly square face whose depth outline lies 25 deg off the box: the sides, which turn at
// most max_slope_deg, find no edges, and the rectangle is turned to the image's edges.
TEST(EdgeFit, ARectangleFarOffTheBoxIsTurnedToTheImagesEdges) {
  testing::SceneOptions options;
  options.depth_noise_m = 0.004;
  const Scene scene = render_scene("small box", {flat_box(1, 0.02, 0.01, 30.0, {0.085, 0.058, 0.1})}, options);
  const SceneBox& box = scene.boxes.front();
  const OrganizedCloud cloud = cloud_of(scene);
  const Face rough = rough_face(box, {0.002, -0.002}, 0.004, 25.0);

  const EdgeFitter fitter({}, scene.calibration);
  const std::optional<double> turn = fitter.image_edge_direction(rough, scene.frames.rgb.bgr);
  ASSERT_TRUE(turn.has_value());
  EXPECT_NEAR(rad_to_deg(*turn), -25.0, 1.5);
  Face face = rough;
  const EdgeFitReport report = fitter.fit(face, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0);
  EXPECT_GE(report.sides_snapped, 3);
  EXPECT_NEAR(report.turned_deg, -25.0, 1.5);
  EXPECT_TRUE(face.rgb_outline);
  EXPECT_LT(axis_error_deg(face, box), 1.0);
  EXPECT_LT((face.T_base_face.translation() - true_centre(box)).head<2>().norm(), 0.002);

  // Without the turn the fit keeps the rectangle off the box.
  EdgeFitOptions no_turn;
  no_turn.reorient_min_deg = 0.0;
  Face unturned = rough;
  const EdgeFitReport plain =
      EdgeFitter(no_turn, scene.calibration).fit(unturned, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0);
  EXPECT_LT(plain.sides_snapped, 3);
  EXPECT_EQ(plain.turned_deg, 0.0);
  EXPECT_GT(axis_error_deg(unturned, box), 15.0);
}

TEST(EdgeFit, WithoutAnImageTheFaceIsLeftAsItIs) {
  const Scene scene = render_scene("one box", {flat_box(1, 0.0, 0.0, 0.0, {0.18, 0.12, 0.1})});
  const OrganizedCloud cloud = cloud_of(scene);
  Face face = rough_face(scene.boxes.front(), {0.006, 0.0}, 0.0, 0.0);
  const Transform before = face.T_base_face;
  const EdgeFitReport report = EdgeFitter({}, scene.calibration).fit(face, cloud, cv::Mat(), cv::Mat(), 0.0);
  EXPECT_EQ(report.sides_snapped, 0);
  EXPECT_TRUE(face.T_base_face.isApprox(before));
}

TEST(EdgeFit, AFlatFaceTakesTheFloorNormalAndATiltedOneKeepsItsOwn) {
  testing::SceneOptions options;
  options.depth_noise_m = 0.003;
  options.seed = 2;
  SceneBox tilted = flat_box(2, -0.12, 0.05, 0.0, {0.16, 0.12, 0.05});
  // Tilted by 10 degrees about its x axis and lifted so that it stays above the floor.
  tilted.T_base_box.linear() =
      tilted.T_base_box.linear() * Eigen::AngleAxisd(deg_to_rad(10.0), Eigen::Vector3d::UnitX());
  tilted.T_base_box.translation().z() += 0.02;
  const Scene scene =
      render_scene("flat and tilted", {flat_box(1, 0.12, -0.05, 10.0, {0.16, 0.12, 0.08}), tilted}, options);
  const OrganizedCloud cloud = cloud_of(scene);
  const EdgeFitter fitter({}, scene.calibration);
  const Eigen::Vector3d floor_up = scene.calibration.bin->T_base_bin.linear().col(2);

  Face flat = rough_face(scene.boxes[0], {0.003, 0.003}, 0.006, 0.0);
  EXPECT_TRUE(fitter.fit(flat, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0).floor_parallel);
  EXPECT_NEAR(flat.T_base_face.linear().col(2).dot(floor_up), 1.0, 1e-9);

  Face leaning = rough_face(scene.boxes[1], {0.003, 0.003}, 0.006, 0.0);
  EXPECT_FALSE(fitter.fit(leaning, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0).floor_parallel);
  const double tilt = rad_to_deg(std::acos(leaning.T_base_face.linear().col(2).dot(floor_up)));
  EXPECT_NEAR(tilt, 10.0, 1.5);

  EdgeFitOptions never;
  never.floor_parallel_chi2 = 0.0;
  Face measured = rough_face(scene.boxes[0], {0.003, 0.003}, 0.006, 0.0);
  EXPECT_FALSE(
      EdgeFitter(never, scene.calibration).fit(measured, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0).floor_parallel);
  EXPECT_GT(std::acos(measured.T_base_face.linear().col(2).dot(floor_up)), 1e-4);  // noise: never exactly flat
}

// A noisier sensor's single frame (25 mm at the bin, 2 % of range) puts a tenth of a free face's
// pixels 30 mm above its plane: read against that height alone, the face looks as if something
// lay on it. Against the frame's own noise it does not, and a box lying on it still shows.
TEST(EdgeFit, TheRaisedHeightGrowsWithTheFramesNoise) {
  testing::SceneOptions options;
  options.depth_noise_m = 0.025;
  options.seed = 4;
  const Scene scene = render_scene(
      "a free box and a box lying on one",
      {flat_box(1, 0.12, -0.04, 10.0, {0.20, 0.14, 0.08}), flat_box(2, -0.12, 0.04, -5.0, {0.24, 0.16, 0.05}),
       flat_box(3, -0.18, 0.04, 20.0, {0.10, 0.12, 0.08}, 0.05)},
      options);
  const OrganizedCloud cloud = cloud_of(scene);
  const cv::Mat depth = depth_to_metres(scene.frames.depth.depth, scene.calibration.depth_unit_m, {});
  const double noise_m = estimate_depth_noise_m(depth);
  ASSERT_GT(noise_m, 0.018);
  const EdgeFitter fitter({}, scene.calibration);
  const double max_raised = RankingOptions{}.max_raised_share;

  Face by_height = rough_face(scene.boxes[0], {0.003, 0.003}, 0.006, 0.0);
  fitter.fit(by_height, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0);
  EXPECT_GT(by_height.raised_share, max_raised);
  Face by_noise = rough_face(scene.boxes[0], {0.003, 0.003}, 0.006, 0.0);
  fitter.fit(by_noise, cloud, cv::Mat(), scene.frames.rgb.bgr, noise_m);
  EXPECT_LE(by_noise.raised_share, max_raised / 2.0);
  Face carrying = rough_face(scene.boxes[1], {0.003, 0.003}, 0.006, 0.0);
  fitter.fit(carrying, cloud, cv::Mat(), scene.frames.rgb.bgr, noise_m);
  EXPECT_GT(carrying.raised_share, 2.0 * max_raised);
}

// A box standing on one edge shows two faces at 45 deg meeting in a ridge; a region grown over
// the ridge fits one level plane whose residuals centimetre noise hides. Its two halves lie on
// planes 90 deg apart, far beyond their noise: the fold. A flat box's halves agree.
TEST(EdgeFit, AFaceGrownOverABoxsRidgeIsFolded) {
  testing::SceneOptions options;
  options.depth_noise_m = 0.010;  // about a single ToF frame's
  SceneBox on_edge = flat_box(2, -0.10, 0.02, 0.0, {0.16, 0.10, 0.10});
  on_edge.T_base_box.linear() = Eigen::AngleAxisd(deg_to_rad(45.0), Eigen::Vector3d::UnitX()).toRotationMatrix();
  on_edge.T_base_box.translation().z() = 0.05 * std::sqrt(2.0);  // resting on the edge
  const double ridge_z = 0.10 * std::sqrt(2.0);
  for (const unsigned seed : {1u, 2u, 3u}) {
    options.seed = seed;
    const Scene scene =
        render_scene("ridge and flat", {flat_box(1, 0.14, -0.05, 10.0, {0.16, 0.12, 0.08}), on_edge}, options);
    const OrganizedCloud cloud = cloud_of(scene);
    const EdgeFitter fitter({}, scene.calibration);

    // Level, over both faces as the image outlines them (141 mm across), at their mean height.
    Face ridge;
    ridge.T_base_face.translation() = on_edge.T_base_box.translation();
    ridge.T_base_face.translation().z() = ridge_z - 0.035;
    ridge.length_m = 0.16;
    ridge.width_m = 0.13;
    ridge.confidence = 0.5;
    EXPECT_GE(fitter.fit(ridge, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0).sides_snapped, 3) << "seed " << seed;
    EXPECT_GT(ridge.fold_deg, 60.0) << "seed " << seed;
    EXPECT_GT(ridge.fold_deg, RankingOptions{}.max_fold_deg);

    Face flat = rough_face(scene.boxes[0], {0.003, 0.003}, 0.006, 0.0);
    fitter.fit(flat, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0);
    EXPECT_EQ(flat.fold_deg, 0.0) << "seed " << seed;

    EdgeFitOptions never;
    never.fold_chi2 = 0.0;
    Face unmeasured = ridge;
    unmeasured.fold_deg = 0.0;
    EdgeFitter(never, scene.calibration).fit(unmeasured, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0);
    EXPECT_EQ(unmeasured.fold_deg, 0.0);
  }
}

// A small face under the ToF's centimetre of range noise: after the inset the
// face is hardly wider than the noise is deep, and a principal-axis plane
// (which takes the noise as isotropic) swings beyond the cup's tolerance on
// some seeds (the campaign's "tool tilted" grips); the fit along the sensor
// rays stays at the data's own limit.
TEST(EdgeFit, ASmallFaceUnderCentimetreNoiseKeepsItsTilt) {
  EdgeFitOptions measure_only;
  measure_only.floor_parallel_chi2 = 0.0;  // the measured plane itself, not the floor's
  double sum_deg = 0.0;
  double worst_deg = 0.0;
  constexpr int kSeeds = 16;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    testing::SceneOptions options;
    options.depth_noise_m = 0.009;
    options.seed = static_cast<std::uint32_t>(seed);
    SceneBox box = flat_box(1, 0.02, 0.01, 30.0, {0.085, 0.06, 0.06});
    box.T_base_box.linear() = box.T_base_box.linear() * Eigen::AngleAxisd(deg_to_rad(8.0), Eigen::Vector3d::UnitX());
    box.T_base_box.translation().z() += 0.01;
    const Scene scene = render_scene("small tilted box", {box}, options);
    const OrganizedCloud cloud = cloud_of(scene);
    Face face = rough_face(scene.boxes.front(), {0.002, -0.002}, 0.004, 0.0);
    const EdgeFitReport report =
        EdgeFitter(measure_only, scene.calibration).fit(face, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0);
    ASSERT_GT(report.plane_points, 20) << "seed " << seed;
    const Eigen::Vector3d truth = scene.boxes.front().T_base_box.linear().col(2);
    const double error = rad_to_deg(std::acos(std::min(1.0, face.T_base_face.linear().col(2).dot(truth))));
    sum_deg += error;
    worst_deg = std::max(worst_deg, error);
  }
  // At this noise a 65 x 40 mm inset holds about 70 points: some 5 deg of
  // tilt error is the data's own limit; a suction cup takes up to 10.
  EXPECT_LT(sum_deg / kSeeds, 6.5);
  EXPECT_LT(worst_deg, 10.0);
}

/// Paints the quad centre +- half_u * u +- half_v * v (base frame, on the face's plane) into the image.
void paint_quad(cv::Mat& bgr, const CellCalibration& calibration, const Eigen::Vector3d& centre,
                const Eigen::Vector3d& u, const Eigen::Vector3d& v, double half_u, double half_v, cv::Scalar colour) {
  const Transform T_rgb_base = rgb_from_base(calibration);
  std::vector<cv::Point> corners;
  for (const auto& [su, sv] : std::vector<std::pair<double, double>>{{1, 1}, {-1, 1}, {-1, -1}, {1, -1}}) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(project_to_rgb(calibration.rgb, T_rgb_base, centre + u * (su * half_u) + v * (sv * half_v), uv));
    corners.emplace_back(cvRound(uv.x()), cvRound(uv.y()));
  }
  cv::fillPoly(bgr, std::vector<std::vector<cv::Point>>{corners}, colour, cv::LINE_AA);
}

// A tape stripe a centimetre inside a long edge, stronger in the image than
// the edge itself against a lower neighbour of nearly the box's colour: the
// depth between the stripe and the depth rectangle is still the face, so the
// side stays at the edge (the campaign's "too small" faces and off-centre grips).
TEST(EdgeFit, ATapeStripeInsideAnEdgeIsNotTakenForIt) {
  testing::SceneOptions options;
  options.depth_noise_m = 0.004;
  SceneBox plain = flat_box(1, 0.0, 0.0, 15.0, {0.14, 0.07, 0.06});
  plain.surface = "none";
  const cv::Vec3b colour = plain.color;
  Scene scene = render_scene("taped box", {plain}, options);
  const SceneBox& box = scene.boxes.front();
  const Eigen::Vector3d centre = true_centre(box);
  const Eigen::Vector3d u = box.T_base_box.linear().col(0);
  const Eigen::Vector3d v = box.T_base_box.linear().col(1);
  const double half_w = box.size.y() / 2.0;
  cv::Mat& bgr = scene.frames.rgb.bgr;
  // The neighbour along +v: a slightly lighter carton, lower, against the edge (its outline gone).
  const cv::Scalar neighbour(colour[0] + 12, colour[1] + 12, colour[2] + 12);
  paint_quad(bgr, scene.calibration, centre + v * (half_w + 0.03), u, v, box.size.x() / 2.0 + 0.03, 0.03, neighbour);
  paint_quad(bgr, scene.calibration, centre + v * (half_w - 0.001), u, v, box.size.x() / 2.0, 0.001,
             cv::Scalar(colour[0], colour[1], colour[2]));
  // The tape: 48 mm wide, dark, its edge 10 mm inside the +v edge.
  paint_quad(bgr, scene.calibration, centre + v * (half_w - 0.010 - 0.024), u, v, box.size.x() / 2.0, 0.024,
             cv::Scalar(40, 60, 90));
  const OrganizedCloud cloud = cloud_of(scene);

  Face checked = rough_face(box, {0.0, 0.0}, 0.004, 0.0);
  const EdgeFitReport report = EdgeFitter({}, scene.calibration).fit(checked, cloud, cv::Mat(), bgr, 0.0);
  EXPECT_GE(report.inward_lines_refused, 1);
  EXPECT_NEAR(checked.width_m, box.size.y(), 0.003);
  EXPECT_LT((checked.T_base_face.translation() - centre).head<2>().norm(), 0.002);

  EdgeFitOptions image_only;
  image_only.inward_check_m = 0.0;
  Face unchecked = rough_face(box, {0.0, 0.0}, 0.004, 0.0);
  EdgeFitter(image_only, scene.calibration).fit(unchecked, cloud, cv::Mat(), bgr, 0.0);
  EXPECT_LT(unchecked.width_m, box.size.y() - 0.007);  // what the check is for: the tape edge wins
}

// A small box on a large one whose own top the depth lost (glossy film
// saturates the ToF) leaves a few of its points inside the large face's
// rectangle: they are counted, not fitted (they would tilt the plane).
TEST(EdgeFit, PointsOfSomethingLyingOnTheFaceAreCountedNotFitted) {
  testing::SceneOptions options;
  options.depth_noise_m = 0.004;
  SceneBox base = flat_box(1, 0.0, 0.0, 10.0, {0.20, 0.14, 0.06});
  SceneBox on_top = flat_box(2, 0.05, 0.02, 10.0, {0.08, 0.07, 0.04}, 0.06);
  on_top.rests_on = {1};
  const Scene scene = render_scene("box on a box", {base, on_top}, options);
  const OrganizedCloud cloud = cloud_of(scene);
  const EdgeFitter fitter({}, scene.calibration);
  const Eigen::Vector3d floor_up = scene.calibration.bin->T_base_bin.linear().col(2);

  Face below = rough_face(scene.boxes[0], {0.002, 0.002}, 0.004, 0.0);
  const EdgeFitReport report = fitter.fit(below, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0);
  EXPECT_GT(report.raised_points, 20);
  EXPECT_GT(below.raised_share, RankingOptions{}.max_raised_share);
  EXPECT_NEAR(below.T_base_face.linear().col(2).dot(floor_up), 1.0, 1e-6);
  EXPECT_NEAR(below.T_base_face.translation().z(), true_centre(scene.boxes[0]).z(), 0.002);

  Face top = rough_face(scene.boxes[1], {0.001, 0.001}, 0.002, 0.0);
  ASSERT_GT(fitter.fit(top, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0).plane_points, 20);  // read, not skipped
  EXPECT_EQ(top.raised_share, 0.0);
  ASSERT_TRUE(top.sunken_share.has_value());
  EXPECT_EQ(*top.sunken_share, 0.0);
}

TEST(EdgeFit, HigherSurfacesAroundAFaceAreMeasured) {
  // A low box with a tall one pressed against one of its long sides.
  const Scene scene = render_scene(
      "low against tall",
      {flat_box(1, 0.0, 0.0, 0.0, {0.16, 0.10, 0.04}), flat_box(2, 0.0, 0.101, 0.0, {0.16, 0.10, 0.15}),
       flat_box(3, 0.2, -0.08, 0.0, {0.16, 0.10, 0.04}), flat_box(4, -0.2, -0.149, 0.0, {0.16, 0.10, 0.04})});
  const OrganizedCloud cloud = cloud_of(scene);
  const EdgeFitter fitter({}, scene.calibration);
  Face against_tall = rough_face(scene.boxes[0], {0.0, 0.0}, 0.0, 0.0);
  Face alone = rough_face(scene.boxes[2], {0.0, 0.0}, 0.0, 0.0);
  fitter.read_border(against_tall, cloud);
  fitter.read_border(alone, cloud);
  EXPECT_GT(against_tall.higher_border, 0.2);
  EXPECT_LT(alone.higher_border, 0.05);
  // Against the bin wall (y = -0.2): the wall is higher but hides nothing.
  Face at_wall = rough_face(scene.boxes[3], {0.0, 0.0}, 0.0, 0.0);
  fitter.read_border(at_wall, cloud);
  EXPECT_LT(at_wall.higher_border, 0.05);
}

TEST(EdgeFit, ATallBoxBesideAFaceHidesItsSurroundingsOnlyInPerspective) {
  // Seen from above the bin's centre, a 25 cm box 3 cm nearer the centre hides the strip along the
  // low box's inner side; it does not lie over it.
  const Scene scene = render_scene("low behind tall", {flat_box(1, 0.24, 0.0, 0.0, {0.10, 0.16, 0.04}),
                                                       flat_box(2, 0.10, 0.0, 0.0, {0.10, 0.16, 0.25})});
  const OrganizedCloud cloud = cloud_of(scene);
  Face behind_tall = rough_face(scene.boxes[0], {0.0, 0.0}, 0.0, 0.0);
  EdgeFitter({}, scene.calibration).read_border(behind_tall, cloud);
  EXPECT_LT(behind_tall.higher_border, 0.05);
  EdgeFitOptions every_higher_point;
  every_higher_point.border_reach_m = 0.5;
  EdgeFitter(every_higher_point, scene.calibration).read_border(behind_tall, cloud);
  EXPECT_GT(behind_tall.higher_border, RankingOptions{}.max_higher_border);
}

TEST(EdgeFit, AHigherBoxOnTheSensorsSideMayHideTheFacesTop) {
  // The sensor is above the bin's centre. A 30 cm box against the inner side of a low box hides a band of
  // its top (rise x the ray's slope, ~35 mm); against its outer side it shows its own wall instead.
  const Eigen::Vector3d low{0.10, 0.16, 0.04};
  const Eigen::Vector3d tall{0.10, 0.16, 0.30};
  const EdgeFitOptions options;
  const auto hidden_share = [&](const char* name, double low_x, double tall_x) {
    const Scene scene = render_scene(name, {flat_box(1, low_x, 0.0, 0.0, low), flat_box(2, tall_x, 0.0, 0.0, tall)});
    Face face = rough_face(scene.boxes[0], {0.0, 0.0}, 0.0, 0.0);
    EdgeFitter(options, scene.calibration).read_border(face, cloud_of(scene));
    return face.hidden_share;
  };
  EXPECT_GT(hidden_share("tall inside", 0.20, 0.10), RankingOptions{}.max_hidden_share);
  EXPECT_LT(hidden_share("tall outside", 0.10, 0.20), 0.02);
  EXPECT_LT(hidden_share("tall far away", -0.15, 0.15), 0.02);
}

TEST(EdgeFit, ALowTopGoingOnUnderAHigherBoxIsToldFromAFreeTopBesideATallBox) {
  // The face x in [-0.12, -0.04] of a 24 cm low box a shorter box lies on: the upper box's side runs 5 mm
  // outside the face's +x side and ends 30 mm short of the face's corner, where the low top goes on at the
  // face's level. The same face as a free box of its own beside a tall box on the floor has the floor
  // there instead.
  const Eigen::Vector3d part{0.08, 0.16, 0.04};
  const SceneBox low = flat_box(1, 0.0, 0.0, 0.0, {0.24, 0.16, 0.04});
  const SceneBox upper = flat_box(2, 0.015, -0.02, 0.0, {0.10, 0.14, 0.08}, 0.04);
  const SceneBox free_part = flat_box(1, -0.08, 0.0, 0.0, part);
  const SceneBox tall = flat_box(2, 0.015, -0.02, 0.0, {0.10, 0.14, 0.12});
  const Scene under = render_scene("low under turned", {low, upper});
  const Scene beside = render_scene("free beside tall", {free_part, tall});
  const EdgeFitOptions options;
  Face seen_part = rough_face(beside.boxes[0], {0.0, 0.0}, 0.0, 0.0);
  Face free_face = seen_part;
  EdgeFitter(options, under.calibration).read_border(seen_part, cloud_of(under));
  EdgeFitter(options, beside.calibration).read_border(free_face, cloud_of(beside));
  const RankingOptions ranking;
  EXPECT_GT(seen_part.higher_border, ranking.continued_border);
  EXPECT_GT(seen_part.continued_side_m, 0.015);  // up to 30 mm of the side, less the ToF's blur
  EXPECT_GT(free_face.higher_border, ranking.continued_border);
  EXPECT_LT(free_face.continued_side_m, ranking.max_continued_m);
}

TEST(EdgeFit, OptionsAreChecked) {
  EdgeFitOptions bad;
  bad.search_m = 0.0;
  EXPECT_THROW(EdgeFitter(bad, testing::test_calibration()), schema::ConfigError);
}

}  // namespace
}  // namespace binpick::vision

namespace binpick::vision {
namespace {

// A low box's depth outline 2 cm off along its length and 8 deg turned: the first pass snaps two
// sides, and from the rectangle they moved a second pass finds all four.
TEST(EdgeFit, ARectangleThatSnapsTwoSidesIsSearchedAgainFromThere) {
  testing::SceneOptions options;
  options.depth_noise_m = 0.004;
  const Scene scene = render_scene("low box", {testing::flat_box(1, 0.02, 0.01, 22.0, {0.076, 0.062, 0.026})}, options);
  const SceneBox& box = scene.boxes.front();
  const OrganizedCloud cloud = cloud_of(scene);
  const Face rough = rough_face(box, {0.020, 0.0}, 0.0, 8.0);
  EdgeFitOptions once;
  once.refit_partial = false;
  Face single_pass = rough;
  EXPECT_LT(
      EdgeFitter(once, scene.calibration).fit(single_pass, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0).sides_snapped,
      3);
  EXPECT_FALSE(single_pass.rgb_outline);
  Face face = rough;
  EXPECT_EQ(EdgeFitter({}, scene.calibration).fit(face, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0).sides_snapped, 4);
  EXPECT_TRUE(face.rgb_outline);
  EXPECT_LT((face.T_base_face.translation() - true_centre(box)).head<2>().norm(), 0.003);
  EXPECT_LT(axis_error_deg(face, box), 1.0);
  EXPECT_NEAR(face.length_m, box.size.x(), 0.003);
}

// Fresh adjacent seed 915: a rectangle cut from a region that took in a neighbour's corner runs
// 45 mm past its tall box's end, over the floor, beyond the side search: the end is moved in off
// the sunken depth first, then snapped.
TEST(EdgeFit, AnEndOverTheFloorBeyondTheSearchIsMovedInFirst) {
  testing::SceneOptions options;
  options.depth_noise_m = 0.004;
  const Scene scene =
      render_scene("tall box", {testing::flat_box(1, -0.03, 0.02, 0.0, {0.141, 0.077, 0.163})}, options);
  const SceneBox& box = scene.boxes.front();
  const OrganizedCloud cloud = cloud_of(scene);
  Face rough = rough_face(box, {0.0, 0.0}, 0.0, 0.0);
  rough.T_base_face.translation() += rough.T_base_face.linear().col(0) * 0.0225;
  rough.length_m += 0.045;
  EdgeFitOptions kept;
  kept.sunken_end_bands = 0;
  Face long_face = rough;
  const EdgeFitReport unmoved =
      EdgeFitter(kept, scene.calibration).fit(long_face, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0);
  EXPECT_EQ(unmoved.ends_trimmed, 0);
  EXPECT_GT(long_face.length_m, box.size.x() + 0.020);
  Face face = rough;
  const EdgeFitReport report = EdgeFitter({}, scene.calibration).fit(face, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0);
  EXPECT_EQ(report.ends_trimmed, 1);
  EXPECT_GE(report.sides_snapped, 3);
  EXPECT_NEAR(face.length_m, box.size.x(), 0.003);
  EXPECT_LT((face.T_base_face.translation() - true_centre(box)).head<2>().norm(), 0.003);
  // A rectangle on the box as the depth outline gives it keeps its sides.
  Face whole = rough_face(box, {0.0, 0.0}, 0.004, 0.0);
  EXPECT_EQ(EdgeFitter({}, scene.calibration).fit(whole, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0).ends_trimmed, 0);
}

/// `scene`'s depth without measurements where its first box's top lies beyond `lost_from_m` along
/// the box's x axis (a specular patch the ToF lost), and with every tenth pixel of the rest of the
/// top lost too when `speckled` (the specks glossy film gives).
cv::Mat depth_with_a_lost_end(const Scene& scene, double lost_from_m, bool speckled) {
  const SceneBox& box = scene.boxes.front();
  const OrganizedCloud cloud = cloud_of(scene);
  cv::Mat depth = scene.frames.depth.depth.clone();
  const Transform box_from_base = box.T_base_box.inverse();
  for (int v = 0; v < cloud.height; ++v) {
    for (int u = 0; u < cloud.width; ++u) {
      const auto i = static_cast<std::size_t>(cloud.index(u, v));
      if (!cloud.valid(i)) continue;
      const Eigen::Vector3d q = box_from_base * cloud.points[i].cast<double>();
      if (std::abs(q.z() - box.size.z() / 2.0) > 0.01 || std::abs(q.x()) > box.size.x() / 2.0 ||
          std::abs(q.y()) > box.size.y() / 2.0) {
        continue;
      }
      if (q.x() > lost_from_m || (speckled && (7 * u + 3 * v) % 10 == 0)) depth.at<std::uint16_t>(v, u) = 0;
    }
  }
  return depth;
}

constexpr double kLostEnd = 0.06;

/// A 160 mm box whose last kLostEnd along its x axis have no depth (depth_with_a_lost_end).
Scene scene_with_a_lost_end(bool speckled) {
  testing::SceneOptions options;
  options.depth_noise_m = 0.004;
  Scene scene = render_scene("box", {testing::flat_box(1, 0.02, -0.01, 15.0, {0.16, 0.07, 0.06})}, options);
  scene.frames.depth.depth = depth_with_a_lost_end(scene, scene.boxes.front().size.x() / 2.0 - kLostEnd, speckled);
  return scene;
}

/// The box's top as the region grown from depth gives it: the part that kept its depth.
Face part_with_depth(const SceneBox& box) {
  Face face = rough_face(box, {0.0, 0.0}, 0.0, 0.0);
  face.T_base_face.translation() -= face.T_base_face.linear().col(0) * (kLostEnd / 2.0);
  face.length_m -= kLostEnd;
  return face;
}

// Glossy film saturates the ToF over part of a top: the region grown from depth ends at the hole,
// 60 mm short of the box's end and beyond the side search. The side moves out over the hole, and the
// fit snaps it to the box's end in the image.
TEST(EdgeFit, AnEndTheDepthLostIsFoundAcrossTheHole) {
  const Scene scene = scene_with_a_lost_end(true);
  const SceneBox& box = scene.boxes.front();
  const OrganizedCloud cloud = cloud_of(scene);

  EdgeFitOptions kept;
  kept.hole_end_bands = 0;
  Face short_face = part_with_depth(box);
  const EdgeFitReport unmoved =
      EdgeFitter(kept, scene.calibration).fit(short_face, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0);
  EXPECT_EQ(unmoved.sides_over_holes, 0);
  EXPECT_LT(short_face.length_m, box.size.x() - 0.04);

  Face face = part_with_depth(box);
  const EdgeFitReport report = EdgeFitter({}, scene.calibration).fit(face, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0);
  EXPECT_EQ(report.sides_over_holes, 1);
  EXPECT_GE(report.sides_snapped, 3);
  EXPECT_NEAR(face.length_m, box.size.x(), 0.003);
  EXPECT_NEAR(face.width_m, box.size.y(), 0.003);
  EXPECT_LT((face.T_base_face.translation() - true_centre(box)).head<2>().norm(), 0.003);
}

// A hole beside a face whose own depth is whole is another surface's (a glossy box next to a matte
// one): the matte face keeps its side.
TEST(EdgeFit, AHoleBesideAWholeFaceIsNotTheFaces) {
  const Scene scene = scene_with_a_lost_end(false);
  const SceneBox& box = scene.boxes.front();
  Face face = part_with_depth(box);
  const EdgeFitReport report =
      EdgeFitter({}, scene.calibration).fit(face, cloud_of(scene), cv::Mat(), scene.frames.rgb.bgr, 0.0);
  EXPECT_EQ(report.sides_over_holes, 0);
  EXPECT_LT(face.length_m, box.size.x() - 0.04);
}

// A tall narrow box seen off the camera's axis shows its side as a band outside the top edge, and a
// white label's edge runs 6 mm inside that edge. The strongest line is the top edge; the foot of
// the band, a band's width outside it, says so, and the label's edge is not taken for the top.
TEST(EdgeFit, ALabelEdgeInsideATallBoxsSeenSideIsNotTakenForTheTop) {
  testing::SceneOptions options;
  options.depth_noise_m = 0.004;
  SceneBox tall = flat_box(1, 0.12, 0.10, 5.0, {0.13, 0.055, 0.11});
  tall.surface = "none";
  Scene scene = render_scene("labelled tall box", {tall}, options);
  const SceneBox& box = scene.boxes.front();
  const Eigen::Vector3d centre = true_centre(box);
  const Eigen::Vector3d u = box.T_base_box.linear().col(0);
  Eigen::Vector3d v = box.T_base_box.linear().col(1);
  // The long side the camera sees: its outward direction points towards the camera's foot.
  const Eigen::Vector3d camera = rgb_from_base(scene.calibration).inverse().translation();
  if (v.head<2>().dot((camera - centre).head<2>()) < 0.0) v = -v;
  const double half_w = box.size.y() / 2.0;
  // The seam the test renderer draws around each top is no part of a real carton's edge.
  const cv::Vec3b colour = box.color;
  paint_quad(scene.frames.rgb.bgr, scene.calibration, centre + v * (half_w - 0.001), u, v, box.size.x() / 2.0, 0.001,
             cv::Scalar(colour[0], colour[1], colour[2]));
  constexpr double kLabelIn = 0.006;
  paint_quad(scene.frames.rgb.bgr, scene.calibration, centre + v * (half_w - kLabelIn - 0.015), u, v,
             0.45 * box.size.x(), 0.015, cv::Scalar(245, 245, 245));
  const OrganizedCloud cloud = cloud_of(scene);

  EdgeFitOptions unchecked;
  unchecked.foot_edge_ratio = 0.0;
  Face label = rough_face(box, {0.0, 0.0}, 0.0, 0.0);
  const EdgeFitReport skipped =
      EdgeFitter(unchecked, scene.calibration).fit(label, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0);
  EXPECT_GE(skipped.side_bands_skipped, 1);
  EXPECT_LT(label.width_m, box.size.y() - 0.004);  // what the check is for

  Face face = rough_face(box, {0.0, 0.0}, 0.0, 0.0);
  const EdgeFitReport report = EdgeFitter({}, scene.calibration).fit(face, cloud, cv::Mat(), scene.frames.rgb.bgr, 0.0);
  EXPECT_GE(report.sides_snapped, 3);
  EXPECT_NEAR(face.width_m, box.size.y(), 0.0025);
  EXPECT_LT((face.T_base_face.translation() - centre).head<2>().norm(), 0.002);
}

}  // namespace
}  // namespace binpick::vision
