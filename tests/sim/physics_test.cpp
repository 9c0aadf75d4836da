#include <cmath>

#include "sim_test_support.hpp"
#include <gtest/gtest.h>

#include "binpick/sim/world.hpp"

namespace binpick::sim {
namespace {

using testing::noiseless;
using testing::upright_box;

double top_tilt_deg(const recording::TruthBox& box) {
  return rad_to_deg(std::acos(std::clamp(recording::top_face(box).T_base_face.linear()(2, 2), -1.0, 1.0)));
}

struct Arrangement {
  const char* name;
  int boxes;
};

class EveryArrangement : public ::testing::TestWithParam<Arrangement> {};

TEST_P(EveryArrangement, BoxesNeitherInterpenetrateNorFloat) {
  for (int seed = 0; seed < 12; ++seed) {
    const SimOptions options = testing::scene(GetParam().name, GetParam().boxes, seed);
    const World world(options);
    ASSERT_GT(world.item_count(), 0) << "seed " << seed;
    EXPECT_LE(world.max_interpenetration(), 1e-4) << GetParam().name << " seed " << seed;
    EXPECT_LE(world.max_floating(), 1e-3) << GetParam().name << " seed " << seed;
  }
}

INSTANTIATE_TEST_SUITE_P(Physics, EveryArrangement,
                         ::testing::Values(Arrangement{"single", 1}, Arrangement{"adjacent", 6},
                                           Arrangement{"stacked", 4}, Arrangement{"tilted", 6},
                                           Arrangement{"cluttered", 25}, Arrangement{"plate", 1}),
                         [](const ::testing::TestParamInfo<Arrangement>& param) { return param.param.name; });

TEST(Physics, ClutteredScenesBuildLayers) {
  int deepest = 0;
  for (int seed = 0; seed < 8; ++seed) {
    const SimOptions options = testing::scene("cluttered", 25, seed);
    const World world(options);
    EXPECT_GE(world.item_count(), 12) << "seed " << seed;
    const recording::FrameTruth truth = world.truth();
    for (const auto& box : truth.boxes) {
      int layer = 0;
      for (const auto* b = &box; !b->rests_on.empty() && layer < 10; ++layer) {
        const int below = b->rests_on.front();
        b = &*std::find_if(truth.boxes.begin(), truth.boxes.end(), [&](const auto& t) { return t.id == below; });
      }
      deepest = std::max(deepest, layer);
      EXPECT_LE(layer, options.scene.max_layers - 1);
    }
  }
  EXPECT_GE(deepest, 1);
}

TEST(Physics, AdjacentBoxesAreTheSameSizeWithSmallGaps) {
  const SimOptions options = testing::scene("adjacent", 4, 5);
  const World world(options);
  ASSERT_EQ(world.item_count(), 4);
  for (const Box& box : world.boxes()) EXPECT_EQ(box.size, world.boxes().front().size);
  // Nearest neighbour gap between footprints, along the grid: 0..3 mm.
  const Box& a = world.boxes()[0];
  const Box& b = world.boxes()[1];
  const double centre_distance = (a.T_bin_box.translation() - b.T_bin_box.translation()).norm();
  EXPECT_GE(centre_distance - a.size.x(), -1e-6);
  EXPECT_LE(centre_distance - a.size.x(), 0.0031);
}

TEST(Physics, TiltedBoxesLeanBetween10And45Degrees) {
  int leaning = 0;
  for (int seed = 0; seed < 10; ++seed) {
    const SimOptions options = testing::scene("tilted", 4, seed);
    const World world(options);
    const recording::FrameTruth truth = world.truth();
    for (const Box& box : world.boxes()) {
      if (!box.leaning) continue;
      ++leaning;
      const auto found =
          std::find_if(truth.boxes.begin(), truth.boxes.end(), [&](const auto& t) { return t.id == box.id; });
      const double tilt = top_tilt_deg(*found);
      EXPECT_GE(tilt, 10.0 - 1e-6) << "seed " << seed;
      EXPECT_LE(tilt, 45.0 + 1e-6) << "seed " << seed;
    }
  }
  EXPECT_GE(leaning, 10);
}

TEST(Physics, ThePlateTakesItsNineOrientations) {
  for (int orientation = 0; orientation < 9; ++orientation) {
    SimOptions options;
    options.scene.arrangement = "plate";
    options.scene.plate_orientation = orientation;
    const World world(options);
    const recording::FrameTruth truth = world.truth();
    ASSERT_EQ(truth.boxes.size(), 1u);
    const Eigen::Vector3d normal = recording::top_face(truth.boxes[0]).T_base_face.linear().col(2);
    const double roll = (orientation % 3 - 1) * 20.0;
    const double pitch = (orientation / 3 - 1) * 20.0;
    const Eigen::Vector3d expected = rotation_from_euler_zyx({0.0, deg_to_rad(pitch), deg_to_rad(roll)}).col(2);
    EXPECT_NEAR((normal - expected).norm(), 0.0, 1e-9) << orientation;
    EXPECT_LE(world.max_interpenetration(), 1e-4);
  }
}

TEST(Settling, ABoxWhoseSupportIsTakenDropsToTheFloor) {
  std::vector<Box> boxes = {upright_box(1, {0.3, 0.2, 0.1}, {0.0, 0.0}),
                            upright_box(2, {0.15, 0.1, 0.05}, {0.02, 0.01}, 0.1)};
  World world(noiseless(), boxes);
  ASSERT_EQ(world.find(2)->rests_on, std::vector<int>{1});
  const SettleReport report = world.remove_box(1);
  EXPECT_EQ(report.moved, std::vector<int>{2});
  const Box* fallen = world.find(2);
  ASSERT_NE(fallen, nullptr);
  EXPECT_NEAR(fallen->T_bin_box.translation().z(), 0.025, 1e-9);
  EXPECT_NEAR(fallen->T_bin_box.translation().x(), 0.02, 1e-9);
  EXPECT_TRUE(fallen->rests_on.empty());
  EXPECT_LE(world.max_floating(), 1e-6);
}

TEST(Settling, ABoxThatStillHasSupportStays) {
  // Box 3 bridges boxes 1 and 2 with its centre over box 1.
  std::vector<Box> boxes = {upright_box(1, {0.2, 0.2, 0.1}, {-0.1, 0.0}), upright_box(2, {0.1, 0.2, 0.1}, {0.06, 0.0}),
                            upright_box(3, {0.16, 0.1, 0.05}, {-0.04, 0.0}, 0.1)};
  World world(noiseless(), boxes);
  ASSERT_EQ(world.find(3)->rests_on, (std::vector<int>{1, 2}));
  const SettleReport report = world.remove_box(2);
  EXPECT_TRUE(report.moved.empty());
  EXPECT_EQ(world.find(3)->rests_on, std::vector<int>{1});
}

TEST(Settling, ABoxThatLosesTheSupportUnderItsCentreTopples) {
  // Box 3's centre is over box 2; without box 2 it tips off box 1 and must end up resting stably.
  std::vector<Box> boxes = {upright_box(1, {0.2, 0.2, 0.1}, {-0.1, 0.0}), upright_box(2, {0.1, 0.2, 0.1}, {0.06, 0.0}),
                            upright_box(3, {0.16, 0.1, 0.05}, {0.04, 0.0}, 0.1)};
  World world(noiseless(), boxes);
  const SettleReport report = world.remove_box(2);
  EXPECT_EQ(report.moved, std::vector<int>{3});
  const Box* box = world.find(3);
  ASSERT_NE(box, nullptr);
  EXPECT_TRUE(box->rests_on.empty()) << "it slid off box 1 onto the floor";
  EXPECT_NEAR(box->T_bin_box.translation().z(), 0.025, 1e-9);
  EXPECT_LE(world.max_interpenetration(), 1e-4);
  EXPECT_LE(world.max_floating(), 1e-6);
}

TEST(Settling, ARampWhoseNeighbourIsPickedFallsFlat) {
  for (int seed = 0; seed < 20; ++seed) {
    const SimOptions options = testing::scene("tilted", 2, seed);
    World world(options);
    const auto ramp = std::find_if(world.boxes().begin(), world.boxes().end(),
                                   [](const Box& b) { return b.leaning && !b.rests_on.empty(); });
    if (ramp == world.boxes().end()) continue;
    const int id = ramp->id;
    const int prop = ramp->rests_on.front();
    world.remove_box(prop);
    const Box* fallen = world.find(id);
    ASSERT_NE(fallen, nullptr);
    EXPECT_FALSE(fallen->leaning);
    EXPECT_NEAR(fallen->T_bin_box.linear()(2, 2), 1.0, 1e-9);
    EXPECT_LE(world.max_interpenetration(), 1e-4);
    EXPECT_LE(world.max_floating(), 1e-6);
    return;
  }
  FAIL() << "no ramp in 20 seeds";
}

TEST(Settling, EmptyingACluttedBinByPerfectPicksStaysHonest) {
  const SimOptions options = testing::scene("cluttered", 20, 4);
  World world(options);
  int picks = 0;
  while (world.item_count() > 0 && picks < 40) {
    const recording::FrameTruth truth = world.truth();
    int chosen = -1;
    double highest = -1.0;
    for (const auto& box : truth.boxes) {
      const double z = recording::top_face(box).T_base_face.translation().z();
      if (recording::is_pickable(box, truth) && z > highest) {
        highest = z;
        chosen = box.id;
      }
    }
    ASSERT_GE(chosen, 0) << "nothing pickable with " << world.item_count() << " boxes left";
    const PickDecision decision = world.pick(world.ideal_pick(chosen));
    ASSERT_TRUE(decision.success()) << decision.reason;
    ++picks;
    EXPECT_LE(world.max_interpenetration(), 1e-4) << "after pick " << picks;
    EXPECT_LE(world.max_floating(), 1e-3) << "after pick " << picks;
  }
  EXPECT_EQ(world.item_count(), 0);
}

}  // namespace
}  // namespace binpick::sim
