#pragma once
// Data-parallel loops on OpenCV's worker threads for the per-pixel and
// per-face stages. Each index writes only its own slots, so the result is the
// one of a plain loop, whatever the thread count.

#include <opencv2/core/utility.hpp>

namespace binpick::vision::detail {

/// Runs `job(i)` for i in [0, count).
template <class Job>
void for_each_index(int count, const Job& job) {
  if (count <= 0) return;
  cv::parallel_for_(cv::Range(0, count), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) job(i);
  });
}

}  // namespace binpick::vision::detail
