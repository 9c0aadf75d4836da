#pragma once
// Helpers shared by the segmenters (not part of the public contract).

#include <string>
#include <utility>
#include <vector>

#include "../lap_timer.hpp"
#include <opencv2/core.hpp>

#include "binpick/vision/segmentation.hpp"

namespace binpick::vision::detail {

/// The ROI clipped to the image; the whole image when `roi` is empty.
cv::Rect clip_roi(const cv::Rect& roi, const cv::Size& image_size);

/// Fills result.labels (CV_32SC1, `image_size`) from the polygons: parents
/// first, so a child's pixels belong to the child.
void paint_labels(SegmentationResult& result, const cv::Size& image_size);

}  // namespace binpick::vision::detail
