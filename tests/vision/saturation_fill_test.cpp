// Saturated patches of glossy faces rebuilt from the face's rim, and left
// alone where the rim does not show one face turned to the sensor.

#include <cstdint>

#include <gtest/gtest.h>

#include "binpick/vision/organized.hpp"

namespace binpick::vision {
namespace {

constexpr int kWidth = 60, kHeight = 40;

CameraIntrinsics sensor() { return {kWidth, kHeight, 50.0, 50.0, 30.0, 20.0, {}}; }

// The sensor looks straight down: the bin floor's normal is its optical axis.
SaturationFiller filler(const SaturationFillOptions& options = {}) {
  return SaturationFiller(options, sensor(), Eigen::Vector3d::UnitZ());
}

// The floor 1.2 m away, a box top 1.0 m away over `top`; pixels in `saturated` read no depth and
// a saturated amplitude.
struct Frame {
  cv::Mat depth = cv::Mat(kHeight, kWidth, CV_32FC1, cv::Scalar(1.2f));
  cv::Mat amplitude = cv::Mat(kHeight, kWidth, CV_16UC1, cv::Scalar(400));

  cv::Rect saturated;

  Frame(cv::Rect top, cv::Rect saturated_px) : saturated(saturated_px) {
    depth(top).setTo(1.0f);
    depth(saturated).setTo(0.0f);
    amplitude(saturated).setTo(3000);
  }

  /// A box top `z` metres away under everything else in `area`: the floor there is raised to it.
  void box_below(cv::Rect area, float z) {
    cv::Mat below = depth(area);
    below.setTo(z, below > 1.1f);
  }

  /// Gaussian range noise on every reading; the saturated pixels still read none.
  void add_noise(std::uint64_t seed, double sigma_m) {
    cv::Mat noise(depth.size(), CV_32FC1);
    cv::RNG(seed).fill(noise, cv::RNG::NORMAL, 0.0, sigma_m);
    depth += noise;
    depth(saturated).setTo(0.0f);
  }
};

// A level top saturates around the point straight below the sensor (its highlight is centred where
// the normal points at the sensor): here the principal point (30, 20).
TEST(SaturationFiller, APatchInsideAGlossyTopIsFilledAtTheTopsDepth) {
  Frame frame(cv::Rect(20, 12, 20, 14), cv::Rect(25, 16, 11, 9));
  const int filled = filler().fill(frame.depth, frame.amplitude);
  EXPECT_EQ(filled, 99);
  for (int v = 16; v < 25; ++v) {
    for (int u = 25; u < 36; ++u) EXPECT_NEAR(frame.depth.at<float>(v, u), 1.0f, 3e-4f) << u << ", " << v;
  }
}

TEST(SaturationFiller, ATopSaturatedButForAnLShapedRimIsFilled) {
  // The top's valid rim only on two sides (left, bottom): the other sides see the floor.
  Frame frame(cv::Rect(20, 12, 20, 14), cv::Rect(23, 12, 17, 11));
  EXPECT_EQ(filler().fill(frame.depth, frame.amplitude), 17 * 11);
  for (const cv::Point corner : {cv::Point(23, 12), cv::Point(39, 12), cv::Point(23, 22), cv::Point(39, 22)}) {
    EXPECT_NEAR(frame.depth.at<float>(corner), 1.0f, 1e-4f) << corner;
  }
}

TEST(SaturationFiller, WithoutTheBinTheFaceIsSquareToThePatchsCentralRay) {
  // The same clipped patch, centred 3 px (3.4 deg) from the principal point: a face saturates only
  // within its specular lobe of facing the sensor, so square to that ray is a few degrees off.
  Frame frame(cv::Rect(20, 12, 20, 14), cv::Rect(23, 12, 17, 11));
  EXPECT_EQ(SaturationFiller(SaturationFillOptions{}, sensor()).fill(frame.depth, frame.amplitude), 17 * 11);
  EXPECT_NEAR(frame.depth.at<float>(17, 31), 1.0f, 0.01f);
  EXPECT_NEAR(frame.depth.at<float>(12, 39), 1.0f, 0.02f);
}

TEST(SaturationFiller, ASmallGlossyTopOnABoxIsFilledAtItsOwnLevelNotTheBoxBelow) {
  // A small top 1.0 m away, saturated but for a one-pixel ring, lies on a larger box 25 mm lower:
  // half the two-pixel rim sees the box below, so the rim's median is that box's level.
  Frame frame(cv::Rect(22, 14, 14, 10), cv::Rect(23, 15, 12, 8));
  frame.box_below(cv::Rect(10, 5, 40, 30), 1.025f);
  frame.add_noise(7, 0.003);
  cv::Mat by_median = frame.depth.clone();
  EXPECT_EQ(filler().fill(frame.depth, frame.amplitude), 12 * 8);
  EXPECT_NEAR(frame.depth.at<float>(19, 29), 1.0f, 0.002f);
  SaturationFillOptions median;
  median.nearest_level = false;
  EXPECT_EQ(filler(median).fill(by_median, frame.amplitude), 12 * 8);
  EXPECT_GT(by_median.at<float>(19, 29), 1.015f);  // what the option is for
}

TEST(SaturationFiller, AThinGlossyTopOverhangingTheBoxBelowIsFilledAtItsMargin) {
  // A thin top 1.0 m away lies on a box 25 mm lower and overhangs it on the left. It saturates but
  // for a two-pixel margin there, with the floor beyond; on its other sides the rim sees the box
  // below (and the floor where the top overhangs it).
  Frame frame(cv::Rect(18, 13, 22, 14), cv::Rect(20, 13, 20, 14));
  frame.box_below(cv::Rect(25, 5, 30, 30), 1.025f);
  frame.add_noise(11, 0.003);
  cv::Mat without = frame.depth.clone();
  EXPECT_EQ(filler().fill(frame.depth, frame.amplitude), 20 * 14);
  EXPECT_NEAR(frame.depth.at<float>(20, 30), 1.0f, 0.003f);
  // Without the margin probe the margin holds too few sides: the box below's level is filled in.
  SaturationFillOptions no_probe;
  no_probe.margin_probe_px = 0;
  EXPECT_EQ(filler(no_probe).fill(without, frame.amplitude), 20 * 14);
  EXPECT_GT(without.at<float>(20, 30), 1.015f);
}

TEST(SaturationFiller, AGlossyTopLyingAcrossABoxIsFilledFromItsMarginOnOneSide) {
  // A glossy top 1.0 m away saturates but for a one-pixel margin along its far side, with the floor
  // beyond. Its left end lies on a box 70 mm lower that goes on beyond it; elsewhere the rim sees the
  // floor. No plane holds the rim all round; the margin gives the top's level, and the patch no longer
  // stays a hole beside the box below, which looked free.
  Frame frame(cv::Rect(20, 13, 20, 13), cv::Rect(20, 14, 20, 12));
  frame.box_below(cv::Rect(4, 8, 24, 24), 1.07f);
  frame.add_noise(13, 0.003);
  cv::Mat without = frame.depth.clone();
  EXPECT_EQ(filler().fill(frame.depth, frame.amplitude), 20 * 12);
  EXPECT_NEAR(frame.depth.at<float>(20, 24), 1.0f, 0.004f);
  EXPECT_NEAR(frame.depth.at<float>(24, 36), 1.0f, 0.004f);
  SaturationFillOptions all_round_only;
  all_round_only.margin_alone = false;
  EXPECT_EQ(filler(all_round_only).fill(without, frame.amplitude), 0);
}

TEST(SaturationFiller, AGlossyBoxSaturatedToItsEdgesOnAGlossyTopIsFilledAtItsOwnLevel) {
  // A glossy box 80 mm high lies on a larger glossy top 1.08 m away and saturates to its edges: the
  // rim is the top below, all round, but for seven pixels along two of the box's sides that mix its
  // own top (1.0 m) with the face below. Beyond them the depth drops to that face.
  Frame frame(cv::Rect(16, 10, 28, 20), cv::Rect(20, 13, 20, 14));
  frame.depth(cv::Rect(16, 10, 28, 20)).setTo(1.08f);
  frame.add_noise(17, 0.003);
  const float mixed[] = {1.0f, 1.002f, 1.01f, 1.02f, 1.03f, 1.015f, 1.005f};
  const cv::Point edge[] = {{22, 12}, {26, 12}, {30, 12}, {34, 12}, {40, 16}, {40, 20}, {40, 24}};
  for (std::size_t k = 0; k < 7; ++k) frame.depth.at<float>(edge[k]) = mixed[k];
  cv::Mat without = frame.depth.clone();
  EXPECT_EQ(filler().fill(frame.depth, frame.amplitude), 20 * 14);
  EXPECT_NEAR(frame.depth.at<float>(20, 30), 1.0f, 0.004f);
  SaturationFillOptions below_only;
  below_only.min_higher_margin_px = 0;
  EXPECT_EQ(filler(below_only).fill(without, frame.amplitude), 20 * 14);
  EXPECT_NEAR(without.at<float>(20, 30), 1.08f, 0.004f);
}

TEST(SaturationFiller, AHigherNeighbourBesideAGlossyTopIsNotItsMargin) {
  // A glossy top 1.02 m away, its patch's rim on the right the edge of a box 20 mm higher that goes
  // on beyond it: the nearest level, on one side, but not where the depth drops away.
  Frame frame(cv::Rect(12, 10, 22, 20), cv::Rect(14, 12, 19, 16));
  frame.depth(cv::Rect(12, 10, 22, 20)).setTo(1.02f);
  frame.depth(cv::Rect(33, 14, 20, 12)).setTo(1.0f);
  frame.add_noise(5, 0.004);
  EXPECT_EQ(filler().fill(frame.depth, frame.amplitude), 19 * 16);
  EXPECT_NEAR(frame.depth.at<float>(20, 22), 1.02f, 0.006f);
}

TEST(SaturationFiller, AGlossyTopSaturatedRoundABoxLyingOnItIsFilledAtItsMargin) {
  // A glossy top 1.05 m away saturates but for a two-pixel margin, with the floor beyond, and round
  // a box lying on its middle 50 mm higher: the box's edge is the rim's nearest level, all round
  // the patch's centre, but inside the patch; outside it the margin holds the top's level.
  const cv::Rect top(14, 8, 32, 24), on_it(24, 14, 12, 12);
  Frame frame(top, cv::Rect(16, 10, 28, 20));
  frame.depth(top).setTo(1.05f);
  frame.depth(on_it).setTo(1.0f);
  frame.amplitude(on_it).setTo(400);
  frame.saturated = cv::Rect();  // the upper box reads; the ring round it does not
  frame.add_noise(13, 0.003);
  frame.depth.setTo(0.0f, frame.amplitude > 1000);
  cv::Mat round_box = frame.depth.clone();
  EXPECT_EQ(filler().fill(frame.depth, frame.amplitude), 28 * 20 - 12 * 12);
  EXPECT_NEAR(frame.depth.at<float>(12, 20), 1.05f, 0.004f);
  EXPECT_NEAR(frame.depth.at<float>(27, 40), 1.05f, 0.004f);
  // Read as a margin only by the plain share, the upper box's level is filled in.
  SaturationFillOptions plain;
  plain.enclosed_margin_share = 1.01;
  EXPECT_EQ(filler(plain).fill(round_box, frame.amplitude), 28 * 20 - 12 * 12);
  EXPECT_NEAR(round_box.at<float>(12, 20), 1.0f, 0.004f);
}

TEST(SaturationFiller, AGlossyTopSaturatedToItsEdgesRoundALabelIsFilledAtTheLabel) {
  // The same top 1.0 m away saturates out to its edges but for a matte label: outside the patch is
  // the floor, which goes on, so the label's level, inside the patch, is the top's.
  const cv::Rect top(14, 8, 32, 24), label(22, 12, 16, 14);
  Frame frame(top, top);
  frame.depth(label).setTo(1.0f);
  frame.amplitude(label).setTo(400);
  frame.saturated = cv::Rect();  // the label reads; the top round it does not
  frame.add_noise(17, 0.003);
  frame.depth.setTo(0.0f, frame.amplitude > 1000);
  EXPECT_EQ(filler().fill(frame.depth, frame.amplitude), 32 * 24 - 16 * 14);
  EXPECT_NEAR(frame.depth.at<float>(10, 16), 1.0f, 0.004f);
}

TEST(SaturationFiller, APatchBesideAHigherFaceOnOneSideIsLeftAlone) {
  // A patch on the floor beside a box: the nearest rim pixels are the box's edge, on one side only.
  // Filling from them would raise a phantom face over the floor; the patch is left to the hole filler.
  Frame frame(cv::Rect(20, 12, 20, 14), cv::Rect(40, 14, 6, 10));
  EXPECT_EQ(filler().fill(frame.depth, frame.amplitude), 0);
  EXPECT_EQ(frame.depth.at<float>(18, 43), 0.0f);
  SaturationFillOptions any_side;
  any_side.min_sectors = 1;
  EXPECT_EQ(filler(any_side).fill(frame.depth, frame.amplitude), 60);  // the rule decides
}

TEST(SaturationFiller, NothingWithoutAmplitudeOrWhenTheRimIsNotOneFace) {
  Frame frame(cv::Rect(20, 12, 20, 14), cv::Rect(25, 15, 10, 8));
  EXPECT_EQ(filler().fill(frame.depth, cv::Mat()), 0);
  // A rim that is half one face, half another 10 cm nearer, each on one side: no plane fits.
  Frame split(cv::Rect(0, 0, 30, kHeight), cv::Rect(25, 15, 10, 8));
  split.depth(cv::Rect(35, 0, 25, kHeight)).setTo(1.1f);
  SaturationFillOptions options;
  options.min_rim_share = 0.6;
  EXPECT_EQ(filler(options).fill(split.depth, split.amplitude), 0);
  EXPECT_EQ(split.depth.at<float>(18, 30), 0.0f);
}

TEST(SaturationFiller, ADarkDropoutIsNotSaturated) {
  Frame frame(cv::Rect(20, 12, 20, 14), cv::Rect(25, 15, 10, 8));
  frame.amplitude(cv::Rect(25, 15, 10, 8)).setTo(20);  // too weak a return, not too strong
  EXPECT_EQ(filler().fill(frame.depth, frame.amplitude), 0);
}

}  // namespace
}  // namespace binpick::vision
