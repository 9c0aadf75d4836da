// Averaging depth frames: noise down, lost pixels read from the other frames,
// outliers and frames of another shape left out.

#include "binpick/core/depth_average.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace binpick {
namespace {

DepthFrame flat_frame(std::uint16_t depth_mm, std::uint64_t stamp_ns = 0) {
  DepthFrame frame;
  frame.depth = cv::Mat(4, 6, CV_16UC1, cv::Scalar(depth_mm));
  frame.amplitude = cv::Mat(4, 6, CV_16UC1, cv::Scalar(1000));
  frame.stamp_ns = stamp_ns;
  return frame;
}

TEST(AverageDepthFrames, AveragesEachPixelAndKeepsTheFirstStamp) {
  const DepthFrame a = flat_frame(1200, 111);
  DepthFrame b = flat_frame(1204, 222);
  b.amplitude.setTo(3000);
  const DepthFrame out = average_depth_frames({a, b});
  EXPECT_EQ(out.depth.at<std::uint16_t>(2, 3), 1202);
  EXPECT_EQ(out.amplitude.at<std::uint16_t>(2, 3), 2000);
  EXPECT_EQ(out.stamp_ns, 111u);
  EXPECT_DOUBLE_EQ(out.depth_unit_m, 0.001);
}

TEST(AverageDepthFrames, FourNoisyFramesHalveTheNoise) {
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 10.0);  // 1 cm at 1.2 m
  std::vector<DepthFrame> frames;
  for (int k = 0; k < 4; ++k) {
    DepthFrame frame;
    frame.depth.create(100, 100, CV_16UC1);
    for (int v = 0; v < 100; ++v) {
      for (int u = 0; u < 100; ++u) {
        frame.depth.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::lround(1200.0 + noise(rng)));
      }
    }
    frames.push_back(frame);
  }
  const DepthFrame out = average_depth_frames(frames);
  double single = 0.0, averaged = 0.0;
  for (int v = 0; v < 100; ++v) {
    for (int u = 0; u < 100; ++u) {
      single += std::pow(frames[0].depth.at<std::uint16_t>(v, u) - 1200.0, 2);
      averaged += std::pow(out.depth.at<std::uint16_t>(v, u) - 1200.0, 2);
    }
  }
  EXPECT_NEAR(std::sqrt(averaged / single), 0.5, 0.05);
  EXPECT_TRUE(out.amplitude.empty());  // none of the frames had one
}

TEST(AverageDepthFrames, APixelReadInHalfTheFramesIsKeptAndInFewerIsDropped) {
  std::vector<DepthFrame> frames{flat_frame(1000), flat_frame(1000), flat_frame(1000), flat_frame(1000)};
  frames[0].depth.at<std::uint16_t>(0, 0) = 0;  // lost in 1 of 4
  frames[1].depth.at<std::uint16_t>(0, 0) = 0;  // and in 2 of 4: still read in half
  for (int k = 0; k < 3; ++k) frames[static_cast<std::size_t>(k)].depth.at<std::uint16_t>(1, 1) = 0;  // 1 of 4
  const DepthFrame out = average_depth_frames(frames);
  EXPECT_EQ(out.depth.at<std::uint16_t>(0, 0), 1000);
  EXPECT_EQ(out.depth.at<std::uint16_t>(1, 1), 0);
}

TEST(AverageDepthFrames, AReadingFarFromTheMedianIsLeftOut) {
  std::vector<DepthFrame> frames{flat_frame(1000), flat_frame(1002), flat_frame(1004), flat_frame(1400)};
  const DepthFrame out = average_depth_frames(frames);
  EXPECT_EQ(out.depth.at<std::uint16_t>(3, 5), 1002);
}

TEST(AverageDepthFrames, FramesOfAnotherSizeOrUnitAreLeftOut) {
  DepthFrame other_size = flat_frame(2000);
  other_size.depth = cv::Mat(8, 6, CV_16UC1, cv::Scalar(2000));
  DepthFrame other_unit = flat_frame(2000);
  other_unit.depth_unit_m = 0.0001;
  const DepthFrame out = average_depth_frames({flat_frame(1000), other_size, other_unit});
  EXPECT_EQ(out.depth.at<std::uint16_t>(0, 0), 1000);
  EXPECT_EQ(out.depth.size(), cv::Size(6, 4));
  EXPECT_TRUE(average_depth_frames({}).depth.empty());
}

}  // namespace
}  // namespace binpick
