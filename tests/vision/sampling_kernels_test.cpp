// The vectorised kernels of the seam search and the edge fit against plain loops: the
// universal-intrinsic paths must give the very values of the scalar code, tails and the
// image's last columns included.

#include <array>
#include <cstdint>
#include <vector>

#include "image_sampling.hpp"
#include "shifted_rows.hpp"
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

namespace binpick::vision {
namespace {

using detail::add_shifted_row;
using detail::add_shifted_rows_between;
using detail::blend_pixels;
using detail::colour_at;

TEST(ColourAt, IsTheScalarBlendBitForBitEverywhereOnTheImage) {
  cv::Mat bgr(7, 9, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(bgr, cv::RNG::UNIFORM, 0, 256);
  int compared = 0;
  for (int k = 0; k < 4000; ++k) {
    // Positions up to the last column and row that have a neighbour to blend with.
    const cv::Point2d uv(rng.uniform(0.0, bgr.cols - 1.0), rng.uniform(0.0, bgr.rows - 1.0));
    std::array<float, 3> vectorised{};
    ASSERT_TRUE(colour_at(bgr, uv, vectorised)) << uv;
    const int u0 = static_cast<int>(uv.x), v0 = static_cast<int>(uv.y);
    std::array<float, 3> scalar{};
    blend_pixels(bgr.ptr<cv::Vec3b>(v0) + u0, bgr.ptr<cv::Vec3b>(v0 + 1) + u0, static_cast<float>(uv.x - u0),
                 static_cast<float>(uv.y - v0), scalar);
    for (std::size_t ch = 0; ch < 3; ++ch) EXPECT_EQ(vectorised[ch], scalar[ch]) << uv << " channel " << ch;
    ++compared;
  }
  EXPECT_EQ(compared, 4000);
  // On a pixel the blend is that pixel; the last pixels of the last row are read without the
  // four-byte loads (they would run past the image).
  std::array<float, 3> at_pixel{};
  ASSERT_TRUE(colour_at(bgr, cv::Point2d(7.0, 5.0), at_pixel));
  for (int ch = 0; ch < 3; ++ch) EXPECT_EQ(at_pixel[static_cast<std::size_t>(ch)], bgr.at<cv::Vec3b>(5, 7)[ch]);
  std::array<float, 3> unused{};
  EXPECT_FALSE(colour_at(bgr, cv::Point2d(-0.01, 2.0), unused));
  EXPECT_FALSE(colour_at(bgr, cv::Point2d(8.0, 2.0), unused));  // no column right of it to blend with
  EXPECT_FALSE(colour_at(bgr, cv::Point2d(2.0, 6.0), unused));
}

TEST(ShiftedRows, AddWhatAPlainLoopAddsForEveryShiftAndLength) {
  cv::RNG rng(11);
  for (int length = 0; length <= 13; ++length) {
    for (int shift = -4; shift <= 4; ++shift) {
      // values[k + shift] must exist for k in [lo, hi): rows of length + 8 with the range inside.
      const int lo = 4, hi = lo + length;
      std::vector<double> values(static_cast<std::size_t>(hi + 8)), upper(values.size()), lower(values.size());
      std::vector<int> flags(values.size()), upper_flags(values.size()), lower_flags(values.size());
      for (std::size_t i = 0; i < values.size(); ++i) {
        values[i] = rng.uniform(-10.0, 10.0);
        lower[i] = rng.uniform(0.0, 50.0);
        upper[i] = lower[i] + rng.uniform(0.0, 50.0);
        flags[i] = rng.uniform(0, 2);
        lower_flags[i] = rng.uniform(0, 5);
        upper_flags[i] = lower_flags[i] + rng.uniform(0, 5);
      }
      std::vector<double> sums(values.size()), expected_sums(values.size());
      std::vector<int> counts(values.size()), expected_counts(values.size());
      for (std::size_t i = 0; i < sums.size(); ++i) {
        sums[i] = expected_sums[i] = rng.uniform(0.0, 1.0);
        counts[i] = expected_counts[i] = rng.uniform(0, 3);
      }
      add_shifted_row(values.data(), flags.data(), shift, lo, hi, sums.data(), counts.data());
      add_shifted_rows_between(upper.data(), lower.data(), upper_flags.data(), lower_flags.data(), shift, lo, hi,
                               sums.data(), counts.data());
      for (int k = lo; k < hi; ++k) {
        const auto i = static_cast<std::size_t>(k), j = static_cast<std::size_t>(k + shift);
        expected_sums[i] += values[j];
        expected_sums[i] += upper[j] - lower[j];
        expected_counts[i] += flags[j];
        expected_counts[i] += upper_flags[j] - lower_flags[j];
      }
      // Outside [lo, hi) nothing changes; inside, the same additions in the same order.
      EXPECT_EQ(sums, expected_sums) << "length " << length << " shift " << shift;
      EXPECT_EQ(counts, expected_counts) << "length " << length << " shift " << shift;
    }
  }
}

}  // namespace
}  // namespace binpick::vision
