// The depth smoother's sigma follows the frame's own noise: the estimate from
// row second differences, its clamping, and the edge a tighter sigma keeps.

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "binpick/vision/organized.hpp"

namespace binpick::vision {
namespace {

// A plane tilted along the rows (5 mm a pixel) at 1.2 m with Gaussian noise; every 7th row
// has a 10 cm step (an edge the estimate must leave out) and a hole of no readings.
cv::Mat noisy_plane(double sigma_m, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<float> noise(0.0f, static_cast<float>(sigma_m));
  cv::Mat depth(172, 224, CV_32FC1);
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      const float step = (v % 7 == 0 && u >= 100) ? 0.1f : 0.0f;
      depth.at<float>(v, u) = 1.2f + 0.005f * static_cast<float>(u) + step + noise(random);
    }
  }
  depth(cv::Rect(50, 50, 30, 20)).setTo(0.0f);
  return depth;
}

TEST(EstimateDepthNoise, RecoversTheSigmaOfANoisyTiltedPlane) {
  for (const double sigma : {0.002, 0.007, 0.013}) {
    EXPECT_NEAR(estimate_depth_noise_m(noisy_plane(sigma, 7)), sigma, 0.1 * sigma) << sigma;
  }
}

// The estimate's median, found through a histogram, is the one of all residuals sorted.
TEST(EstimateDepthNoise, IsExactlyTheMedianOfAllResiduals) {
  for (const unsigned seed : {1u, 2u, 3u}) {
    const cv::Mat depth = noisy_plane(0.001 * seed, seed);
    std::vector<float> residuals;
    for (int v = 0; v < depth.rows; ++v) {
      for (int u = 1; u + 1 < depth.cols; ++u) {
        const float a = depth.at<float>(v, u - 1), b = depth.at<float>(v, u), c = depth.at<float>(v, u + 1);
        if (!(a > 0.0f && b > 0.0f && c > 0.0f)) continue;
        const float residual = std::abs(b - 0.5f * (a + c));
        if (residual < 0.05f) residuals.push_back(residual);
      }
    }
    std::sort(residuals.begin(), residuals.end());
    const double expected = 1.4826 * static_cast<double>(residuals[residuals.size() / 2]) / std::sqrt(1.5);
    EXPECT_DOUBLE_EQ(estimate_depth_noise_m(depth), expected) << seed;
  }
}

TEST(EstimateDepthNoise, ZeroWithoutEnoughReadings) {
  EXPECT_EQ(estimate_depth_noise_m(cv::Mat()), 0.0);
  EXPECT_EQ(estimate_depth_noise_m(cv::Mat(172, 224, CV_32FC1, cv::Scalar(0.0f))), 0.0);
  EXPECT_EQ(estimate_depth_noise_m(cv::Mat(2, 224, CV_32FC1, cv::Scalar(0.0f))), 0.0);
}

TEST(DepthSmoother, SigmaFollowsTheNoiseWithinItsBounds) {
  const DepthSmoothingOptions defaults;  // noise_factor x noise, 3 mm .. 30 mm
  const DepthSmoother adaptive(defaults);
  EXPECT_NEAR(adaptive.sigma_depth_for(noisy_plane(0.007, 3)), defaults.noise_factor * 0.007, 0.002);
  EXPECT_DOUBLE_EQ(adaptive.sigma_depth_for(noisy_plane(0.02, 3)), 0.03);
  EXPECT_DOUBLE_EQ(adaptive.sigma_depth_for(noisy_plane(0.0002, 3)), 0.003);
  EXPECT_DOUBLE_EQ(adaptive.sigma_depth_for(cv::Mat(172, 224, CV_32FC1, cv::Scalar(0.0f))), 0.03);

  DepthSmoothingOptions fixed;
  fixed.noise_factor = 0.0;
  EXPECT_DOUBLE_EQ(DepthSmoother(fixed).sigma_depth_for(noisy_plane(0.007, 3)), fixed.sigma_depth_m);
}

// A thin box's 18 mm step on a box below, in a frame of 7 mm noise: the fixed 30 mm sigma
// spreads the step into a ramp (about 7 mm between the pixels either side), the adaptive one
// (about 13 mm) keeps more than 10 mm of it there: more than the 8 mm a pixel may lie off its
// region's plane.
TEST(DepthSmoother, TheAdaptiveSigmaKeepsAThinBoxsStep) {
  std::mt19937 random(11);
  std::normal_distribution<float> noise(0.0f, 0.007f);
  cv::Mat depth(172, 224, CV_32FC1);
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) depth.at<float>(v, u) = (u < 112 ? 1.0f : 1.018f) + noise(random);
  }
  DepthSmoothingOptions fixed;
  fixed.noise_factor = 0.0;
  const cv::Mat blurred = DepthSmoother(fixed).smooth(depth);
  const cv::Mat kept = DepthSmoother(DepthSmoothingOptions{}).smooth(depth);
  // The mean step between the columns either side of the edge, over all rows.
  const auto step_at_edge = [](const cv::Mat& smoothed) {
    return cv::mean(smoothed.col(112))[0] - cv::mean(smoothed.col(111))[0];
  };
  EXPECT_LT(step_at_edge(blurred), 0.0085);
  EXPECT_GT(step_at_edge(kept), 0.0100);
  // Pixels without a reading stay without one.
  depth(cv::Rect(10, 10, 5, 5)).setTo(0.0f);
  EXPECT_EQ(DepthSmoother(DepthSmoothingOptions{}).smooth(depth).at<float>(12, 12), 0.0f);
}

}  // namespace
}  // namespace binpick::vision
