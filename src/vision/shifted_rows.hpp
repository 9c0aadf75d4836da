#pragma once
// The inner loops of the straight-line searches (seam search, edge fit): a line is scored at one
// slope by adding each sample line's row, shifted by that line's offset, into per-position
// totals. Rows are added whole so that the additions vectorise.

#include <opencv2/core/hal/intrin.hpp>

namespace binpick::vision::detail {

/// sums[k] += values[k + shift] and counts[k] += flags[k + shift] for k in [lo, hi).
inline void add_shifted_row(const double* values, const int* flags, int shift, int lo, int hi, double* sums,
                            int* counts) {
  int k = lo;
#if CV_SIMD128_64F
  for (; k + cv::v_float64x2::nlanes <= hi; k += cv::v_float64x2::nlanes) {
    cv::v_store(sums + k, cv::v_load(sums + k) + cv::v_load(values + k + shift));
  }
#endif
  for (; k < hi; ++k) sums[k] += values[k + shift];
  k = lo;
#if CV_SIMD128
  for (; k + cv::v_int32x4::nlanes <= hi; k += cv::v_int32x4::nlanes) {
    cv::v_store(counts + k, cv::v_load(counts + k) + cv::v_load(flags + k + shift));
  }
#endif
  for (; k < hi; ++k) counts[k] += flags[k + shift];
}

/// As add_shifted_row, of the difference of two rows of prefix sums over sample lines: the lines
/// between them, all at one shift, added at once.
inline void add_shifted_rows_between(const double* upper, const double* lower, const int* upper_flags,
                                     const int* lower_flags, int shift, int lo, int hi, double* sums, int* counts) {
  int k = lo;
#if CV_SIMD128_64F
  for (; k + cv::v_float64x2::nlanes <= hi; k += cv::v_float64x2::nlanes) {
    cv::v_store(sums + k, cv::v_load(sums + k) + (cv::v_load(upper + k + shift) - cv::v_load(lower + k + shift)));
  }
#endif
  for (; k < hi; ++k) sums[k] += upper[k + shift] - lower[k + shift];
  k = lo;
#if CV_SIMD128
  for (; k + cv::v_int32x4::nlanes <= hi; k += cv::v_int32x4::nlanes) {
    cv::v_store(counts + k,
                cv::v_load(counts + k) + (cv::v_load(upper_flags + k + shift) - cv::v_load(lower_flags + k + shift)));
  }
#endif
  for (; k < hi; ++k) counts[k] += upper_flags[k + shift] - lower_flags[k + shift];
}

}  // namespace binpick::vision::detail
