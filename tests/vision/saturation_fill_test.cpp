// Saturated patches of glossy faces rebuilt from the face's rim, and left
// alone where the rim does not show one face turned to the sensor.

#include <gtest/gtest.h>

#include "binpick/vision/organized.hpp"

namespace binpick::vision {
namespace {

constexpr int kWidth = 60, kHeight = 40;

CameraIntrinsics sensor() { return {kWidth, kHeight, 50.0, 50.0, 30.0, 20.0, {}}; }

// The floor 1.2 m away, a box top 1.0 m away over `top`; pixels in `saturated` read no depth and
// a saturated amplitude.
struct Frame {
  cv::Mat depth = cv::Mat(kHeight, kWidth, CV_32FC1, cv::Scalar(1.2f));
  cv::Mat amplitude = cv::Mat(kHeight, kWidth, CV_16UC1, cv::Scalar(400));

  Frame(cv::Rect top, cv::Rect saturated) {
    depth(top).setTo(1.0f);
    depth(saturated).setTo(0.0f);
    amplitude(saturated).setTo(3000);
  }
};

TEST(SaturationFiller, APatchInsideAGlossyTopIsFilledAtTheTopsDepth) {
  Frame frame(cv::Rect(20, 12, 20, 14), cv::Rect(25, 15, 10, 8));
  const int filled = SaturationFiller(SaturationFillOptions{}, sensor()).fill(frame.depth, frame.amplitude);
  EXPECT_EQ(filled, 80);
  for (int v = 15; v < 23; ++v) {
    for (int u = 25; u < 35; ++u) EXPECT_NEAR(frame.depth.at<float>(v, u), 1.0f, 1e-4f) << u << ", " << v;
  }
}

TEST(SaturationFiller, ATopSaturatedButForAnLShapedRimIsFilled) {
  // The top's valid rim only on two sides (left, bottom): the other sides see the floor.
  Frame frame(cv::Rect(20, 12, 20, 14), cv::Rect(23, 12, 17, 11));
  const int filled = SaturationFiller(SaturationFillOptions{}, sensor()).fill(frame.depth, frame.amplitude);
  EXPECT_EQ(filled, 17 * 11);
  EXPECT_NEAR(frame.depth.at<float>(16, 30), 1.0f, 1e-4f);
}

TEST(SaturationFiller, APatchBesideAHigherFaceOnOneSideIsLeftAlone) {
  // A patch on the floor beside a box: the nearest rim pixels are the box's edge, on one side only.
  // Filling from them would raise a phantom face over the floor; the patch is left to the hole filler.
  Frame frame(cv::Rect(20, 12, 20, 14), cv::Rect(40, 14, 6, 10));
  EXPECT_EQ(SaturationFiller(SaturationFillOptions{}, sensor()).fill(frame.depth, frame.amplitude), 0);
  EXPECT_EQ(frame.depth.at<float>(18, 43), 0.0f);
  SaturationFillOptions any_side;
  any_side.min_sectors = 1;
  EXPECT_EQ(SaturationFiller(any_side, sensor()).fill(frame.depth, frame.amplitude), 60);  // the rule decides
}

TEST(SaturationFiller, NothingWithoutAmplitudeOrWhenTheRimIsNotOneFace) {
  Frame frame(cv::Rect(20, 12, 20, 14), cv::Rect(25, 15, 10, 8));
  EXPECT_EQ(SaturationFiller(SaturationFillOptions{}, sensor()).fill(frame.depth, cv::Mat()), 0);
  // A rim that is half one face, half another 10 cm nearer, each on one side: no plane fits.
  Frame split(cv::Rect(0, 0, 30, kHeight), cv::Rect(25, 15, 10, 8));
  split.depth(cv::Rect(35, 0, 25, kHeight)).setTo(1.1f);
  SaturationFillOptions options;
  options.min_rim_share = 0.6;
  EXPECT_EQ(SaturationFiller(options, sensor()).fill(split.depth, split.amplitude), 0);
  EXPECT_EQ(split.depth.at<float>(18, 30), 0.0f);
}

TEST(SaturationFiller, ADarkDropoutIsNotSaturated) {
  Frame frame(cv::Rect(20, 12, 20, 14), cv::Rect(25, 15, 10, 8));
  frame.amplitude(cv::Rect(25, 15, 10, 8)).setTo(20);  // too weak a return, not too strong
  EXPECT_EQ(SaturationFiller(SaturationFillOptions{}, sensor()).fill(frame.depth, frame.amplitude), 0);
}

}  // namespace
}  // namespace binpick::vision
