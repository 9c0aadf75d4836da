#include "binpick/vision/paper_segmenter.hpp"

#include <algorithm>
#include <cstdint>
#include <functional>

#include "internal.hpp"
#include <opencv2/imgproc.hpp>

namespace binpick::vision {

namespace {

constexpr double kReferencePixels = 2048.0 * 1536.0;

/// Median of an 8-bit single-channel image, from its histogram.
double median_u8(const cv::Mat& gray) {
  int histogram[256] = {};
  for (int r = 0; r < gray.rows; ++r) {
    const auto* row = gray.ptr<std::uint8_t>(r);
    for (int c = 0; c < gray.cols; ++c) ++histogram[row[c]];
  }
  const long half = (static_cast<long>(gray.total()) + 1) / 2;
  long seen = 0;
  for (int v = 0; v < 256; ++v) {
    seen += histogram[v];
    if (seen >= half) return v;
  }
  return 255.0;
}

cv::Mat to_gray(const cv::Mat& image) {
  cv::Mat gray;
  if (image.channels() == 3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
  } else {
    gray = image;
  }
  if (gray.depth() != CV_8U) {
    double max_value = 0.0;
    cv::minMaxLoc(gray, nullptr, &max_value);
    gray.convertTo(gray, CV_8U, max_value > 0.0 ? 255.0 / max_value : 1.0);
  }
  return gray;
}

}  // namespace

PaperSegmenter::PaperSegmenter(PaperSegmenterOptions options) : options_(options) {
  schema::validate(options_, "perception.segmentation.paper");
  if (options_.gaussian_kernel % 2 == 0) {
    throw schema::ConfigError({}, 0, "perception.segmentation.paper.gaussian_kernel", "must be odd");
  }
  if (options_.sobel_kernel % 2 == 0) {
    throw schema::ConfigError({}, 0, "perception.segmentation.paper.sobel_kernel", "must be 3, 5 or 7");
  }
}

SegmentationResult PaperSegmenter::segment(const cv::Mat& bgr, const cv::Rect& roi) const {
  SegmentationResult result;
  if (bgr.empty()) return result;
  const cv::Rect bounds = detail::clip_roi(roi, bgr.size());
  if (bounds.width < 3 || bounds.height < 3) {
    detail::paint_labels(result, bgr.size());
    return result;
  }
  detail::LapTimer timer(result.timing_ms);

  cv::Mat gray = to_gray(bgr(bounds));
  cv::Mat smooth;
  cv::GaussianBlur(gray, smooth, cv::Size(options_.gaussian_kernel, options_.gaussian_kernel), 0.0);
  timer.lap("gaussian");

  const double median = median_u8(smooth);
  const double lower = std::max(0.0, (1.0 - options_.canny_sigma) * median);
  const double upper = std::min(255.0, (1.0 + options_.canny_sigma) * median);
  cv::Mat edges;
  cv::Canny(smooth, edges, lower, upper, 3, true);
  timer.lap("canny");

  // The paper's Sobel step comes after Canny: the gradient of the edge map is
  // non-zero on the edge line and one pixel either side of it, which bridges
  // the one- and two-pixel breaks Canny leaves at corners and junctions; without
  // it a box outline is rarely closed and its contour encloses no area.
  cv::Mat gx, gy;
  cv::Sobel(edges, gx, CV_16S, 1, 0, options_.sobel_kernel);
  cv::Sobel(edges, gy, CV_16S, 0, 1, options_.sobel_kernel);
  cv::Mat band = (gx != 0) | (gy != 0) | edges;
  timer.lap("sobel");

  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;  // next, previous, first child, parent
  cv::findContours(band, contours, hierarchy, cv::RETR_TREE, cv::CHAIN_APPROX_SIMPLE);
  timer.lap("contours");

  const double min_area = options_.min_area_px_at_2k * static_cast<double>(bgr.total()) / kReferencePixels;
  const double max_area = options_.max_roi_share * static_cast<double>(bounds.area());
  std::vector<double> areas(contours.size());
  for (std::size_t i = 0; i < contours.size(); ++i) areas[i] = cv::contourArea(contours[i]);

  // The tree of an edge map alternates between the outer border of an edge
  // band (even depth) and the border of a hole in it (odd depth). A box is an
  // outer border; its holes are its own face, cut up by print, and a box lying
  // on it (a child, picked first) is the next outer border inside one of them.
  // Only where no box encloses it (an outline that runs into the bin's edges)
  // is a hole a box.
  std::vector<int> kept_as(contours.size(), -2);  // -2: not visited, -1: no kept ancestor, else index into `kept`
  std::vector<int> kept;
  std::vector<int> kept_parent;
  // A contour at odd depth of the tree is a hole; set once its parent is resolved.
  std::vector<char> is_hole(contours.size(), 0);
  std::function<int(int)> resolve;  // the kept index that stands for contour i, or -1
  resolve = [&](int i) -> int {
    if (kept_as[static_cast<std::size_t>(i)] != -2) return kept_as[static_cast<std::size_t>(i)];
    const int tree_parent = hierarchy[static_cast<std::size_t>(i)][3];
    const int ancestor = tree_parent >= 0 ? resolve(tree_parent) : -1;
    is_hole[static_cast<std::size_t>(i)] = tree_parent >= 0 && !is_hole[static_cast<std::size_t>(tree_parent)];
    const double area = areas[static_cast<std::size_t>(i)];
    int result_index =
        ancestor;  // not a box (too small, the bin, a box's hole): its descendants hang under the ancestor
    if (area >= min_area && area <= max_area && !(ancestor >= 0 && is_hole[static_cast<std::size_t>(i)])) {
      result_index = static_cast<int>(kept.size());
      kept.push_back(i);
      kept_parent.push_back(ancestor);
    }
    kept_as[static_cast<std::size_t>(i)] = result_index;
    return result_index;
  };
  for (std::size_t i = 0; i < contours.size(); ++i) resolve(static_cast<int>(i));
  timer.lap("hierarchy");

  // Pick order: the deepest boxes (lying on others) first, larger before smaller.
  std::vector<int> depth(kept.size(), 0);
  for (std::size_t k = 0; k < kept.size(); ++k) {
    for (int p = kept_parent[k]; p >= 0; p = kept_parent[static_cast<std::size_t>(p)]) ++depth[k];
  }
  std::vector<std::size_t> order(kept.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (depth[a] != depth[b]) return depth[a] > depth[b];
    return areas[static_cast<std::size_t>(kept[a])] > areas[static_cast<std::size_t>(kept[b])];
  });
  std::vector<int> position(kept.size());
  for (std::size_t n = 0; n < order.size(); ++n) position[order[n]] = static_cast<int>(n);

  const cv::Point2f offset(static_cast<float>(bounds.x), static_cast<float>(bounds.y));
  for (std::size_t k : order) {
    const std::vector<cv::Point>& contour = contours[static_cast<std::size_t>(kept[k])];
    Segment segment;
    segment.polygon.reserve(contour.size());
    for (const cv::Point& p : contour) segment.polygon.push_back(cv::Point2f(p) + offset);
    segment.parent = kept_parent[k] >= 0 ? position[static_cast<std::size_t>(kept_parent[k])] : -1;
    segment.area_px = areas[static_cast<std::size_t>(kept[k])];
    const cv::RotatedRect box = cv::minAreaRect(contour);
    const double box_area = static_cast<double>(box.size.area());
    segment.score = box_area > 0.0 ? std::min(1.0, segment.area_px / box_area) : 0.0;
    result.segments.push_back(std::move(segment));
  }
  detail::paint_labels(result, bgr.size());
  timer.lap("masks");
  return result;
}

}  // namespace binpick::vision
