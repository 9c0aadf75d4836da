#include "binpick/vision/fast_segmenter.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "internal.hpp"
#include <opencv2/imgproc.hpp>

namespace binpick::vision {

namespace {

constexpr const char* kPrefix = "perception.segmentation.fast";
constexpr double kFreeCellIou = 0.1;        ///< a grid cell overlapping a found face more is taken
constexpr double kSameCellIou = 0.5;        ///< two proposals overlapping more propose the same cell
constexpr double kStrongPercentile = 99.5;  ///< "the strongest valleys": seams and box edges

/// A region between barriers at one threshold level.
struct Region {
  cv::RotatedRect rect;  ///< minimum-area rectangle (working px)
  double area = 0.0;     ///< pixel count
  double fill = 0.0;     ///< area / rectangle area
  std::size_t level = 0;
};

struct Hypothesis {
  cv::RotatedRect rect;
  double fill = 0.0;
  std::size_t level = 0;
  double score = 0.0;
};

/// Valley strength, and its maximum over 5x5 pixels: a side lies near a
/// valley of a level where the maximum exceeds the level's threshold.
struct ValleyMaps {
  cv::Mat strength;
  cv::Mat nearby_max;
};

/// The dominant face: median sides of the regions that fill their rectangles.
struct BoxSize {
  double area = 0.0;
  double short_side = 0.0;
  double long_side = 0.0;
};

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  if (values.size() % 2 == 1) return *mid;
  const double upper = *mid;
  const double lower = *std::max_element(values.begin(), mid);
  return 0.5 * (lower + upper);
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
  return gray;
}

/// Strength of dark, thin valleys: the larger Hessian eigenvalue, kept when positive.
void valley_strength_rows(const cv::Mat& gray, double sigma, cv::Mat& strength) {
  cv::Mat smooth;
  gray.convertTo(smooth, CV_32F);
  cv::GaussianBlur(smooth, smooth, cv::Size(), sigma);
  cv::Mat dxx, dyy, dxy;
  cv::Sobel(smooth, dxx, CV_32F, 2, 0, 5);
  cv::Sobel(smooth, dyy, CV_32F, 0, 2, 5);
  cv::Sobel(smooth, dxy, CV_32F, 1, 1, 5);
  strength.create(gray.size(), CV_32F);
  for (int r = 0; r < strength.rows; ++r) {
    const float* xx = dxx.ptr<float>(r);
    const float* yy = dyy.ptr<float>(r);
    const float* xy = dxy.ptr<float>(r);
    float* out = strength.ptr<float>(r);
    for (int c = 0; c < strength.cols; ++c) {
      const float diff = xx[c] - yy[c];
      const float lambda = 0.5f * (xx[c] + yy[c] + std::sqrt(diff * diff + 4.0f * xy[c] * xy[c]));
      out[c] = lambda > 0.0f ? lambda : 0.0f;
    }
  }
}

/// valley_strength_rows over horizontal bands in parallel; each band reads
/// `margin` extra rows so the filters see the same neighbourhood as on the whole image.
cv::Mat valley_strength(const cv::Mat& gray, double sigma) {
  cv::Mat strength(gray.size(), CV_32F);
  const int margin = 2 * cvCeil(4.0 * sigma) + 4;  // Gaussian radius plus the 5x5 Sobel's, with room
  constexpr int kBands = 4;
  cv::parallel_for_(cv::Range(0, kBands), [&](const cv::Range& range) {
    for (int band = range.start; band < range.end; ++band) {
      const int top = gray.rows * band / kBands;
      const int bottom = gray.rows * (band + 1) / kBands;
      const int read_top = std::max(0, top - margin);
      const int read_bottom = std::min(gray.rows, bottom + margin);
      cv::Mat part;
      valley_strength_rows(gray.rowRange(read_top, read_bottom), sigma, part);
      part.rowRange(top - read_top, bottom - read_top).copyTo(strength.rowRange(top, bottom));
    }
  });
  return strength;
}

/// Percentiles of a non-negative float image, from a fine histogram.
std::vector<float> percentiles(const cv::Mat& values, const std::vector<double>& wanted) {
  double max_value = 0.0;
  cv::minMaxLoc(values, nullptr, &max_value);
  std::vector<float> out(wanted.size(), static_cast<float>(max_value));
  if (max_value <= 0.0) return out;
  constexpr int kBins = 4096;
  std::vector<long> histogram(kBins, 0);
  const float to_bin = static_cast<float>((kBins - 1) / max_value);
  for (int r = 0; r < values.rows; ++r) {
    const float* row = values.ptr<float>(r);
    for (int c = 0; c < values.cols; ++c) ++histogram[static_cast<std::size_t>(row[c] * to_bin)];
  }
  const double total = static_cast<double>(values.total());
  for (std::size_t k = 0; k < wanted.size(); ++k) {
    const double target = wanted[k] / 100.0 * total;
    long seen = 0;
    for (int b = 0; b < kBins; ++b) {
      seen += histogram[static_cast<std::size_t>(b)];
      if (static_cast<double>(seen) >= target) {
        out[k] = static_cast<float>((b + 1) / static_cast<double>(to_bin));
        break;
      }
    }
  }
  return out;
}

/// Barriers: the connected valley networks spanning at least `min_extent` px.
cv::Mat long_barriers(const cv::Mat& above, double min_extent) {
  cv::Mat labels, stats, centroids;
  // BBDT: about twice as fast as the default on these thin networks.
  const int count = cv::connectedComponentsWithStats(above, labels, stats, centroids, 8, CV_32S, cv::CCL_BBDT);
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(count), 0);
  for (int i = 1; i < count; ++i) {
    const int extent = std::max(stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
    keep[static_cast<std::size_t>(i)] = static_cast<double>(extent) > min_extent ? 1 : 0;
  }
  cv::Mat barrier(above.size(), CV_8U);
  for (int r = 0; r < barrier.rows; ++r) {
    const int* in = labels.ptr<int>(r);
    std::uint8_t* out = barrier.ptr<std::uint8_t>(r);
    for (int c = 0; c < barrier.cols; ++c) out[c] = keep[static_cast<std::size_t>(in[c])];
  }
  return barrier;
}

/// The regions enclosed by `barrier` whose size lies in [min_area, max_area].
void collect_regions(const cv::Mat& barrier, double min_area, double max_area, std::size_t level,
                     std::vector<Region>& out) {
  // Seams must close: barriers grow by a pixel before the regions are labelled.
  cv::Mat grown;
  cv::dilate(barrier, grown, cv::Mat::ones(3, 3, CV_8U));
  const cv::Mat free_space = grown == 0;
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(free_space, labels, stats, centroids, 4, CV_32S);
  for (int i = 1; i < count; ++i) {
    const double area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < min_area || area > max_area) continue;
    const cv::Rect box(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                       stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
    const cv::Mat mask = labels(box) == i;
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE, box.tl());
    if (contours.empty()) continue;
    const auto largest = std::max_element(contours.begin(), contours.end(),
                                          [](const auto& a, const auto& b) { return a.size() < b.size(); });
    Region region;
    region.rect = cv::minAreaRect(*largest);
    region.area = area;
    region.fill = area / std::max(1.0, static_cast<double>(region.rect.size.area()));
    region.level = level;
    out.push_back(region);
  }
}

/// Share of the samples from p0 to p1 (inner 80 %) on a valley above `threshold`, at the
/// best offset within `reach` px across the line.
double line_support(const cv::Mat& strength, float threshold, cv::Point2f p0, cv::Point2f p1, int reach) {
  const cv::Point2f d = p1 - p0;
  const double length = std::hypot(d.x, d.y);
  if (length < 1.0) return 0.0;
  const cv::Point2f normal(static_cast<float>(-static_cast<double>(d.y) / length),
                           static_cast<float>(static_cast<double>(d.x) / length));
  const int samples = std::max(2, static_cast<int>(length * 0.8));
  double best = 0.0;
  for (int offset = -reach; offset <= reach; ++offset) {
    const cv::Point2f shift = normal * static_cast<float>(offset);
    int inside = 0;
    int hits = 0;
    for (int s = 0; s < samples; ++s) {
      const float t = 0.1f + 0.8f * static_cast<float>(s) / static_cast<float>(samples - 1);
      const cv::Point2f p = p0 + d * t + shift;
      const int x = cvRound(p.x);
      const int y = cvRound(p.y);
      if (x < 0 || y < 0 || x >= strength.cols || y >= strength.rows) continue;
      ++inside;
      hits += strength.at<float>(y, x) > threshold ? 1 : 0;
    }
    if (inside > 0) best = std::max(best, static_cast<double>(hits) / inside);
  }
  return best;
}

/// The weakest of the four sides: the share of each side (inner 90 %) lying near a valley.
double weakest_side_support(const cv::Mat& nearby_max, float threshold, const cv::RotatedRect& rect) {
  std::array<cv::Point2f, 4> corners;
  rect.points(corners.data());
  double weakest = 1.0;
  for (std::size_t k = 0; k < 4; ++k) {
    const cv::Point2f p0 = corners[k];
    const cv::Point2f d = corners[(k + 1) % 4] - p0;
    const int samples = std::max(2, static_cast<int>(std::hypot(d.x, d.y)));
    int hits = 0;
    for (int s = 0; s < samples; ++s) {
      const float t = 0.05f + 0.9f * static_cast<float>(s) / static_cast<float>(samples - 1);
      const cv::Point2f p = p0 + d * t;
      const int x = cvRound(p.x);
      const int y = cvRound(p.y);
      if (x < 0 || y < 0 || x >= nearby_max.cols || y >= nearby_max.rows) continue;
      hits += nearby_max.at<float>(y, x) > threshold ? 1 : 0;
    }
    weakest = std::min(weakest, static_cast<double>(hits) / samples);
  }
  return weakest;
}

double rect_iou(const cv::RotatedRect& a, const cv::RotatedRect& b) {
  std::vector<cv::Point2f> intersection;
  if (cv::rotatedRectangleIntersection(a, b, intersection) == cv::INTERSECT_NONE || intersection.size() < 3) {
    return 0.0;
  }
  std::vector<cv::Point2f> hull;
  cv::convexHull(intersection, hull);
  const double inter = cv::contourArea(hull);
  const double uni = static_cast<double>(a.size.area()) + static_cast<double>(b.size.area()) - inter;
  return uni > 0.0 ? inter / uni : 0.0;
}

/// The rectangle's axes: x along size.width at `angle`, y along size.height.
void rect_axes(const cv::RotatedRect& rect, cv::Point2f& ux, cv::Point2f& uy) {
  const double angle = static_cast<double>(rect.angle) * CV_PI / 180.0;
  ux = cv::Point2f(static_cast<float>(std::cos(angle)), static_cast<float>(std::sin(angle)));
  uy = cv::Point2f(-ux.y, ux.x);
}

double size_error(double side_a, double side_b, const BoxSize& box) {
  return std::min(std::abs(side_a / box.short_side - 1.0) + std::abs(side_b / box.long_side - 1.0),
                  std::abs(side_a / box.long_side - 1.0) + std::abs(side_b / box.short_side - 1.0));
}

/// The box size from the well-filled regions whose area lies near `first`.
bool dominant_size_near(const std::vector<Region>& regions, double reference_fill, double first, BoxSize& box) {
  std::vector<double> kept_areas, short_sides, long_sides;
  for (const Region& r : regions) {
    if (r.fill <= reference_fill || r.area < 0.6 * first || r.area > 1.6 * first) continue;
    kept_areas.push_back(r.area);
    short_sides.push_back(std::min(r.rect.size.width, r.rect.size.height));
    long_sides.push_back(std::max(r.rect.size.width, r.rect.size.height));
  }
  if (kept_areas.empty()) return false;
  box.area = median(kept_areas);
  box.short_side = median(short_sides);
  box.long_side = median(long_sides);
  return box.short_side > 0.0;
}

/// The dominant box size from the regions that fill their rectangles well:
/// the medians of those near the median area. When no region lies near it
/// (two very different candidates, such as a box on a larger box, average to
/// neither), the lower middle candidate's size is taken.
bool dominant_size(const std::vector<Region>& regions, double reference_fill, BoxSize& box) {
  std::vector<double> areas;
  for (const Region& r : regions) {
    if (r.fill > reference_fill) areas.push_back(r.area);
  }
  if (areas.empty()) return false;
  if (dominant_size_near(regions, reference_fill, median(areas), box)) return true;
  const auto lower_middle = areas.begin() + static_cast<std::ptrdiff_t>((areas.size() - 1) / 2);
  std::nth_element(areas.begin(), lower_middle, areas.end());
  return dominant_size_near(regions, reference_fill, *lower_middle, box);
}

/// The threshold of each level: a percentile of the valley strength, but never
/// below a share of the strongest valleys, where a plain floor would otherwise
/// put the percentile in sensor noise.
std::vector<float> level_thresholds(const cv::Mat& strength, const FastSegmenterOptions& options) {
  std::vector<double> wanted = options.valley_percentiles;
  wanted.push_back(kStrongPercentile);
  std::vector<float> thresholds = percentiles(strength, wanted);
  const float strong = thresholds.back();
  thresholds.pop_back();
  for (std::size_t k = 0; k < thresholds.size(); ++k) {
    thresholds[k] = std::max(thresholds[k], static_cast<float>(options.valley_strong_fractions[k]) * strong);
  }
  return thresholds;
}

/// The hypotheses of one region: the region itself when it is about one box,
/// else the grid of cells that matches the box size when every cut lies on a valley.
void hypotheses_of(const Region& region, const BoxSize& box, const ValleyMaps& valleys,
                   const std::vector<float>& thresholds, const FastSegmenterOptions& options,
                   std::vector<Hypothesis>& hypotheses) {
  const double ratio = region.area / box.area;
  if (ratio < options.min_size_ratio) return;
  if (ratio < options.split_size_ratio && region.fill > options.min_fill) {
    hypotheses.push_back({region.rect, region.fill, region.level, 0.0});
    return;
  }
  // A grid of boxes that lost some seams: find the grid whose cells match the box size.
  const double width = region.rect.size.width;
  const double height = region.rect.size.height;
  int best_columns = 0, best_rows = 0;
  double best_error = options.split_tolerance;
  for (int columns = 1; columns <= options.max_split; ++columns) {
    for (int rows = 1; rows <= options.max_split; ++rows) {
      if (columns * rows < 2) continue;
      const double error = size_error(width / columns, height / rows, box);
      if (error < best_error) {
        best_error = error;
        best_columns = columns;
        best_rows = rows;
      }
    }
  }
  if (best_columns == 0) return;
  cv::Point2f ux, uy;
  rect_axes(region.rect, ux, uy);
  const cv::Point2f centre = region.rect.center;
  const auto w = static_cast<float>(width);
  const auto h = static_cast<float>(height);
  const float threshold = thresholds[region.level];
  double weakest_cut = 1.0;
  for (int c = 1; c < best_columns; ++c) {
    const float x = -w / 2 + static_cast<float>(c) * w / static_cast<float>(best_columns);
    weakest_cut = std::min(weakest_cut, line_support(valleys.strength, threshold, centre + ux * x - uy * (h / 2),
                                                     centre + ux * x + uy * (h / 2), 3));
  }
  for (int r = 1; r < best_rows; ++r) {
    const float y = -h / 2 + static_cast<float>(r) * h / static_cast<float>(best_rows);
    weakest_cut = std::min(weakest_cut, line_support(valleys.strength, threshold, centre + uy * y - ux * (w / 2),
                                                     centre + uy * y + ux * (w / 2), 3));
  }
  if (weakest_cut < options.min_split_support) return;
  const double fill = region.fill * std::min(1.0, weakest_cut / 0.5);
  const cv::Size2f cell(w / static_cast<float>(best_columns), h / static_cast<float>(best_rows));
  for (int c = 0; c < best_columns; ++c) {
    for (int r = 0; r < best_rows; ++r) {
      const cv::Point2f cell_centre = centre + ux * (-w / 2 + (static_cast<float>(c) + 0.5f) * cell.width) +
                                      uy * (-h / 2 + (static_cast<float>(r) + 0.5f) * cell.height);
      hypotheses.push_back({cv::RotatedRect(cell_centre, cell, region.rect.angle), fill, region.level, 0.0});
    }
  }
}

/// Scores every hypothesis and keeps the best ones that do not overlap a better one.
std::vector<Hypothesis> best_faces(std::vector<Hypothesis> hypotheses, const BoxSize& box, const ValleyMaps& valleys,
                                   const std::vector<float>& thresholds, const FastSegmenterOptions& options) {
  for (Hypothesis& hypothesis : hypotheses) {
    const double side_a = std::min(hypothesis.rect.size.width, hypothesis.rect.size.height);
    const double side_b = std::max(hypothesis.rect.size.width, hypothesis.rect.size.height);
    const double log_error = std::abs(std::log(std::max(side_a, 1.0) / box.short_side)) +
                             std::abs(std::log(std::max(side_b, 1.0) / box.long_side));
    const double support = weakest_side_support(valleys.nearby_max, thresholds[hypothesis.level], hypothesis.rect);
    hypothesis.score = hypothesis.fill * std::sqrt(support) * std::exp(-options.size_weight * log_error);
  }
  std::stable_sort(hypotheses.begin(), hypotheses.end(),
                   [](const Hypothesis& a, const Hypothesis& b) { return a.score > b.score; });
  std::vector<Hypothesis> chosen;
  for (const Hypothesis& hypothesis : hypotheses) {
    if (hypothesis.score < options.min_score) break;
    const bool overlaps = std::any_of(chosen.begin(), chosen.end(), [&](const Hypothesis& other) {
      return rect_iou(hypothesis.rect, other.rect) >= options.max_overlap_iou;
    });
    if (!overlaps) chosen.push_back(hypothesis);
  }

  return chosen;
}

/// Grid completion: each found face shifted by its own size is a candidate
/// cell; free cells whose four sides lie on valleys are faces too.
void complete_grid(std::vector<Hypothesis>& chosen, const ValleyMaps& valleys, float threshold,
                   const cv::Size& working_size, const FastSegmenterOptions& options) {
  // A face whose own region never closed (a seam too faint at every level) is
  // often the missing cell between found ones: each found face shifted by its
  // own size proposes a cell; a free cell proposed by at least two faces whose
  // four sides lie on valleys is a face. (One proposer is not enough: print
  // patches would grow chains of faces.)
  const auto gap = static_cast<float>(2.0 * options.outline_growth_px);
  const cv::Rect2f inside(0.0f, 0.0f, static_cast<float>(working_size.width), static_cast<float>(working_size.height));
  const auto taken = [&](const cv::RotatedRect& cell) {
    return std::any_of(chosen.begin(), chosen.end(),
                       [&](const Hypothesis& other) { return rect_iou(cell, other.rect) >= kFreeCellIou; });
  };
  std::vector<cv::RotatedRect> proposals;
  for (const Hypothesis& found : chosen) {
    const cv::RotatedRect& face = found.rect;
    cv::Point2f ux, uy;
    rect_axes(face, ux, uy);
    const cv::Point2f steps[] = {ux * (face.size.width + gap), -ux * (face.size.width + gap),
                                 uy * (face.size.height + gap), -uy * (face.size.height + gap)};
    for (const cv::Point2f& step : steps) {
      const cv::RotatedRect cell(face.center + step, face.size, face.angle);
      std::array<cv::Point2f, 4> corners;
      cell.points(corners.data());
      if (!std::all_of(corners.begin(), corners.end(), [&](const cv::Point2f& p) { return inside.contains(p); })) {
        continue;
      }
      if (!taken(cell)) proposals.push_back(cell);
    }
  }
  for (std::size_t i = 0; i < proposals.size(); ++i) {
    const cv::RotatedRect& cell = proposals[i];
    int proposers = 0;
    for (const cv::RotatedRect& other : proposals) proposers += rect_iou(cell, other) >= kSameCellIou ? 1 : 0;
    if (proposers < 2) continue;
    if (taken(cell)) continue;  // an earlier proposal of the same cell was accepted
    const double support = weakest_side_support(valleys.nearby_max, threshold, cell);
    if (support >= options.completion_support) chosen.push_back({cell, support, 0, support * options.min_score});
  }
}

/// Drops faces without a neighbouring face when a group of at least three is in view.
void keep_grouped(std::vector<Hypothesis>& chosen, const BoxSize& box, const FastSegmenterOptions& options) {
  // Groups of faces whose centres are close, by union-find.
  std::vector<std::size_t> group(chosen.size());
  std::iota(group.begin(), group.end(), std::size_t{0});
  const auto find = [&](std::size_t i) {
    while (group[i] != i) i = group[i] = group[group[i]];
    return i;
  };
  const double reach = options.neighbour_distance * box.long_side;
  for (std::size_t i = 0; i < chosen.size(); ++i) {
    for (std::size_t j = i + 1; j < chosen.size(); ++j) {
      const cv::Point2f d = chosen[i].rect.center - chosen[j].rect.center;
      if (static_cast<double>(std::hypot(d.x, d.y)) < reach) group[find(i)] = find(j);
    }
  }
  std::vector<int> members(chosen.size(), 0);
  for (std::size_t i = 0; i < chosen.size(); ++i) ++members[find(i)];
  if (*std::max_element(members.begin(), members.end()) >= 3) {
    std::vector<Hypothesis> grouped;
    for (std::size_t i = 0; i < chosen.size(); ++i) {
      if (members[find(i)] >= 2) grouped.push_back(chosen[i]);
    }
    chosen = std::move(grouped);
  }
}

}  // namespace

FastSegmenter::FastSegmenter(FastSegmenterOptions options) : options_(std::move(options)) {
  schema::validate(options_, kPrefix);
  if (options_.valley_percentiles.empty()) {
    throw schema::ConfigError({}, 0, std::string(kPrefix) + ".valley_percentiles", "needs at least one level");
  }
  if (options_.valley_strong_fractions.size() != options_.valley_percentiles.size()) {
    throw schema::ConfigError(
        {}, 0, std::string(kPrefix) + ".valley_strong_fractions",
        "needs one value per valley_percentiles level (" + std::to_string(options_.valley_percentiles.size()) + ")");
  }
}

SegmentationResult FastSegmenter::segment(const cv::Mat& bgr, const cv::Rect& roi) const {
  SegmentationResult result;
  if (bgr.empty() || bgr.depth() != CV_8U) return result;
  const cv::Rect area = detail::clip_roi(roi, bgr.size());
  detail::LapTimer timer(result.timing_ms);
  const double scale = std::min(1.0, options_.working_width / static_cast<double>(bgr.cols));
  const cv::Size working_size(cvRound(area.width * scale), cvRound(area.height * scale));
  if (working_size.width < 16 || working_size.height < 16) {
    detail::paint_labels(result, bgr.size());
    return result;
  }

  cv::Mat gray;
  if (scale < 1.0) {
    cv::Mat small;
    cv::resize(bgr(area), small, working_size, 0.0, 0.0, cv::INTER_AREA);
    gray = to_gray(small);
  } else {
    gray = to_gray(bgr(area));
  }
  timer.lap("downscale");
  ValleyMaps valleys;
  valleys.strength = valley_strength(gray, options_.valley_sigma_px);
  cv::dilate(valleys.strength, valleys.nearby_max, cv::Mat::ones(5, 5, CV_8U));
  const std::vector<float> thresholds = level_thresholds(valleys.strength, options_);
  timer.lap("valleys");

  const double roi_area = static_cast<double>(working_size.area());
  const double diagonal = std::hypot(working_size.width, working_size.height);
  std::vector<Region> regions;
  // The levels are independent: one task each, merged in level order so the result is deterministic.
  std::vector<std::vector<Region>> per_level(thresholds.size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(thresholds.size())), [&](const cv::Range& range) {
    for (int k = range.start; k < range.end; ++k) {
      const auto level = static_cast<std::size_t>(k);
      const cv::Mat barrier =
          long_barriers(valleys.strength > thresholds[level], options_.min_barrier_extent * diagonal);
      collect_regions(barrier, options_.min_region_fraction * roi_area, options_.max_region_fraction * roi_area, level,
                      per_level[level]);
    }
  });
  for (const auto& level_regions : per_level) regions.insert(regions.end(), level_regions.begin(), level_regions.end());
  timer.lap("regions");

  BoxSize box;
  if (!dominant_size(regions, options_.reference_fill, box)) {
    detail::paint_labels(result, bgr.size());
    timer.lap("faces");
    return result;
  }

  std::vector<Hypothesis> hypotheses;
  for (const Region& region : regions) hypotheses_of(region, box, valleys, thresholds, options_, hypotheses);
  std::vector<Hypothesis> chosen = best_faces(std::move(hypotheses), box, valleys, thresholds, options_);
  // A face whose own region never closed (a seam too faint at every level) is
  // often the missing cell between found ones.
  if (options_.completion_support < 1.0) complete_grid(chosen, valleys, thresholds.front(), working_size, options_);
  if (options_.require_neighbours && !chosen.empty()) keep_grouped(chosen, box, options_);
  const auto growth = static_cast<float>(2.0 * options_.outline_growth_px);
  const auto inverse = static_cast<float>(1.0 / scale);
  const cv::Point2f offset(static_cast<float>(area.x), static_cast<float>(area.y));
  for (const Hypothesis& hypothesis : chosen) {
    const cv::RotatedRect grown(hypothesis.rect.center, hypothesis.rect.size + cv::Size2f(growth, growth),
                                hypothesis.rect.angle);
    std::array<cv::Point2f, 4> corners;
    grown.points(corners.data());
    Segment segment;
    for (const cv::Point2f& corner : corners) {
      cv::Point2f p = corner * inverse + offset;
      p.x = std::clamp(p.x, static_cast<float>(area.x), static_cast<float>(area.x + area.width));
      p.y = std::clamp(p.y, static_cast<float>(area.y), static_cast<float>(area.y + area.height));
      segment.polygon.push_back(p);
    }
    segment.area_px = cv::contourArea(segment.polygon);
    segment.score = std::min(1.0, hypothesis.score);
    result.segments.push_back(std::move(segment));
  }
  timer.lap("faces");
  detail::paint_labels(result, bgr.size());
  timer.lap("masks");
  return result;
}

}  // namespace binpick::vision
