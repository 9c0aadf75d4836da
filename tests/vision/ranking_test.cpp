// Pick ranking rules: free first, then level, then highest, then most confident; the cup
// must fit with margin, stay clear of the walls, and the face must not be too tilted.

#include "binpick/vision/ranking.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "binpick/vision/detection.hpp"

namespace binpick::vision {
namespace {

/// A flat face at (x, y, z) in a bin whose floor is at z = 0, with points on a 5 mm grid.
Face face(double x, double y, double z, double length, double width, double confidence = 0.9, double tilt_deg = 0.0) {
  Face f;
  f.T_base_face = Transform::Identity();
  f.T_base_face.linear() = Eigen::AngleAxisd(deg_to_rad(tilt_deg), Eigen::Vector3d::UnitX()).toRotationMatrix();
  f.T_base_face.translation() = Eigen::Vector3d(x, y, z);
  f.length_m = length;
  f.width_m = width;
  f.confidence = confidence;
  for (double u = -length / 2 + 0.0025; u < length / 2; u += 0.005) {
    for (double v = -width / 2 + 0.0025; v < width / 2; v += 0.005) {
      f.support.push_back((f.T_base_face * Eigen::Vector3d(u, v, 0.0)).cast<float>());
    }
  }
  return f;
}

BinGeometry bin() { return BinGeometry{}; }  // 600 x 400, floor at z = 0

TEST(PickRanker, ABoxLyingOnAnotherIsOfferedAndTheOneBelowIsNot) {
  const PickRanker ranker(RankingOptions{}, bin());
  const RankingSummary s = ranker.rank({face(0.0, 0.0, 0.10, 0.30, 0.20), face(0.02, 0.01, 0.18, 0.12, 0.08)});
  ASSERT_EQ(s.candidates.size(), 1u);
  EXPECT_NEAR(s.candidates[0].T_base_face.translation().z(), 0.18, 1e-9);
  EXPECT_NEAR(s.candidates[0].height_m, 0.08, 1e-9);  // it stands on the lower face
  EXPECT_EQ(s.rejected.at("covered"), 1);
  RankingOptions with_covered;
  with_covered.include_covered = true;
  const RankingSummary all =
      PickRanker(with_covered, bin()).rank({face(0.0, 0.0, 0.10, 0.30, 0.20), face(0.02, 0.01, 0.18, 0.12, 0.08)});
  ASSERT_EQ(all.candidates.size(), 2u);
  EXPECT_TRUE(all.candidates[0].free);
  EXPECT_FALSE(all.candidates[1].free);
}

TEST(PickRanker, HigherFirstThenMoreConfident) {
  const PickRanker ranker(RankingOptions{}, bin());
  const RankingSummary s = ranker.rank({face(-0.15, 0.0, 0.10, 0.1, 0.08, 0.99), face(0.0, 0.0, 0.20, 0.1, 0.08, 0.5),
                                        face(0.15, 0.0, 0.104, 0.1, 0.08, 0.2)});
  ASSERT_EQ(s.candidates.size(), 3u);
  EXPECT_NEAR(s.candidates[0].T_base_face.translation().z(), 0.20, 1e-9);
  // 0.100 and 0.104 are equally high (10 mm tolerance): confidence decides.
  EXPECT_NEAR(s.candidates[1].confidence, 0.99, 1e-9);
}

TEST(PickRanker, LevelFacesBeforeALeaningOneHigherUp) {
  // A box leaning at 25 deg reaches higher than the flat box beside it; the flat one goes first.
  const std::vector<Face> faces{face(-0.12, 0.0, 0.10, 0.1, 0.08), face(0.12, 0.0, 0.16, 0.1, 0.08, 0.9, 25.0)};
  const RankingSummary s = PickRanker(RankingOptions{}, bin()).rank(faces);
  ASSERT_EQ(s.candidates.size(), 2u);
  EXPECT_NEAR(s.candidates[0].T_base_face.translation().z(), 0.10, 1e-9);
  RankingOptions height_alone;
  height_alone.level_first_deg = 0.0;
  const RankingSummary by_height = PickRanker(height_alone, bin()).rank(faces);
  ASSERT_EQ(by_height.candidates.size(), 2u);
  EXPECT_NEAR(by_height.candidates[0].T_base_face.translation().z(), 0.16, 1e-9);
}

TEST(PickRanker, FiltersTheCupCannotUse) {
  const PickRanker ranker(RankingOptions{}, bin());
  const RankingSummary s = ranker.rank({
      face(0.0, 0.0, 0.1, 0.1, 0.045),            // narrower than 40 mm cup + 2 x 5 mm margin
      face(0.0, 0.1, 0.1, 0.1, 0.08, 0.9, 40.0),  // tilted beyond 35 deg
      face(0.275, 0.0, 0.1, 0.05, 0.05),          // the cup would touch the +x wall
      face(0.0, 0.0, 0.005, 0.2, 0.2),            // the floor
      face(-0.1, -0.1, 0.1, 0.1, 0.08),           // a good one
  });
  ASSERT_EQ(s.candidates.size(), 1u);
  EXPECT_NEAR(s.candidates[0].T_base_face.translation().x(), -0.1, 1e-9);
  EXPECT_EQ(s.rejected.at("too_small"), 1);
  EXPECT_EQ(s.rejected.at("tilted"), 1);
  EXPECT_EQ(s.rejected.at("near_wall"), 1);
  EXPECT_EQ(s.rejected.at("floor"), 1);
}

TEST(PickRanker, TheBinsWallsAreNotBoxes) {
  const PickRanker ranker(RankingOptions{}, bin());
  const RankingSummary s = ranker.rank({
      face(0.301, 0.1, 0.245, 0.1, 0.05),       // a strip of the +x wall's top
      face(-0.05, -0.19, 0.2, 0.1, 0.05, 0.9),  // the -y wall's face just below its rim: 10 mm from it
      face(-0.1, -0.1, 0.1, 0.1, 0.08),         // a box
  });
  ASSERT_EQ(s.candidates.size(), 1u);
  EXPECT_EQ(s.rejected.at("bin_wall"), 2);
  EXPECT_EQ(s.verdicts[0], "bin_wall");
  EXPECT_EQ(s.verdicts[1], "bin_wall");
}

TEST(PickRanker, AFaceFoldedOverARidgeIsRefused) {
  Face ridge = face(0.0, 0.0, 0.1, 0.12, 0.08);
  ridge.fold_deg = 75.0;  // a box standing on an edge: its top and end face in one level plane
  Face slightly = face(-0.15, -0.1, 0.1, 0.12, 0.08);
  slightly.fold_deg = 15.0;
  const RankingSummary s = PickRanker(RankingOptions{}, bin()).rank({ridge, slightly});
  ASSERT_EQ(s.candidates.size(), 1u);
  EXPECT_NEAR(s.candidates[0].T_base_face.translation().x(), -0.15, 1e-9);
  EXPECT_EQ(s.rejected.at("folded"), 1);
  EXPECT_EQ(s.verdicts[0], "folded");
  RankingOptions never;
  never.max_fold_deg = 90.0;
  EXPECT_EQ(PickRanker(never, bin()).rank({ridge, slightly}).candidates.size(), 2u);
}

TEST(PickRanker, AFaceABoxLeansOnIsCovered) {
  // A level top whose outline stops at y = 0.05, where a box leaning at 30 deg hides it: the
  // leaning top rises towards it, its upper edge 10 mm short of the outline and 35 mm above it.
  const Face level = face(0.0, 0.10, 0.10, 0.12, 0.10);
  const Face leaning = face(0.0, -0.0033, 0.11, 0.12, 0.10, 0.9, 30.0);
  const RankingSummary s = PickRanker(RankingOptions{}, bin()).rank({level, leaning});
  EXPECT_EQ(s.verdicts[0], "covered");
  EXPECT_EQ(s.verdicts[1], "offered");
  // Leaning the other way (its lower edge beside the face), or 60 mm farther off: not on it.
  const Face away = face(0.0, -0.0033, 0.11, 0.12, 0.10, 0.9, -30.0);
  EXPECT_EQ(PickRanker(RankingOptions{}, bin()).rank({level, away}).verdicts[0], "offered");
  const Face far = face(0.0, -0.0633, 0.11, 0.12, 0.10, 0.9, 30.0);
  EXPECT_EQ(PickRanker(RankingOptions{}, bin()).rank({level, far}).verdicts[0], "offered");
  RankingOptions off;
  off.lean_reach_m = 0.0;
  EXPECT_EQ(PickRanker(off, bin()).rank({level, leaning}).verdicts[0], "offered");
}

TEST(PickRanker, ARingWithNothingUnderTheCupIsRefused) {
  Face ring = face(0.0, 0.0, 0.25, 0.2, 0.2);
  std::erase_if(ring.support, [](const Eigen::Vector3f& p) { return p.head<2>().norm() < 0.06f; });
  const RankingSummary s = PickRanker(RankingOptions{}, bin()).rank({ring});
  EXPECT_TRUE(s.candidates.empty());
  EXPECT_EQ(s.rejected.at("hollow"), 1);
}

TEST(PickRanker, AFaceCarryingSomethingNoFaceWasFoundForIsCovered) {
  Face loaded = face(0.0, 0.0, 0.10, 0.2, 0.15);
  loaded.raised_share = 0.12;  // a glossy box on it: its top lost, a few of its points left
  Face clear = face(0.0, 0.0, 0.10, 0.2, 0.15);
  clear.raised_share = 0.01;  // noise
  const PickRanker ranker(RankingOptions{}, bin());
  const RankingSummary s = ranker.rank({loaded});
  EXPECT_TRUE(s.candidates.empty());
  EXPECT_EQ(s.rejected.at("covered"), 1);
  EXPECT_EQ(ranker.rank({clear}).candidates.size(), 1u);
}

TEST(PickRanker, FacesThatMayBeHiddenAreOfferedOnlyWhenNothingElseIs) {
  Face bordered = face(-0.15, 0.0, 0.05, 0.12, 0.08);
  bordered.higher_border = 0.30;  // a box may rest on it
  Face partly_hidden = face(0.0, 0.0, 0.05, 0.12, 0.08);
  partly_hidden.hidden_share = 0.30;  // a taller box on the sensor's side may hide a third of it
  Face clear = face(0.15, 0.0, 0.02, 0.12, 0.08);
  clear.higher_border = 0.20;
  clear.hidden_share = 0.15;
  const PickRanker ranker(RankingOptions{}, bin());
  const RankingSummary s = ranker.rank({bordered, partly_hidden, clear});
  ASSERT_EQ(s.candidates.size(), 1u);  // the lowest, but the only one surely whole
  EXPECT_NEAR(s.candidates[0].T_base_face.translation().x(), 0.15, 1e-9);
  EXPECT_EQ(s.rejected.at("bordered_by_higher"), 1);
  EXPECT_EQ(s.rejected.at("partly_hidden"), 1);
  EXPECT_EQ(s.verdicts, (std::vector<std::string>{"bordered_by_higher", "partly_hidden", "offered"}));
  // Alone, they are offered: the bin must still be emptied when they are whole after all.
  EXPECT_EQ(ranker.rank({bordered, partly_hidden}).candidates.size(), 2u);
  RankingOptions off;
  off.max_hidden_share = 1.0;
  EXPECT_EQ(PickRanker(off, bin()).rank({partly_hidden, clear}).candidates.size(), 2u);
}

TEST(PickRanker, AFaceGoingOnUnderAHigherSurfaceIsOfferedOnlyWhenNothingElseIs) {
  Face continues = face(-0.15, 0.0, 0.05, 0.12, 0.08);
  continues.higher_border = 0.23;     // below max_higher_border
  continues.continued_side_m = 0.02;  // its level goes on past the side against the higher box
  Face beside_tall = face(0.15, 0.0, 0.02, 0.12, 0.08);
  beside_tall.higher_border = 0.23;
  beside_tall.continued_side_m = 0.005;  // one sample: noise at a corner
  Face little_higher = face(0.0, 0.1, 0.02, 0.12, 0.08);
  little_higher.higher_border = 0.10;      // a short side against a higher box
  little_higher.continued_side_m = 0.012;  // and its level going on a little past it
  Face far_past = face(0.0, -0.1, 0.02, 0.12, 0.08);
  far_past.higher_border = 0.10;
  far_past.continued_side_m = 0.03;  // going on 3 cm past it: enough on its own
  const PickRanker ranker(RankingOptions{}, bin());
  const RankingSummary s = ranker.rank({continues, beside_tall, little_higher, far_past});
  EXPECT_EQ(s.verdicts, (std::vector<std::string>{"continues_under", "offered", "offered", "continues_under"}));
  EXPECT_EQ(s.candidates.size(), 2u);
  EXPECT_EQ(ranker.rank({continues}).candidates.size(), 1u);
  RankingOptions off;
  off.max_continued_m = 1.0;
  off.continued_alone_m = 1.0;
  EXPECT_EQ(PickRanker(off, bin()).rank({continues, beside_tall}).candidates.size(), 2u);
}

TEST(PickRanker, TwoOverlappingFacesAtOneLevelAreOfferedOnlyWhenNothingElseIs) {
  // A 131 x 84 mm outline and an 88 x 60 mm one inside it, both at 5 cm: one is wrong.
  const Face large = face(-0.02, 0.0, 0.05, 0.131, 0.084);
  const Face small = face(0.03, -0.02, 0.05, 0.088, 0.060);
  const Face elsewhere = face(0.15, 0.10, 0.03, 0.12, 0.08);
  const Face above = face(0.03, -0.02, 0.12, 0.088, 0.060);  // a box on a box: another level
  const PickRanker ranker(RankingOptions{}, bin());
  const RankingSummary s = ranker.rank({large, small, elsewhere});
  EXPECT_EQ(s.verdicts, (std::vector<std::string>{"overlapping", "overlapping", "offered"}));
  ASSERT_EQ(s.candidates.size(), 1u);
  EXPECT_NEAR(s.candidates[0].T_base_face.translation().x(), 0.15, 1e-9);
  EXPECT_EQ(ranker.rank({large, small}).candidates.size(), 2u);  // alone, both are offered
  EXPECT_EQ(ranker.rank({large, above, elsewhere}).rejected.count("overlapping"), 0u);
  // Side by side, touching: no overlap.
  const Face beside = face(-0.02 + 0.131 / 2 + 0.045, 0.0, 0.05, 0.088, 0.060);
  EXPECT_EQ(ranker.rank({large, beside}).rejected.count("overlapping"), 0u);
  RankingOptions off;
  off.max_overlap = 1.0;
  EXPECT_EQ(PickRanker(off, bin()).rank({large, small, elsewhere}).candidates.size(), 3u);
}

TEST(PickRanker, AGlossyFaceWithoutDepthAtItsCentreIsNotARing) {
  Face glossy = face(0.0, 0.0, 0.25, 0.2, 0.2);
  std::erase_if(glossy.support, [](const Eigen::Vector3f& p) { return p.head<2>().norm() < 0.06f; });
  glossy.rgb_outline = true;  // the image shows the face; the ToF saturated at its centre
  glossy.sunken_share = 0.0;  // and nothing deeper shows through it
  const PickRanker ranker(RankingOptions{}, bin());
  EXPECT_EQ(ranker.rank({glossy}).candidates.size(), 1u);
  Face ring = glossy;
  ring.sunken_share = 0.2;  // the floor seen through it: a real hole
  const RankingSummary s = ranker.rank({ring});
  EXPECT_TRUE(s.candidates.empty());
  EXPECT_EQ(s.rejected.at("hollow"), 1);
  Face unread = glossy;
  unread.sunken_share.reset();  // the edge fit did not look: no benefit of the doubt
  EXPECT_TRUE(ranker.rank({unread}).candidates.empty());
}

TEST(DetectionJson, WritesTheSpecFieldsAndReadsThemBack) {
  DetectionResult result;
  BoxCandidate c;
  c.T_base_face.translation() = Eigen::Vector3d(0.5, -0.1, 0.2);
  c.T_base_face.linear() = Eigen::AngleAxisd(deg_to_rad(170.0), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  c.face_length_m = 0.3;
  c.face_width_m = 0.2;
  c.height_m = 0.1;
  c.confidence = 0.8;
  c.mask_rgb_polygon = {{1, 2}, {3, 4}, {5, 6}};
  result.candidates = {c};
  result.timing_ms = {{"segmentation", 1.5}, {"fusion", 2.0}, {"total", 4.0}};
  result.termination = "ok";
  const std::string text = to_detection_json("000003", result, 0.0);
  const auto j = nlohmann::json::parse(text);
  EXPECT_EQ(j["format"], "binpick-detections/1");
  EXPECT_EQ(j["frame"], "000003");
  EXPECT_DOUBLE_EQ(j["timing_ms"]["total"].get<double>(), 4.0);
  EXPECT_DOUBLE_EQ(j["timing_ms"]["fusion"].get<double>(), 2.0);
  const auto& d = j["detections"][0];
  EXPECT_EQ(d["rank"], 0);
  EXPECT_NEAR(d["position_mm"][0].get<double>(), 500.0, 1e-9);
  EXPECT_NEAR(d["face_size_mm"][0].get<double>(), 300.0, 1e-9);
  // Tool z points into the face (down) and the yaw is turned to within 90 deg of 0:
  // the face's x at 170 deg becomes the tool's x at -10 deg.
  EXPECT_GE(d["quaternion_wxyz"][0].get<double>(), 0.0);
  EXPECT_NEAR(d["euler_zyx_deg"][0].get<double>(), -10.0, 1e-6);
  EXPECT_NEAR(std::abs(d["euler_zyx_deg"][2].get<double>()), 180.0, 1e-6);
  const auto back = candidates_from_detection_json(text, "test.json");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_NEAR((back[0].T_base_face.translation() - c.T_base_face.translation()).norm(), 0.0, 1e-9);
  EXPECT_NEAR(back[0].face_width_m, 0.2, 1e-9);
  EXPECT_EQ(back[0].mask_rgb_polygon.size(), 3u);
  EXPECT_THROW(candidates_from_detection_json("{\"format\": \"other\"}", "bad.json"), std::runtime_error);
}

}  // namespace
}  // namespace binpick::vision
