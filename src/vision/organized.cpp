#include "binpick/vision/organized.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <optional>
#include <tuple>

#include "grid_component.hpp"
#include "image_sampling.hpp"
#include "parallel.hpp"
#include "row_index.hpp"
#include "shifted_rows.hpp"
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

namespace binpick::vision {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;

bool finite(const Eigen::Vector3f& v) { return !std::isnan(v.x()); }

using detail::row_index;

}  // namespace

double estimate_depth_noise_m(const cv::Mat& depth_m) {
  if (depth_m.empty() || depth_m.type() != CV_32FC1 || depth_m.cols < 3) return 0.0;
  // z[u] - (z[u-1] + z[u+1]) / 2 has variance 1.5 sigma^2 on a plane seen square-on (and nearly so
  // on a tilted one over three pixels); the median absolute value over 0.6745 is its sigma.
  // The median without sorting them all: a histogram finds the bin that holds it, then only that
  // bin's residuals are ordered.
  constexpr float kMax = 0.05f;
  constexpr int kBins = 5000;  // 10 um each
  std::vector<float> residuals;
  residuals.reserve(static_cast<std::size_t>(depth_m.rows) * static_cast<std::size_t>(depth_m.cols));
  std::vector<int> histogram(kBins, 0);
  const auto bin_of = [](float residual) { return std::min(kBins - 1, static_cast<int>(residual * (kBins / kMax))); };
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* row = depth_m.ptr<float>(v);
    for (int u = 1; u + 1 < depth_m.cols; ++u) {
      if (!(row[u - 1] > 0.0f && row[u] > 0.0f && row[u + 1] > 0.0f)) continue;
      const float residual = std::abs(row[u] - 0.5f * (row[u - 1] + row[u + 1]));
      if (residual >= kMax) continue;
      residuals.push_back(residual);
      ++histogram[static_cast<std::size_t>(bin_of(residual))];
    }
  }
  const std::size_t count = residuals.size();
  if (count < 100) return 0.0;
  // The element of rank count / 2, as nth_element would pick it from all residuals.
  std::size_t rank = count / 2;
  int median_bin = 0;
  while (rank >= static_cast<std::size_t>(histogram[static_cast<std::size_t>(median_bin)])) {
    rank -= static_cast<std::size_t>(histogram[static_cast<std::size_t>(median_bin)]);
    ++median_bin;
  }
  std::vector<float> in_bin;
  in_bin.reserve(static_cast<std::size_t>(histogram[static_cast<std::size_t>(median_bin)]));
  for (const float residual : residuals) {
    if (bin_of(residual) == median_bin) in_bin.push_back(residual);
  }
  const auto middle = in_bin.begin() + static_cast<long>(rank);
  std::nth_element(in_bin.begin(), middle, in_bin.end());
  return 1.4826 * static_cast<double>(*middle) / std::sqrt(1.5);
}

BinCrop::BinCrop(const BinCropOptions& options, const CellCalibration& calibration)
    : roi_(0, 0, calibration.depth.width, calibration.depth.height) {
  BinCropOptions checked = options;
  schema::validate(checked, "perception.fast.bin_crop");
  if (!calibration.bin) return;
  const Transform T_bin_base = calibration.bin->T_base_bin.inverse();
  bin_rotation_ = T_bin_base.linear().cast<float>();
  bin_translation_ = T_bin_base.translation().cast<float>();
  bin_size_ = calibration.bin->size.cast<float>();
  exclude_walls_ = options.no_growth_on_walls;
  if (!options.enabled || calibration.depth.fx <= 0.0) return;
  const std::optional<cv::Rect> bin =
      bin_rect_in_image(calibration.depth, calibration.T_base_depth.inverse() * calibration.bin->T_base_bin,
                        *calibration.bin, options.margin_m);
  if (!bin) return;  // the bin reaches behind the sensor, or out of its view: no rectangle says what it sees
  roi_ = *bin;
  whole_frame_ = false;
}

int BinCrop::apply(cv::Mat& depth_m) const {
  if (whole_frame_ || depth_m.type() != CV_32FC1 || depth_m.cols < roi_.br().x || depth_m.rows < roi_.br().y) {
    return 0;
  }
  int dropped = 0;
  for (int v = 0; v < depth_m.rows; ++v) {
    float* row = depth_m.ptr<float>(v);
    const bool inside_rows = v >= roi_.y && v < roi_.y + roi_.height;
    for (int u = 0; u < depth_m.cols; ++u) {
      if (inside_rows && u >= roi_.x && u < roi_.x + roi_.width) continue;
      if (row[u] > 0.0f) ++dropped;
      row[u] = 0.0f;
    }
  }
  return dropped;
}

int BinCrop::exclude_walls(const OrganizedCloud& cloud, std::vector<Eigen::Vector3f>& normals) const {
  if (!exclude_walls_ || normals.size() != cloud.size()) return 0;
  constexpr float kBelowRimM = 0.01f;  // the rim's own top stays a region, whatever its noise
  const float half_length = bin_size_.x() / 2.0f;
  const float half_width = bin_size_.y() / 2.0f;
  const float below_rim = bin_size_.z() - kBelowRimM;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  int excluded = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.valid(i)) continue;
    const Eigen::Vector3f p = bin_rotation_ * cloud.points[i] + bin_translation_;
    if ((std::abs(p.x()) <= half_length && std::abs(p.y()) <= half_width) || p.z() >= below_rim) continue;
    normals[i] = Eigen::Vector3f(nan, nan, nan);
    ++excluded;
  }
  return excluded;
}

double DepthSmoother::sigma_depth_for_noise(double noise) const {
  if (options_.noise_factor <= 0.0 || noise <= 0.0) return options_.sigma_depth_m;
  return std::clamp(options_.noise_factor * noise, 0.003, options_.sigma_depth_m);
}

cv::Mat DepthSmoother::smooth(const cv::Mat& depth_m, double sigma_depth_m) const {
  if (!options_.enabled || depth_m.empty()) return depth_m.clone();
  cv::Mat out;
  cv::bilateralFilter(depth_m, out, options_.diameter_px, sigma_depth_m, options_.sigma_space_px);
  out.setTo(0.0, depth_m <= 0.0);
  return out;
}

namespace {

/// A measured pixel next to a saturated patch.
struct RimPixel {
  Eigen::Vector3d ray;  ///< (x/z, y/z, 1) in the depth frame
  double z;             ///< depth along the optical axis (m)
  int sector;           ///< of 8 directions around the patch's centre
  cv::Point pixel;      ///< where it is in the depth image
};

/// The plane n.X = distance of given normal through a patch's rim.
struct RimPlane {
  Eigen::Vector3d normal;
  double distance = 0.0;
  double rms = std::numeric_limits<double>::infinity();
  int members = 0;
  std::vector<bool> on_face;
  std::vector<double> along;  ///< each rim pixel's distance along the normal
};

/// How many of the 8 directions around the patch the rim pixels marked `on` cover.
int sectors_covered(const std::vector<RimPixel>& rim, const std::vector<bool>& on) {
  std::array<bool, 8> sectors{};
  for (std::size_t k = 0; k < rim.size(); ++k) {
    if (on[k]) sectors[static_cast<std::size_t>(rim[k].sector)] = true;
  }
  return static_cast<int>(std::count(sectors.begin(), sectors.end(), true));
}

/// Each rim pixel's distance along `normal` (the plane n.X = distance it lies on).
std::vector<double> distances_along(const std::vector<RimPixel>& rim, const Eigen::Vector3d& normal) {
  std::vector<double> along(rim.size());
  for (std::size_t k = 0; k < rim.size(); ++k) along[k] = normal.dot(rim[k].ray) * rim[k].z;
  return along;
}

/// The nearest tenth of the distances.
double nearest_tenth(std::vector<double> along) {
  std::nth_element(along.begin(), along.begin() + static_cast<long>(along.size() / 10), along.end());
  return along[along.size() / 10];
}

/// The rim's plane of the given normal, its distance from the nearest rim pixels by median: the
/// rim also holds mixed pixels at the face's edges, which read farther. The nearest tenth lies
/// about 1.3 sigma of the range noise in front of the face, so the first set reaches a tolerance
/// and a half behind it; then what lies within the tolerance (or 2.5 RMS, for noisy single
/// frames) of the median, three times.
RimPlane fit_rim(const std::vector<RimPixel>& rim, const Eigen::Vector3d& normal, double tolerance_m) {
  RimPlane plane;
  plane.normal = normal;
  plane.along = distances_along(rim, normal);
  const std::vector<double>& along = plane.along;
  const double nearest = nearest_tenth(along);
  plane.on_face.resize(rim.size());
  for (std::size_t k = 0; k < rim.size(); ++k) plane.on_face[k] = along[k] <= nearest + 2.5 * tolerance_m;
  for (int round = 0; round < 3; ++round) {
    std::vector<double> on;
    for (std::size_t k = 0; k < rim.size(); ++k) {
      if (plane.on_face[k]) on.push_back(along[k]);
    }
    if (on.size() < 4) break;
    std::nth_element(on.begin(), on.begin() + static_cast<long>(on.size() / 2), on.end());
    plane.distance = on[on.size() / 2];
    double squares = 0.0;
    for (const double d : on) squares += (d - plane.distance) * (d - plane.distance);
    plane.rms = std::sqrt(squares / static_cast<double>(on.size()));
    const double tolerance = std::max(tolerance_m, 2.5 * plane.rms);
    plane.members = 0;
    for (std::size_t k = 0; k < rim.size(); ++k) {
      plane.on_face[k] = std::abs(along[k] - plane.distance) <= tolerance;
      if (plane.on_face[k]) ++plane.members;
    }
  }
  return plane;
}

/// The rim's nearest level along the normal of `plane` (fitted to `rim`): from the rim's nearest
/// tenth, the median of what lies within `window_m` of the level, until it settles (a flat-kernel
/// mode search), with the rim pixels on it. None when fewer than 4 pixels are that near.
struct RimLevel {
  double level = 0.0;
  std::vector<bool> on_level;
  std::ptrdiff_t members = 0;
};

std::optional<RimLevel> nearest_rim_level(const std::vector<RimPixel>& rim, const RimPlane& plane, double window_m) {
  const std::vector<double>& along = plane.along;
  RimLevel found;
  found.level = nearest_tenth(along);
  std::vector<double> near;
  for (int round = 0; round < 20; ++round) {
    near.clear();
    for (const double d : along) {
      if (std::abs(d - found.level) <= window_m) near.push_back(d);
    }
    if (near.size() < 4) return std::nullopt;
    const auto middle = near.begin() + static_cast<long>(near.size() / 2);
    std::nth_element(near.begin(), middle, near.end());
    const bool settled = std::abs(*middle - found.level) < 1e-4;
    found.level = *middle;
    if (settled) break;
  }
  found.on_level.resize(rim.size());
  for (std::size_t k = 0; k < rim.size(); ++k) found.on_level[k] = std::abs(along[k] - found.level) <= window_m;
  found.members = std::count(found.on_level.begin(), found.on_level.end(), true);
  return found;
}

/// Whether the rim pixels on `level` are the patch's own unsaturated margin: for at least
/// `min_share` of them the depth `probe_px` further out from the patch's centre lies more than
/// `window_m` beyond the level along `normal`, or is missing. A neighbour's edge goes on at its
/// level away from the patch.
bool own_margin(const cv::Mat& depth_m, const CameraIntrinsics& intrinsics, const std::vector<RimPixel>& rim,
                const Eigen::Vector3d& normal, const RimLevel& level, const cv::Point2d& centre, double window_m,
                int probe_px, double min_share) {
  if (probe_px <= 0 || level.members == 0) return false;
  int dropping = 0;
  for (std::size_t k = 0; k < rim.size(); ++k) {
    if (!level.on_level[k]) continue;
    const cv::Point2d out = cv::Point2d(rim[k].pixel) - centre;
    const double length = std::hypot(out.x, out.y);
    if (length <= 0.0) continue;
    const cv::Point probe(static_cast<int>(std::lround(rim[k].pixel.x + probe_px * out.x / length)),
                          static_cast<int>(std::lround(rim[k].pixel.y + probe_px * out.y / length)));
    if (probe.x < 0 || probe.y < 0 || probe.x >= depth_m.cols || probe.y >= depth_m.rows) continue;
    const float z = depth_m.at<float>(probe);
    if (!(z > 0.0f) ||
        normal.dot(intrinsics.unproject({probe.x, probe.y})) * static_cast<double>(z) > level.level + window_m)
      ++dropping;
  }
  return static_cast<double>(dropping) >= min_share * static_cast<double>(level.members);
}

/// Which rim pixels lie inside the patch's convex hull by more than a pixel and a half (the
/// staircase of a digitised straight edge stays within that): the patch runs round them.
std::vector<bool> enclosed_by_patch(const std::vector<RimPixel>& rim, const cv::Mat& inside, cv::Point origin) {
  std::vector<cv::Point> pixels, hull;
  cv::findNonZero(inside, pixels);
  std::vector<bool> enclosed(rim.size(), false);
  if (pixels.size() < 3) return enclosed;
  cv::convexHull(pixels, hull);
  constexpr double kInsidePx = 1.5;
  for (std::size_t k = 0; k < rim.size(); ++k) {
    const cv::Point2f at(static_cast<float>(rim[k].pixel.x - origin.x), static_cast<float>(rim[k].pixel.y - origin.y));
    enclosed[k] = cv::pointPolygonTest(hull, at, true) >= kInsidePx;
  }
  return enclosed;
}

/// A level the patch runs round (most of its rim pixels on it inside the patch's convex hull) is
/// something lying on the glossy face, or a matte label on it. Where the rim outside the patch holds
/// a lower level that is the face's own margin (the depth drops just beyond it), the face lies
/// there; otherwise `level` stands (a label on a face saturated out to its edges). `enclosed`:
/// enclosed_by_patch of `rim`.
double level_round_enclosed(const cv::Mat& depth_m, const CameraIntrinsics& intrinsics,
                            const SaturationFillOptions& options, const std::vector<RimPixel>& rim,
                            const std::vector<bool>& enclosed, const RimPlane& face, double level,
                            const cv::Point2d& centre, double window_m) {
  int on_level = 0, enclosed_on_level = 0;
  std::vector<RimPixel> outer;
  for (std::size_t k = 0; k < rim.size(); ++k) {
    if (std::abs(face.along[k] - level) <= window_m) {
      ++on_level;
      if (enclosed[k]) ++enclosed_on_level;
    } else if (!enclosed[k] && face.along[k] > level + window_m) {
      outer.push_back(rim[k]);
    }
  }
  if (2 * enclosed_on_level <= on_level || outer.size() < 4) return level;
  const RimPlane below = fit_rim(outer, face.normal, options.rim_tolerance_m);
  const std::optional<RimLevel> margin = nearest_rim_level(outer, below, window_m);
  if (margin && sectors_covered(outer, margin->on_level) >= options.min_margin_sectors &&
      own_margin(depth_m, intrinsics, outer, face.normal, *margin, centre, window_m, options.margin_probe_px,
                 options.enclosed_margin_share)) {
    return margin->level;
  }
  return level;
}

/// A glossy box lying on the face whose rim is read, saturated to its edges: its own edge shows only
/// as a few pixels of the patch's outer rim that mix its top with the face below, well above `level`
/// (more than two windows; a box the patch runs round is level_round_enclosed's). When at least
/// min_higher_margin_px do, on min_margin_sectors sides, with the depth dropping just beyond them,
/// the patch is that box's top. Mixed pixels read below the top, so its level is the nearest of them
/// but one (a single pixel may be noise). `enclosed`: enclosed_by_patch of `rim`.
std::optional<double> level_of_box_on_face(const cv::Mat& depth_m, const CameraIntrinsics& intrinsics,
                                           const SaturationFillOptions& options, const std::vector<RimPixel>& rim,
                                           const std::vector<bool>& enclosed, const RimPlane& face, double level,
                                           const cv::Point2d& centre, double window_m) {
  if (options.min_higher_margin_px <= 0) return std::nullopt;
  std::vector<RimPixel> higher;
  for (std::size_t k = 0; k < rim.size(); ++k) {
    // Along the normal from the sensor: nearer is higher.
    if (!enclosed[k] && face.along[k] < level - 2.0 * window_m) higher.push_back(rim[k]);
  }
  if (static_cast<int>(higher.size()) < std::max(2, options.min_higher_margin_px)) return std::nullopt;
  RimLevel top;
  top.on_level.assign(higher.size(), true);
  top.members = static_cast<std::ptrdiff_t>(higher.size());
  if (sectors_covered(higher, top.on_level) < options.min_margin_sectors) return std::nullopt;
  std::vector<double> along = distances_along(higher, face.normal);
  std::nth_element(along.begin(), along.begin() + 1, along.end());
  top.level = along[1];
  if (!own_margin(depth_m, intrinsics, higher, face.normal, top, centre, window_m, options.margin_probe_px,
                  options.min_margin_share)) {
    return std::nullopt;
  }
  return top.level;
}

}  // namespace

int SaturationFiller::fill(cv::Mat& depth_m, const cv::Mat& amplitude) const {
  if (!options_.enabled || depth_m.empty() || depth_m.type() != CV_32FC1 || amplitude.type() != CV_16UC1 ||
      amplitude.size() != depth_m.size()) {
    return 0;
  }
  cv::Mat amplitude_high;
  cv::compare(amplitude, options_.saturated_amplitude, amplitude_high, cv::CMP_GE);
  const cv::Mat saturated = amplitude_high & (depth_m <= 0.0);
  cv::Mat patches, stats, centroids;
  const int count = cv::connectedComponentsWithStats(saturated, patches, stats, centroids, 8, CV_32S);
  const cv::Mat rim_kernel =
      cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * options_.rim_px + 1, 2 * options_.rim_px + 1));
  int filled = 0;
  // The window of the nearest-level search: the rim's tolerance, or twice the frame's own noise
  // (a single frame's is ~13 mm), read before any patch is filled.
  const double level_window_m = options_.nearest_level && count > 1
                                    ? std::max(options_.rim_tolerance_m, 2.0 * estimate_depth_noise_m(depth_m))
                                    : 0.0;
  for (int patch = 1; patch < count; ++patch) {
    if (stats.at<int>(patch, cv::CC_STAT_AREA) < options_.min_patch_px) continue;
    // Work in the patch's bounding box grown by the rim.
    const cv::Rect box = cv::Rect(stats.at<int>(patch, cv::CC_STAT_LEFT) - options_.rim_px,
                                  stats.at<int>(patch, cv::CC_STAT_TOP) - options_.rim_px,
                                  stats.at<int>(patch, cv::CC_STAT_WIDTH) + 2 * options_.rim_px,
                                  stats.at<int>(patch, cv::CC_STAT_HEIGHT) + 2 * options_.rim_px) &
                         cv::Rect(0, 0, depth_m.cols, depth_m.rows);
    const cv::Mat inside = patches(box) == patch;
    cv::Mat grown;
    cv::dilate(inside, grown, rim_kernel);
    // The rim: measured pixels next to the patch, each with its ray and depth.
    const cv::Point2d centre(centroids.at<double>(patch, 0), centroids.at<double>(patch, 1));
    std::vector<RimPixel> rim;
    for (int v = 0; v < box.height; ++v) {
      for (int u = 0; u < box.width; ++u) {
        const float z = depth_m.at<float>(box.y + v, box.x + u);
        if (!grown.at<std::uint8_t>(v, u) || inside.at<std::uint8_t>(v, u) || !(z > 0.0f)) continue;
        const double angle = std::atan2(box.y + v - centre.y, box.x + u - centre.x);
        const int sector = static_cast<int>(std::floor((angle + kPi) / (kPi / 4.0))) % 8;
        rim.push_back({intrinsics_.unproject({box.x + u, box.y + v}), static_cast<double>(z), sector,
                       cv::Point(box.x + u, box.y + v)});
      }
    }
    if (rim.size() < 4) continue;
    // The face's orientation: level with the bin (boxes lie flat), or square to the ray through
    // the patch's centre (a co-located emitter and sensor see a flat glossy face's highlight
    // centred where its normal points at them; a clipped highlight is off by up to the specular
    // lobe, a few degrees), whichever the rim fits closer.
    RimPlane face = fit_rim(rim, intrinsics_.unproject({centre.x, centre.y}).normalized(), options_.rim_tolerance_m);
    if (level_) {
      const RimPlane level = fit_rim(rim, *level_, options_.rim_tolerance_m);
      if (level.members >= face.members * 4 / 5 && level.rms <= face.rms) face = level;
    }
    if (face.members < 4 || face.distance <= 0.0) continue;
    const bool held_all_round = face.members >= options_.min_rim_share * static_cast<double>(rim.size()) &&
                                sectors_covered(rim, face.on_face) >= options_.min_sectors &&
                                face.rms <= options_.max_rms_m;
    // The rim's nearest level, and whether it is the face's own unsaturated margin: on a few sides,
    // with the depth dropping away just beyond it (a neighbour's edge goes on).
    const std::optional<RimLevel> nearest =
        options_.nearest_level ? nearest_rim_level(rim, face, level_window_m) : std::nullopt;
    const bool own = nearest && sectors_covered(rim, nearest->on_level) >= options_.min_margin_sectors &&
                     own_margin(depth_m, intrinsics_, rim, face.normal, *nearest, centre, level_window_m,
                                options_.margin_probe_px, options_.min_margin_share);
    if (!held_all_round) {
      // No plane all round: a glossy box lying across another, overhanging it, has the box below on
      // some sides and the floor on others. Its own margin still gives its level. Left unfilled, the
      // patch would leave the box below looking free.
      if (!options_.margin_alone || !own) continue;
      face.distance = nearest->level;
    } else if (options_.nearest_level) {
      // The nearest level the rim holds all round is the face's (a small face on a larger box). Held on
      // fewer sides, it is the face's own margin (a glossy box on another, overhanging it on those
      // sides), and otherwise a neighbour's edge.
      if (nearest) {
        const bool all_round =
            static_cast<double>(nearest->members) >= options_.min_rim_share * static_cast<double>(rim.size()) &&
            sectors_covered(rim, nearest->on_level) >= options_.min_sectors;
        if (all_round || own) face.distance = nearest->level;
      }
      // Which rim pixels the patch runs round, read once for both.
      const std::vector<bool> enclosed = enclosed_by_patch(rim, inside, box.tl());
      face.distance = level_round_enclosed(depth_m, intrinsics_, options_, rim, enclosed, face, face.distance, centre,
                                           level_window_m);
      const std::optional<double> on_top = level_of_box_on_face(depth_m, intrinsics_, options_, rim, enclosed, face,
                                                                face.distance, centre, level_window_m);
      if (on_top) face.distance = *on_top;
    }
    for (int v = 0; v < box.height; ++v) {
      for (int u = 0; u < box.width; ++u) {
        if (!inside.at<std::uint8_t>(v, u)) continue;
        const double cosine = face.normal.dot(intrinsics_.unproject({box.x + u, box.y + v}));
        if (cosine <= 0.0) continue;
        depth_m.at<float>(box.y + v, box.x + u) = static_cast<float>(face.distance / cosine);
        ++filled;
      }
    }
  }
  return filled;
}

int HoleFiller::fill(cv::Mat& depth_m) const {
  if (!options_.enabled || depth_m.empty()) return 0;
  int filled = 0;
  const auto spread = static_cast<float>(options_.max_spread_m);
  for (int pass = 0; pass < options_.passes; ++pass) {
    const cv::Mat source = depth_m.clone();
    int filled_this_pass = 0;
    for (int v = 1; v + 1 < source.rows; ++v) {
      for (int u = 1; u + 1 < source.cols; ++u) {
        if (source.at<float>(v, u) > 0.0f) continue;
        int count = 0;
        float sum = 0.0f;
        float lo = std::numeric_limits<float>::max();
        float hi = 0.0f;
        for (int dv = -1; dv <= 1; ++dv) {
          for (int du = -1; du <= 1; ++du) {
            const float z = source.at<float>(v + dv, u + du);
            if (z <= 0.0f) continue;
            ++count;
            sum += z;
            lo = std::min(lo, z);
            hi = std::max(hi, z);
          }
        }
        if (count >= options_.min_neighbours && hi - lo <= spread) {
          depth_m.at<float>(v, u) = sum / static_cast<float>(count);
          ++filled_this_pass;
        }
      }
    }
    filled += filled_this_pass;
    if (filled_this_pass == 0) break;
  }
  return filled;
}

std::vector<Eigen::Vector3f> OrganizedNormals::compute(const OrganizedCloud& cloud, const Eigen::Vector3d& viewpoint,
                                                       double noise_scale) const {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<Eigen::Vector3f> raw(cloud.size(), Eigen::Vector3f(nan, nan, nan));
  const Eigen::Vector3f eye = viewpoint.cast<float>();
  const auto jump = static_cast<float>(options_.max_depth_jump_m * noise_scale);
  const int s = options_.step_px;
  std::vector<float> range(cloud.size(), 0.0f);
  detail::for_each_index(cloud.height, [&](int v) {
    for (int u = 0; u < cloud.width; ++u) {
      const auto i = static_cast<std::size_t>(cloud.index(u, v));
      if (cloud.valid(i)) range[i] = (cloud.points[i] - eye).norm();
    }
  });
  // Two points are continuous when their distances from the sensor agree.
  const auto continuous_at = [&](std::size_t a, std::size_t b) { return std::abs(range[a] - range[b]) < jump; };
  const auto difference = [&](int i, int forward, int backward, bool has_forward, bool has_backward,
                              Eigen::Vector3f& out) {
    const Eigen::Vector3f& p = cloud.points[static_cast<std::size_t>(i)];
    const bool f = has_forward && cloud.valid(static_cast<std::size_t>(forward)) &&
                   continuous_at(static_cast<std::size_t>(i), static_cast<std::size_t>(forward));
    const bool b = has_backward && cloud.valid(static_cast<std::size_t>(backward)) &&
                   continuous_at(static_cast<std::size_t>(i), static_cast<std::size_t>(backward));
    if (f && b) {
      out = cloud.points[static_cast<std::size_t>(forward)] - cloud.points[static_cast<std::size_t>(backward)];
    } else if (f) {
      out = cloud.points[static_cast<std::size_t>(forward)] - p;
    } else if (b) {
      out = p - cloud.points[static_cast<std::size_t>(backward)];
    } else {
      return false;
    }
    return true;
  };
  detail::for_each_index(cloud.height, [&](int v) {
    for (int u = 0; u < cloud.width; ++u) {
      const int i = cloud.index(u, v);
      if (!cloud.valid(static_cast<std::size_t>(i))) continue;
      Eigen::Vector3f dx;
      Eigen::Vector3f dy;
      if (!difference(i, i + s, i - s, u + s < cloud.width, u - s >= 0, dx)) continue;
      if (!difference(i, i + s * cloud.width, i - s * cloud.width, v + s < cloud.height, v - s >= 0, dy)) continue;
      Eigen::Vector3f n = dx.cross(dy);
      const float norm = n.norm();
      if (norm <= 0.0f) continue;
      n /= norm;
      if (n.dot(eye - cloud.points[static_cast<std::size_t>(i)]) < 0.0f) n = -n;
      raw[static_cast<std::size_t>(i)] = n;
    }
  });
  if (!options_.smooth) return raw;
  // A pixel without a normal joins no neighbourhood: a NaN range fails every continuity test.
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (!finite(raw[i])) range[i] = nan;
  }
  std::vector<Eigen::Vector3f> smoothed(cloud.size(), Eigen::Vector3f(nan, nan, nan));
  detail::for_each_index(cloud.height, [&](int v) {
    const int vv_begin = std::max(v - 1, 0), vv_end = std::min(v + 1, cloud.height - 1);
    for (int u = 0; u < cloud.width; ++u) {
      const auto i = static_cast<std::size_t>(cloud.index(u, v));
      if (!finite(raw[i])) continue;
      const float here = range[i];
      Eigen::Vector3f sum = Eigen::Vector3f::Zero();
      // The 3 x 3 neighbourhood clipped to the grid, row by row.
      const int uu_begin = std::max(u - 1, 0), uu_end = std::min(u + 1, cloud.width - 1);
      for (int vv = vv_begin; vv <= vv_end; ++vv) {
        const float* range_row = range.data() + static_cast<std::ptrdiff_t>(vv) * cloud.width;
        const Eigen::Vector3f* normal_row = raw.data() + static_cast<std::ptrdiff_t>(vv) * cloud.width;
        for (int uu = uu_begin; uu <= uu_end; ++uu) {
          if (std::abs(here - range_row[uu]) < jump) sum += normal_row[uu];
        }
      }
      smoothed[i] = sum.normalized();
    }
  });
  return smoothed;
}

double growth_noise_scale(const RegionGrowingOptions& options, double noise_m) {
  if (options.noise_reference_m <= 0.0 || noise_m <= options.noise_reference_m) return 1.0;
  constexpr double kMostScale = 2.0;
  return std::min(kMostScale, std::sqrt(noise_m / options.noise_reference_m));
}

Regions RegionGrower::grow(const OrganizedCloud& cloud, const std::vector<Eigen::Vector3f>& normals,
                           double noise_scale) const {
  Regions regions;
  regions.id.assign(cloud.size(), -1);
  const auto cos_max = static_cast<float>(std::cos(std::min(89.0, options_.max_angle_deg * noise_scale) * kDegToRad));
  const auto max_distance = static_cast<float>(options_.max_plane_distance_m * noise_scale);
  const double max_region_distance = options_.max_region_distance_m * noise_scale;
  std::vector<int> queue;
  queue.reserve(cloud.size());
  std::vector<std::vector<int>> found;
  int next_id = 0;
  const int offsets_u[4] = {1, -1, 0, 0};
  const int offsets_v[4] = {0, 0, 1, -1};
  for (int seed = 0; seed < static_cast<int>(cloud.size()); ++seed) {
    const auto seed_index = static_cast<std::size_t>(seed);
    if (regions.id[seed_index] >= 0 || !finite(normals[seed_index])) continue;
    const int id = next_id;
    int region_label = cloud.labels[seed_index];
    queue.clear();
    queue.push_back(seed);
    regions.id[seed_index] = id;
    // The region's own plane (mean point, mean normal): a ramp of mixed pixels
    // between a box top and the floor is continuous locally but leaves it.
    Eigen::Vector3d point_sum = cloud.points[seed_index].cast<double>();
    Eigen::Vector3d normal_sum = normals[seed_index].cast<double>();
    // That plane, computed again only when a pixel has joined since.
    Eigen::Vector3d region_mean = Eigen::Vector3d::Zero(), region_normal = Eigen::Vector3d::UnitZ();
    bool region_plane_stale = true;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const int i = queue[head];
      const auto ii = static_cast<std::size_t>(i);
      const int u = i % cloud.width;
      const int v = i / cloud.width;
      for (int k = 0; k < 4; ++k) {
        const int uu = u + offsets_u[k];
        const int vv = v + offsets_v[k];
        if (uu < 0 || vv < 0 || uu >= cloud.width || vv >= cloud.height) continue;
        const int j = cloud.index(uu, vv);
        const auto jj = static_cast<std::size_t>(j);
        if (regions.id[jj] >= 0 || !finite(normals[jj])) continue;
        if (normals[ii].dot(normals[jj]) < cos_max) continue;
        if (std::abs(normals[ii].dot(cloud.points[jj] - cloud.points[ii])) > max_distance) continue;
        if (max_region_distance > 0.0) {
          if (region_plane_stale) {
            region_mean = point_sum / static_cast<double>(queue.size());
            region_normal = normal_sum.normalized();
            region_plane_stale = false;
          }
          if (std::abs(region_normal.dot(cloud.points[jj].cast<double>() - region_mean)) > max_region_distance) {
            continue;
          }
        }
        const int label = cloud.labels[jj];
        if (options_.respect_segments && label >= 0) {
          if (region_label >= 0 && label != region_label) continue;
          region_label = label;
        }
        regions.id[jj] = id;
        queue.push_back(j);
        point_sum += cloud.points[jj].cast<double>();
        normal_sum += normals[jj].cast<double>();
        region_plane_stale = true;
      }
    }
    if (static_cast<int>(queue.size()) < options_.min_region_px) {
      for (const int i : queue) regions.id[static_cast<std::size_t>(i)] = -2;  // too small: never reseeded
      continue;
    }
    found.push_back(queue);
    ++next_id;
  }
  for (int& id : regions.id) id = std::max(id, -1);
  // Largest first, with ids renumbered to match.
  std::vector<int> order(found.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return found[static_cast<std::size_t>(a)].size() > found[static_cast<std::size_t>(b)].size();
  });
  std::vector<int> renumber(found.size());
  regions.pixels.reserve(found.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    renumber[static_cast<std::size_t>(order[k])] = static_cast<int>(k);
    regions.pixels.push_back(std::move(found[static_cast<std::size_t>(order[k])]));
  }
  for (int& id : regions.id) {
    if (id >= 0) id = renumber[static_cast<std::size_t>(id)];
  }
  return regions;
}

int dominant_segment(const OrganizedCloud& cloud, const std::vector<int>& region, int segment_count, double min_share) {
  if (segment_count <= 0) return -1;
  std::vector<int> votes(static_cast<std::size_t>(segment_count), 0);
  int labelled = 0;
  for (const int i : region) {
    const int label = cloud.labels[static_cast<std::size_t>(i)];
    if (label < 0 || label >= segment_count) continue;
    ++votes[static_cast<std::size_t>(label)];
    ++labelled;
  }
  const auto best = std::max_element(votes.begin(), votes.end());
  if (labelled == 0 || *best < min_share * labelled) return -1;
  return static_cast<int>(best - votes.begin());
}

SegmentMerger::GapCrossing SegmentMerger::cross_gap(const OrganizedCloud& cloud, const Regions& regions,
                                                    const std::vector<Plane>& planes, int a, int b) const {
  // What the straight line between the two regions' centres crosses besides them.
  const auto centre = [&](int r) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (const int i : regions.pixels[static_cast<std::size_t>(r)])
      sum += Eigen::Vector2d(i % cloud.width, i / cloud.width);
    return Eigen::Vector2d(sum / static_cast<double>(regions.pixels[static_cast<std::size_t>(r)].size()));
  };
  const Eigen::Vector2d ca = centre(a);
  const Eigen::Vector2d cb = centre(b);
  const int samples = static_cast<int>((cb - ca).norm()) + 1;
  GapCrossing crossing;
  for (int k = 0; k <= samples; ++k) {
    const Eigen::Vector2d q = ca + (cb - ca) * (static_cast<double>(k) / samples);
    const int i = cloud.index(static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y())));
    const int id = regions.id[static_cast<std::size_t>(i)];
    if (id == a || id == b || !cloud.valid(static_cast<std::size_t>(i))) continue;
    const double d =
        planes[static_cast<std::size_t>(a)].distance(cloud.points[static_cast<std::size_t>(i)].cast<double>());
    if (d >= options_.min_occluder_height_m) {
      ++crossing.higher;
    } else if (d >= -options_.max_offset_m) {
      ++crossing.level;
    } else {
      ++crossing.lower;
    }
  }
  return crossing;
}

bool SegmentMerger::on_one_level(const OrganizedCloud& cloud, const Regions& regions, const std::vector<Plane>& planes,
                                 std::size_t a, std::size_t b) const {
  if (options_.level_tilt_deg <= 0.0) return false;
  const double cos_level = std::cos(options_.level_tilt_deg * kDegToRad);
  if (std::abs(planes[a].normal.dot(up_)) < cos_level || std::abs(planes[b].normal.dot(up_)) < cos_level) return false;
  if (std::abs(up_.dot(planes[a].centroid - planes[b].centroid)) > options_.max_offset_m) return false;
  std::vector<cv::Point> grid;
  grid.reserve(regions.pixels[a].size() + regions.pixels[b].size());
  for (const std::size_t r : {a, b}) {
    for (const int i : regions.pixels[r]) grid.emplace_back(i % cloud.width, i / cloud.width);
  }
  // The rectangle runs through the outermost pixels' centres: it spans one pixel more each way.
  const cv::RotatedRect rect = cv::minAreaRect(grid);
  const double area = (static_cast<double>(rect.size.width) + 1.0) * (static_cast<double>(rect.size.height) + 1.0);
  return static_cast<double>(grid.size()) >= options_.min_level_fill * area;
}

int SegmentMerger::merge(const OrganizedCloud& cloud, int segment_count, const std::vector<Plane>& planes,
                         Regions& regions) const {
  if (!options_.enabled) return 0;
  const std::size_t n = regions.pixels.size();
  std::vector<int> segment(n);
  for (std::size_t r = 0; r < n; ++r) {
    segment[r] = dominant_segment(cloud, regions.pixels[r], segment_count, options_.min_label_share);
  }
  std::vector<std::size_t> root(n);
  for (std::size_t r = 0; r < n; ++r) root[r] = r;
  const auto find = [&](std::size_t r) {
    while (root[r] != r) r = root[r] = root[root[r]];
    return r;
  };
  const double cos_max = std::cos(options_.max_angle_deg * kDegToRad);
  int joins = 0;
  // Grid bounding boxes, for fragments that no RGB segment covers.
  std::vector<cv::Rect> bounds(n);
  for (std::size_t r = 0; r < n; ++r) {
    int u0 = cloud.width, v0 = cloud.height, u1 = -1, v1 = -1;
    for (const int i : regions.pixels[r]) {
      u0 = std::min(u0, i % cloud.width);
      u1 = std::max(u1, i % cloud.width);
      v0 = std::min(v0, i / cloud.width);
      v1 = std::max(v1, i / cloud.width);
    }
    bounds[r] = cv::Rect(cv::Point(u0 - options_.max_gap_px, v0 - options_.max_gap_px),
                         cv::Point(u1 + options_.max_gap_px + 1, v1 + options_.max_gap_px + 1));
  }
  // Regions are few (tens); pairs are compared directly.
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = a + 1; b < n; ++b) {
      const bool same_segment = segment[a] >= 0 && segment[b] == segment[a];
      const bool unlabelled = segment[a] < 0 && segment[b] < 0;
      if (!same_segment && !unlabelled) continue;
      const bool on_one_plane = std::abs(planes[a].normal.dot(planes[b].normal)) >= cos_max &&
                                std::abs(planes[a].distance(planes[b].centroid)) <= options_.max_offset_m;
      if (!on_one_plane && !on_one_level(cloud, regions, planes, a, b)) continue;
      if (unlabelled) {
        // Fragments of one face: close together with nothing lower between them (two boxes of
        // one height have the floor or a gap between them, however near their grid boxes are),
        // or apart with only something higher between them (a box lying across the face).
        const GapCrossing gap = cross_gap(cloud, regions, planes, static_cast<int>(a), static_cast<int>(b));
        const bool near = (bounds[a] & bounds[b]).area() > 0;
        const bool occluded = gap.higher > 0 && gap.level == 0;
        if (gap.lower > 1 || !(near || occluded)) continue;  // one stray ToF pixel is no gap
      }
      const std::size_t ra = find(a);
      const std::size_t rb = find(b);
      if (ra == rb) continue;
      root[rb] = ra;
      ++joins;
    }
  }
  if (joins == 0) return 0;
  std::vector<std::vector<int>> joined;
  std::vector<int> new_id(n, -1);
  for (std::size_t r = 0; r < n; ++r) {
    const std::size_t top = find(r);
    if (new_id[top] < 0) {
      new_id[top] = static_cast<int>(joined.size());
      joined.emplace_back();
    }
    auto& target = joined[static_cast<std::size_t>(new_id[top])];
    target.insert(target.end(), regions.pixels[r].begin(), regions.pixels[r].end());
  }
  for (int& id : regions.id) {
    if (id >= 0) id = new_id[find(static_cast<std::size_t>(id))];
  }
  regions.pixels = std::move(joined);
  return joins;
}

int StepSplitter::split(const OrganizedCloud& cloud, Regions& regions) const {
  if (!options_.enabled) return 0;
  constexpr double kBin = 0.001;  // the heights' histogram: Otsu's split between its bins
  int cuts = 0;
  const std::size_t count = regions.pixels.size();
  std::vector<int> component;
  struct Bin {
    int n = 0;
    double sum = 0.0, sum_sq = 0.0;
  };
  std::vector<Bin> histogram;
  // Every region pixel's height, once: the histogram and the upper part's search both read it.
  std::vector<double> height(cloud.size(), 0.0);
  // Per grid pixel, whether the upper part's search met it; reset over each region searched.
  std::vector<std::uint8_t> visited(cloud.size(), 0);
  for (std::size_t r = 0; r < count; ++r) {
    for (const int i : regions.pixels[r]) {
      height[static_cast<std::size_t>(i)] = up_.dot(cloud.points[static_cast<std::size_t>(i)].cast<double>());
    }
  }
  for (std::size_t r = 0; r < count; ++r) {
    const std::vector<int>& pixels = regions.pixels[r];
    if (static_cast<int>(pixels.size()) < 2 * options_.min_part_px) continue;
    double low = std::numeric_limits<double>::infinity(), high = -low;
    for (const int i : pixels) {
      low = std::min(low, height[static_cast<std::size_t>(i)]);
      high = std::max(high, height[static_cast<std::size_t>(i)]);
    }
    if (high - low < options_.min_step_m) continue;
    histogram.assign(static_cast<std::size_t>((high - low) / kBin) + 1, Bin{});
    for (const int i : pixels) {
      const double h = height[static_cast<std::size_t>(i)];
      Bin& bin = histogram[static_cast<std::size_t>((h - low) / kBin)];
      ++bin.n;
      bin.sum += h;
      bin.sum_sq += h * h;
    }
    // The split with the least squares about the two levels' means.
    Bin total;
    for (const Bin& bin : histogram) {
      total.n += bin.n;
      total.sum += bin.sum;
      total.sum_sq += bin.sum_sq;
    }
    Bin below;
    double best_ss = std::numeric_limits<double>::infinity(), best_step = 0.0;
    std::size_t best_split = 0;
    for (std::size_t k = 0; k + 1 < histogram.size(); ++k) {
      below.n += histogram[k].n;
      below.sum += histogram[k].sum;
      below.sum_sq += histogram[k].sum_sq;
      const int above_n = total.n - below.n;
      if (below.n < options_.min_part_px || above_n < options_.min_part_px) continue;
      const double above_sum = total.sum - below.sum, above_sq = total.sum_sq - below.sum_sq;
      const double ss = (below.sum_sq - below.sum * below.sum / below.n) + (above_sq - above_sum * above_sum / above_n);
      if (ss < best_ss) {
        best_ss = ss;
        best_split = k;
        best_step = above_sum / above_n - below.sum / below.n;
      }
    }
    if (!std::isfinite(best_ss) || best_step < options_.min_step_m) continue;
    // One plane's noise split in two gives levels 2.7 of their RMS apart (a Gaussian's halves).
    if (best_step < options_.min_separation * std::sqrt(std::max(0.0, best_ss) / total.n)) continue;
    const double threshold = low + kBin * static_cast<double>(best_split + 1);
    // The upper level's largest 4-connected part on the grid becomes the new region.
    const auto upper = [&](int i) {
      return regions.id[static_cast<std::size_t>(i)] == static_cast<int>(r) &&
             height[static_cast<std::size_t>(i)] > threshold;
    };
    std::vector<int> best_part;
    for (const int seed : pixels) {
      if (visited[static_cast<std::size_t>(seed)] || !upper(seed)) continue;
      detail::grow_component(cloud, seed, upper, visited, component);
      if (component.size() > best_part.size()) best_part.swap(component);
    }
    for (const int i : pixels) visited[static_cast<std::size_t>(i)] = 0;  // only its pixels were met
    if (static_cast<int>(best_part.size()) < options_.min_part_px ||
        static_cast<int>(pixels.size() - best_part.size()) < options_.min_part_px) {
      continue;
    }
    const int id = static_cast<int>(regions.pixels.size());
    for (const int i : best_part) regions.id[static_cast<std::size_t>(i)] = id;
    std::vector<int> rest;
    rest.reserve(pixels.size() - best_part.size());
    for (const int i : pixels) {
      if (regions.id[static_cast<std::size_t>(i)] == static_cast<int>(r)) rest.push_back(i);
    }
    regions.pixels[r] = std::move(rest);
    regions.pixels.push_back(std::move(best_part));
    ++cuts;
  }
  return cuts;
}

Plane PlaneFitter::fit(const OrganizedCloud& cloud, const Regions& regions, int region, const Eigen::Vector3d& up,
                       std::vector<Eigen::Vector3f>& support) const {
  const std::vector<int>& pixels = regions.pixels[static_cast<std::size_t>(region)];
  support.clear();
  support.reserve(pixels.size());
  const auto inside = [&](int u, int v) {
    return u >= 0 && v >= 0 && u < cloud.width && v < cloud.height &&
           regions.id[static_cast<std::size_t>(cloud.index(u, v))] == region;
  };
  const auto most = static_cast<std::size_t>(options_.max_points);
  const std::size_t stride = std::max<std::size_t>(1, (pixels.size() + most - 1) / most);
  for (std::size_t k = 0; k < pixels.size(); k += stride) {
    const int i = pixels[k];
    const int u = i % cloud.width;
    const int v = i / cloud.width;
    if (options_.skip_border && !(inside(u + 1, v) && inside(u - 1, v) && inside(u, v + 1) && inside(u, v - 1))) {
      continue;
    }
    support.push_back(cloud.points[static_cast<std::size_t>(i)]);
  }
  if (static_cast<int>(support.size()) < options_.min_points) {
    support.clear();
    for (std::size_t k = 0; k < pixels.size(); k += stride) {
      support.push_back(cloud.points[static_cast<std::size_t>(pixels[k])]);
    }
  }
  Plane plane = fit_plane(support, up);
  for (int round = 0; round < options_.refits; ++round) {
    const double limit = options_.outlier_sigma * std::max(plane.rms_m, 0.0005);
    std::vector<Eigen::Vector3f> kept;
    kept.reserve(support.size());
    for (const auto& p : support) {
      if (std::abs(plane.distance(p.cast<double>())) <= limit) kept.push_back(p);
    }
    if (kept.size() == support.size() || static_cast<int>(kept.size()) < options_.min_points) break;
    support = std::move(kept);
    plane = fit_plane(support, up);
  }
  plane.inliers = static_cast<int>(support.size());
  return plane;
}

FaceOutliner::FaceOutliner(const OutlineOptions& options, const CellCalibration& calibration)
    : options_(options),
      calibration_(calibration),
      T_rgb_base_(rgb_from_base(calibration)),
      depth_pixel_angle_(calibration.depth.fx > 0.0 ? 1.0 / calibration.depth.fx : 0.0) {}

std::vector<cv::Point2f> FaceOutliner::project(const std::vector<Eigen::Vector3d>& base_points) const {
  std::vector<cv::Point2f> pixels;
  pixels.reserve(base_points.size());
  for (const auto& p : base_points) {
    Eigen::Vector2d uv;
    if (project_to_rgb(calibration_.rgb, T_rgb_base_, p, uv)) {
      pixels.emplace_back(static_cast<float>(uv.x()), static_cast<float>(uv.y()));
    }
  }
  return pixels;
}

std::vector<cv::Point2f> FaceOutliner::rectangle_in_rgb(const Face& face) const {
  const Eigen::Vector3d c = face.T_base_face.translation();
  const Eigen::Vector3d ax = face.T_base_face.linear().col(0) * (face.length_m / 2.0);
  const Eigen::Vector3d ay = face.T_base_face.linear().col(1) * (face.width_m / 2.0);
  return project({c + ax + ay, c - ax + ay, c - ax - ay, c + ax - ay});
}

namespace {

/// The pixels of `region` with a 4-neighbour outside it (or on the grid's edge).
std::vector<int> border_pixels(int width, int height, const std::vector<int>& region) {
  std::vector<std::uint8_t> member(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0);
  for (const int i : region) member[static_cast<std::size_t>(i)] = 1;
  const auto in = [&](int u, int v) {
    return u >= 0 && v >= 0 && u < width && v < height && member[row_index(v, width, u)] != 0;
  };
  std::vector<int> border;
  for (const int i : region) {
    const int u = i % width;
    const int v = i / width;
    if (!(in(u + 1, v) && in(u - 1, v) && in(u, v + 1) && in(u, v - 1))) border.push_back(i);
  }
  return border;
}

}  // namespace

Face FaceOutliner::outline(const OrganizedCloud& cloud, const std::vector<int>& region, const Plane& plane,
                           const SegmentationResult& segmentation) const {
  Face face;
  face.rms_m = plane.rms_m;
  // Depth outline: every region pixel near the plane (of the largest regions, the
  // border of those) projected onto it; a sampled outline misses half a pixel
  // footprint on each side.
  std::vector<Eigen::Vector3d> on_plane;
  on_plane.reserve(region.size());
  // Pixels of the edge ramp (mixed pixels sliding down the box side) lie well
  // off the plane and would widen the outline and shift its centre.
  const double max_residual = options_.max_residual_rms > 0.0 ? std::max(options_.max_residual_rms * plane.rms_m, 0.003)
                                                              : std::numeric_limits<double>::infinity();
  std::vector<int> near_plane;
  near_plane.reserve(region.size());
  for (const int i : region) {
    if (std::abs(plane.distance(cloud.points[static_cast<std::size_t>(i)].cast<double>())) <= max_residual) {
      near_plane.push_back(i);
    }
  }
  // Of the largest regions, the border of what is left: the ramp is off the plane, and the
  // pixels inside it are then the outline's.
  if (static_cast<int>(near_plane.size()) > options_.border_only_above_px) {
    near_plane = border_pixels(cloud.width, cloud.height, near_plane);
  }
  for (const int i : near_plane) {
    const Eigen::Vector3d p = cloud.points[static_cast<std::size_t>(i)].cast<double>();
    on_plane.push_back(p - plane.normal * plane.distance(p));
  }
  if (on_plane.size() < 3) {
    on_plane.clear();
    for (const int i : region) {
      const Eigen::Vector3d p = cloud.points[static_cast<std::size_t>(i)].cast<double>();
      on_plane.push_back(p - plane.normal * plane.distance(p));
    }
  }
  const double range_m = (plane.centroid - calibration_.T_base_depth.translation()).norm();
  frame_from_outline(on_plane, plane, 0.5 * range_m * depth_pixel_angle_, face);
  double agreement = 0.0;

  // The RGB segment most of the region's pixels fall in.
  if (options_.use_rgb && !segmentation.segments.empty()) {
    const int segment =
        dominant_segment(cloud, region, static_cast<int>(segmentation.segments.size()), options_.min_label_share);
    if (segment >= 0) {
      const Segment& seg = segmentation.segments[static_cast<std::size_t>(segment)];
      std::vector<Eigen::Vector3d> rgb_outline;
      if (seg.polygon.size() >= 3 &&
          back_project_onto_plane(calibration_.rgb, T_rgb_base_, seg.polygon, plane, rgb_outline)) {
        Face candidate = face;
        frame_from_outline(rgb_outline, plane, 0.0, candidate);
        const double mismatch =
            std::max(std::abs(candidate.length_m - face.length_m), std::abs(candidate.width_m - face.width_m));
        if (mismatch <= options_.max_size_mismatch_m) {
          candidate.rgb_outline = true;
          candidate.segment = segment;
          candidate.mask_rgb_polygon = seg.polygon;
          agreement = 1.0 - 0.5 * mismatch / std::max(options_.max_size_mismatch_m, 1e-6);
          face = std::move(candidate);
        } else {
          face.segment = segment;
        }
      }
    }
  }
  if (face.mask_rgb_polygon.empty()) {
    face.mask_rgb_polygon = rectangle_in_rgb(face);
    agreement = 0.4;
  }
  const double fit_quality = std::exp(-(plane.rms_m / 0.004) * (plane.rms_m / 0.004));
  face.confidence = std::clamp(0.5 * fit_quality + 0.5 * agreement, 0.0, 1.0);
  return face;
}

SeamSplitter::SeamSplitter(const SeamSplitOptions& options, const CellCalibration& calibration)
    : options_(options), calibration_(calibration), T_rgb_base_(rgb_from_base(calibration)) {}

bool SeamSplitter::find_seam(const Face& face, const cv::Mat& bgr, int axis, const std::vector<PrintLine>& print_lines,
                             double& position, double& strength) const {
  // Along `axis` (0 = long side x, 1 = short side y) every millimetre; across it a set of lines.
  const double along = axis == 0 ? face.length_m : face.width_m;
  const double across = axis == 0 ? face.width_m : face.length_m;
  if (along < 2.0 * options_.min_part_m) return false;
  const Eigen::Vector3d a = face.T_base_face.linear().col(axis);
  const Eigen::Vector3d b = face.T_base_face.linear().col(1 - axis);
  const Eigen::Vector3d c = face.T_base_face.translation();
  constexpr double kStep = 0.001;
  constexpr int kLines = 15;
  const int steps = static_cast<int>(along / kStep);
  const int offset = std::max(1, static_cast<int>(std::lround(options_.valley_offset_m / kStep)));
  // B, G, R of each sample, channel by channel; a negative grey marks a sample off the image.
  // `mid_greys` lie half a step after each sample: a dark seam one RGB pixel (0.5 mm) wide falls
  // between millimetre samples, and the nearest of them reads little of it.
  const auto samples = row_index(steps, kLines);
  std::array<std::vector<float>, 3> channels{std::vector<float>(samples, 0.0f), std::vector<float>(samples, 0.0f),
                                             std::vector<float>(samples, 0.0f)};
  std::vector<float> greys(samples, -1.0f);
  std::vector<float> mid_greys(samples, -1.0f);
  // The sample lines run over the middle 80 % of the face, `across` its extent.
  const auto line_offset = [&](int line) { return (-0.4 + 0.8 * line / (kLines - 1)) * across; };
  // Each line is projected every kKnot samples and taken as straight in between: over 8 mm the
  // lens distortion bends it by far less than a pixel.
  constexpr int kKnot = 8;
  // Knot j lies at sample kKnot * j, the last one at the line's last sample.
  const int knots = (steps - 1) / kKnot + 2;
  std::vector<Eigen::Vector2d> knot_uv(static_cast<std::size_t>(knots));
  std::vector<std::uint8_t> knot_seen(static_cast<std::size_t>(knots));
  for (int line = 0; line < kLines; ++line) {
    const double s = line_offset(line);
    for (int j = 0; j < knots; ++j) {
      const int k = std::min(j * kKnot, steps - 1);
      const auto at = static_cast<std::size_t>(j);
      knot_seen[at] =
          project_to_rgb(calibration_.rgb, T_rgb_base_, c + a * (-along / 2.0 + (k + 0.5) * kStep) + b * s, knot_uv[at])
              ? 1
              : 0;
    }
    for (int k0 = 0; k0 < steps; k0 += kKnot) {
      const int k1 = std::min(k0 + kKnot, steps - 1);
      const auto segment = static_cast<std::size_t>(k0 / kKnot);
      if (knot_seen[segment] == 0 || knot_seen[segment + 1] == 0) continue;
      const Eigen::Vector2d& uv0 = knot_uv[segment];
      const Eigen::Vector2d& uv1 = knot_uv[segment + 1];
      // The segment's end is read by the next segment, as its start, when there is one to read it.
      const bool next_reads_end = k0 + kKnot < steps && knot_seen[segment + 1] != 0 && knot_seen[segment + 2] != 0;
      const int last = next_reads_end ? k1 - 1 : k1;
      const auto read = [&](int k, double between) -> std::optional<std::array<float, 3>> {
        const double f = k1 > k0 ? (k + between - k0) / (k1 - k0) : 0.0;
        const Eigen::Vector2d uv = uv0 + (uv1 - uv0) * f;
        std::array<float, 3> colour;
        if (!detail::colour_at(bgr, cv::Point2d(uv.x(), uv.y()), colour)) return std::nullopt;
        return colour;
      };
      for (int k = k0; k <= last; ++k) {
        const auto i = row_index(line, steps, k);
        if (const auto colour = read(k, 0.0)) {
          for (std::size_t ch = 0; ch < 3; ++ch) channels[ch][i] = (*colour)[ch];
          greys[i] = detail::grey_of(*colour);
        }
        if (k + 1 >= steps) continue;
        if (const auto colour = read(k, 0.5)) mid_greys[i] = detail::grey_of(*colour);
      }
    }
  }
  // The face's axes come from a depth outline and can be off by a degree or two, so the
  // seam is searched as a line that may cross the sample lines obliquely.
  const int first = static_cast<int>(options_.min_part_m / kStep);
  const int margin = std::max(first, offset) + 1;
  const double max_slope = std::tan(options_.max_slope_deg * kDegToRad);
  const double slope_step = 0.5 * kStep / (0.8 * across);  // half a sample across the whole span
  const int slope_count = static_cast<int>(std::floor(max_slope / slope_step));
  // Where the face's depth points lie, on a grid of kCell over its rectangle (grown by a cell, the
  // ToF's pixels being ~6.5 mm apart): a colour line between two boxes of one height has the face
  // on both sides, the edge of a higher box lying over the face (its side seen as a band of another
  // colour) has it on one. A dark line needs no such check (a shadow is darker than a box side).
  // Built when the first colour line is seen; without support points every sample counts.
  constexpr double kCell = 0.005;
  const int cells_along = static_cast<int>(std::ceil(along / kCell)) + 1;
  const int cells_across = static_cast<int>(std::ceil(across / kCell)) + 1;
  const int side_cells = static_cast<int>(std::lround(options_.support_offset_m / kCell));
  std::vector<std::uint8_t> occupied;
  const auto build_occupancy = [&] {
    std::vector<std::uint8_t> seen(static_cast<std::size_t>(cells_along * cells_across), 0);
    for (const Eigen::Vector3f& point : face.support) {
      const Eigen::Vector3d d = point.cast<double>() - c;
      const int i = static_cast<int>(std::floor((d.dot(a) + along / 2.0) / kCell));
      const int j = static_cast<int>(std::floor((d.dot(b) + across / 2.0) / kCell));
      if (i >= 0 && i < cells_along && j >= 0 && j < cells_across) {
        seen[row_index(j, cells_along, i)] = 1;
      }
    }
    occupied.assign(seen.size(), 0);
    for (int j = 0; j < cells_across; ++j) {
      for (int i = 0; i < cells_along; ++i) {
        bool any = false;
        for (int jj = std::max(0, j - 1); jj <= std::min(cells_across - 1, j + 1) && !any; ++jj) {
          for (int ii = std::max(0, i - 1); ii <= std::min(cells_along - 1, i + 1) && !any; ++ii) {
            any = seen[row_index(jj, cells_along, ii)] != 0;
          }
        }
        occupied[row_index(j, cells_along, i)] = any ? 1 : 0;
      }
    }
  };
  const auto face_on_both_sides = [&](int line, int at) {
    if (face.support.empty() || side_cells == 0) return true;
    if (occupied.empty()) build_occupancy();
    const int i = static_cast<int>(std::floor(((at + 0.5) * kStep) / kCell));
    const int j = static_cast<int>(std::floor((line_offset(line) + across / 2.0) / kCell));
    const auto on = [&](int ii) {
      return ii >= 0 && ii < cells_along && j >= 0 && j < cells_across && occupied[row_index(j, cells_along, ii)] != 0;
    };
    return on(i - side_cells) && on(i + side_cells);
  };
  // The valley at each sample of each line, once for all slopes: how much darker than the
  // darker side the darkest of the centre samples (three, and the two between them) is, so that a
  // seam between samples is not missed. Where it is shallower, how far the centre samples differ from both sides in the
  // channel where they differ most, darker or brighter than both, scaled to the grey threshold:
  // the gap between two boxes pressed together can show the floor, as bright as the boxes but of
  // another hue; the edge of a tape or a print, one side's colour running on, differs from one
  // side only. Kept as each line's row of valleys, 0 where neither reaches min_valley or a sample
  // is off the image, and a row of flags, 1 where there is one: a slope's seen lines and valley
  // sums then come from shifted rows added whole (contiguous, vectorised), the candidates' counts
  // of changes from a second look at the few lines that pass.
  const auto colour_scale = static_cast<float>(options_.min_valley / options_.min_colour_valley);
  std::vector<double> valleys(samples, 0.0);
  std::vector<int> has_valley(samples, 0);
  std::vector<float> line_contrast(static_cast<std::size_t>(steps));
  for (int line = 0; line < kLines; ++line) {
    const auto first_sample = row_index(line, steps);
    // The colour line's contrast at every sample, channel by channel (branch-free: vectorised).
    std::fill(line_contrast.begin(), line_contrast.end(), 0.0f);
    for (const std::vector<float>& channel : channels) {
      const float* x = channel.data() + first_sample;
      float* most = line_contrast.data();
      int at = offset;
#if CV_SIMD128
      // Four samples at a time (OpenCV's universal intrinsics); the scalar loop below takes the rest.
      for (; at + offset + cv::v_float32x4::nlanes <= steps; at += cv::v_float32x4::nlanes) {
        const cv::v_float32x4 before = cv::v_load(x + at - 1), here = cv::v_load(x + at),
                              after = cv::v_load(x + at + 1);
        const cv::v_float32x4 l = cv::v_load(x + at - offset), r = cv::v_load(x + at + offset);
        const cv::v_float32x4 darkest = cv::v_min(cv::v_min(before, here), after);
        const cv::v_float32x4 brightest = cv::v_max(cv::v_max(before, here), after);
        const cv::v_float32x4 contrast = cv::v_max(cv::v_min(l, r) - darkest, brightest - cv::v_max(l, r));
        cv::v_store(most + at, cv::v_max(cv::v_load(most + at), contrast));
      }
#endif
      for (; at + offset < steps; ++at) {
        const float darkest = std::min(std::min(x[at - 1], x[at]), x[at + 1]);
        const float brightest = std::max(std::max(x[at - 1], x[at]), x[at + 1]);
        const float l = x[at - offset], r = x[at + offset];
        const float contrast = std::max(std::min(l, r) - darkest, brightest - std::max(l, r));
        most[at] = std::max(most[at], contrast);
      }
    }
    const float* row = &greys[first_sample];
    const float* mid_row = &mid_greys[first_sample];
    for (int at = offset; at + offset < steps; ++at) {
      const float centre = std::min({row[at - 1], row[at], row[at + 1], mid_row[at - 1], mid_row[at]});
      const float left = row[at - offset];
      const float right = row[at + offset];
      if (centre < 0.0f || left < 0.0f || right < 0.0f) continue;
      const std::size_t i = first_sample + static_cast<std::size_t>(at);
      const auto valley = static_cast<double>(std::min(left, right) - centre);
      const auto colour_valley = static_cast<double>(line_contrast[static_cast<std::size_t>(at)] * colour_scale);
      const float lightest = std::max({row[at - 1], row[at], row[at + 1]});
      const auto light_rise = static_cast<double>(lightest - std::max(left, right));
      if (valley >= options_.min_valley) {
        valleys[i] = valley;
        has_valley[i] = 1;
      } else if (colour_valley >= options_.min_valley && light_rise <= options_.max_light_rise &&
                 face_on_both_sides(line, at)) {
        valleys[i] = colour_valley;
        has_valley[i] = 1;
      }
    }
  }
  // Strong grey changes (at least min_valley from one sample to the next) along each line, as
  // prefix counts: a seam between two boxes has a few near it, the bars of a barcode or a print
  // pattern many.
  std::vector<int> changes(static_cast<std::size_t>((steps + 1) * kLines), 0);
  for (int line = 0; line < kLines; ++line) {
    const float* row = &greys[row_index(line, steps)];
    int* count = &changes[row_index(line, steps + 1)];
    for (int at = 0; at < steps; ++at) {
      const bool strong = at + 1 < steps && row[at] >= 0.0f && row[at + 1] >= 0.0f &&
                          static_cast<double>(std::abs(row[at + 1] - row[at])) >= options_.min_valley;
      count[at + 1] = count[at] + (strong ? 1 : 0);
    }
  }
  const int window = static_cast<int>(std::lround(options_.pattern_window_m / kStep));
  // Each sample's count of strong changes within the window, once for all slopes.
  std::vector<int> pattern(samples);
  std::vector<int> on_both_sides(samples);
  for (int line = 0; line < kLines; ++line) {
    const int* count = &changes[row_index(line, steps + 1)];
    for (int at = 0; at < steps; ++at) {
      pattern[row_index(line, steps, at)] = count[std::min(steps, at + window + 1)] - count[std::max(0, at - window)];
      // Of those beyond the seam's sides (past its own), the fewer on one side: the print of two boxes
      // lies on both sides of the seam between them, the bars of a barcode on one side of its last.
      const int before = count[std::max(0, at - offset)] - count[std::max(0, at - window)];
      const int after = count[std::min(steps, at + window + 1)] - count[std::min(steps, at + offset)];
      on_both_sides[row_index(line, steps, at)] = std::min(before, after);
    }
  }
  // Seam positions within reach of a cut read again as print are not taken where that cut ran
  // across this axis over most of the face's extent: the same line may be a seam between other boxes.
  std::vector<std::uint8_t> near_print;
  for (const PrintLine& line : print_lines) {
    if (std::abs(line.across.dot(a)) < std::cos(options_.max_slope_deg * kDegToRad)) continue;
    const double centre_along = (c - line.middle).dot(line.along);
    const double overlap = std::min(centre_along + across / 2.0, line.half_length) -
                           std::max(centre_along - across / 2.0, -line.half_length);
    if (overlap < across / 2.0) continue;
    near_print.resize(static_cast<std::size_t>(steps), 0);
    const double at = (line.middle - c).dot(a);
    constexpr double reach = 0.006;  // the recheck searched the line within 6 mm of the cut
    for (int k = std::max(0, static_cast<int>(std::floor((at - reach + along / 2.0) / kStep)));
         k < std::min(steps, static_cast<int>(std::ceil((at + reach + along / 2.0) / kStep)) + 1); ++k) {
      near_print[static_cast<std::size_t>(k)] = 1;
    }
  }
  std::vector<double> depth_sums(static_cast<std::size_t>(steps));
  std::vector<int> seen_counts(static_cast<std::size_t>(steps));
  std::array<int, kLines> near_changes{};
  std::array<int, kLines> near_both_sides{};
  bool found = false;
  strength = 0.0;
  std::array<int, kLines> shift{};
  for (int slope_index = -slope_count; slope_index <= slope_count; ++slope_index) {
    for (int line = 0; line < kLines; ++line) {
      shift[static_cast<std::size_t>(line)] =
          static_cast<int>(std::lround(slope_index * slope_step * line_offset(line) / kStep));
    }
    std::fill(depth_sums.begin(), depth_sums.end(), 0.0);
    std::fill(seen_counts.begin(), seen_counts.end(), 0);
    for (int line = 0; line < kLines; ++line) {
      // Seam position k reads sample k + shift of this line, which must keep its sides on the line.
      const int line_shift = shift[static_cast<std::size_t>(line)];
      const int lo = std::max(margin, offset - line_shift);
      const int hi = std::min(steps - margin, steps - offset - line_shift);
      const std::size_t row = row_index(line, steps);
      detail::add_shifted_row(valleys.data() + row, has_valley.data() + row, line_shift, lo, hi, depth_sums.data(),
                              seen_counts.data());
    }
    for (int k = margin; k < steps - margin; ++k) {
      const int seen = seen_counts[static_cast<std::size_t>(k)];
      const double depth_sum = depth_sums[static_cast<std::size_t>(k)];
      if (seen < options_.min_span_share * kLines || depth_sum / seen <= strength) continue;
      if (!near_print.empty() && near_print[static_cast<std::size_t>(k)] != 0) continue;
      int listed = 0;
      for (int line = 0; line < kLines; ++line) {
        const int at = k + shift[static_cast<std::size_t>(line)];
        if (at - offset < 0 || at + offset >= steps) continue;
        const auto i = row_index(line, steps, at);
        if (has_valley[i] == 0) continue;
        near_changes[static_cast<std::size_t>(listed)] = pattern[i];
        near_both_sides[static_cast<std::size_t>(listed)] = on_both_sides[i];
        ++listed;
      }
      // The median line's count of strong changes near the seam.
      const auto middle = near_changes.begin() + seen / 2;
      std::nth_element(near_changes.begin(), middle, near_changes.begin() + seen);
      int most_changes = options_.max_pattern_changes;
      if (*middle > most_changes && seen >= options_.full_span_share * kLines) {
        const auto both_middle = near_both_sides.begin() + seen / 2;
        std::nth_element(near_both_sides.begin(), both_middle, near_both_sides.begin() + seen);
        if (*both_middle > 0) most_changes = options_.full_span_changes;
      }
      if (*middle > most_changes) continue;
      strength = depth_sum / seen;
      position = -along / 2.0 + (k + 0.5) * kStep;
      found = true;
    }
  }
  return found;
}

std::vector<Face> SeamSplitter::split(const Face& face, const cv::Mat& bgr) const {
  if (!options_.enabled || bgr.empty() || options_.max_cuts == 0) return {face};
  // A cut read again as print is joined, and the face is cut again without it: the seam it was
  // taken for may lie a few millimetres beside it, weaker than the print line.
  std::vector<PrintLine> print_lines;
  std::vector<Face> parts;
  for (int pass = 0; pass <= options_.max_cuts; ++pass) {
    parts = cut(face, bgr, print_lines);
    if (parts.size() <= 1) break;
    const std::size_t known = print_lines.size();
    join_print_cuts(face, bgr, parts, print_lines);
    if (print_lines.size() == known) break;
  }
  return parts;
}

std::vector<Face> SeamSplitter::cut(const Face& face, const cv::Mat& bgr,
                                    const std::vector<PrintLine>& print_lines) const {
  std::vector<Face> done;
  std::vector<std::pair<Face, int>> todo{{face, 0}};
  while (!todo.empty()) {
    auto [current, cuts] = std::move(todo.back());
    todo.pop_back();
    double best_position = 0.0, best_strength = 0.0;
    int best_axis = -1;
    for (int axis = 0; axis < 2 && cuts < options_.max_cuts; ++axis) {
      double position = 0.0, strength = 0.0;
      if (find_seam(current, bgr, axis, print_lines, position, strength) && strength > best_strength) {
        best_strength = strength;
        best_position = position;
        best_axis = axis;
      }
    }
    if (best_axis < 0) {
      done.push_back(std::move(current));
      continue;
    }
    const double extent = best_axis == 0 ? current.length_m : current.width_m;
    const Eigen::Vector3d axis = current.T_base_face.linear().col(best_axis);
    for (const double side : {-1.0, 1.0}) {
      Face part = current;
      const double lo = side < 0 ? -extent / 2.0 : best_position;
      const double hi = side < 0 ? best_position : extent / 2.0;
      part.T_base_face.translation() = current.T_base_face.translation() + axis * ((lo + hi) / 2.0);
      part.length_m = best_axis == 0 ? hi - lo : current.length_m;
      part.width_m = best_axis == 0 ? current.width_m : hi - lo;
      keep_long_side_on_x(part);
      part.support.clear();
      const Transform inverse = part.T_base_face.inverse();
      for (const auto& p : current.support) {
        const Eigen::Vector3d q = inverse * p.cast<double>();
        if (std::abs(q.x()) <= part.length_m / 2.0 && std::abs(q.y()) <= part.width_m / 2.0) part.support.push_back(p);
      }
      part.mask_rgb_polygon.clear();
      part.rgb_outline = true;
      todo.emplace_back(std::move(part), cuts + 1);
    }
  }
  return done;
}

SeamSplitter::CutReading SeamSplitter::read_cut(const Face& face, const cv::Mat& bgr, int axis, double position,
                                                double from, double to) const {
  // Lines across the cut every 0.5 mm (an RGB pixel at the bin), 18 mm to each side: room for the
  // line's offset and slope and for the sides read 4-10 mm beyond it.
  constexpr int kLines = 31;
  constexpr double kStep = 0.0005;
  constexpr int kHalf = 36;
  constexpr int kSamples = 2 * kHalf + 1;
  constexpr int kKnot = 8;  // projected every 4 mm, straight between
  const Eigen::Vector3d a = face.T_base_face.linear().col(axis);
  const Eigen::Vector3d b = face.T_base_face.linear().col(1 - axis);
  const Eigen::Vector3d c = face.T_base_face.translation();
  std::array<std::vector<float>, 3> channels;
  for (auto& channel : channels) channel.assign(row_index(kLines, kSamples), 0.0f);
  std::vector<float> greys(row_index(kLines, kSamples), -1.0f);
  std::array<double, kLines> line_at{};
  for (int line = 0; line < kLines; ++line) {
    const double s = from + (to - from) * line / (kLines - 1);
    line_at[static_cast<std::size_t>(line)] = s;
    for (int k0 = 0; k0 + 1 < kSamples; k0 += kKnot) {
      const int k1 = std::min(k0 + kKnot, kSamples - 1);
      Eigen::Vector2d uv0, uv1;
      if (!project_to_rgb(calibration_.rgb, T_rgb_base_, c + a * (position + (k0 - kHalf) * kStep) + b * s, uv0) ||
          !project_to_rgb(calibration_.rgb, T_rgb_base_, c + a * (position + (k1 - kHalf) * kStep) + b * s, uv1)) {
        continue;
      }
      for (int k = k0; k <= k1; ++k) {
        const Eigen::Vector2d uv = uv0 + (uv1 - uv0) * (static_cast<double>(k - k0) / (k1 - k0));
        std::array<float, 3> colour;
        if (!detail::colour_at(bgr, cv::Point2d(uv.x(), uv.y()), colour)) continue;
        const auto i = row_index(line, kSamples, k);
        for (std::size_t ch = 0; ch < 3; ++ch) channels[ch][i] = colour[ch];
        greys[i] = detail::grey_of(colour);
      }
    }
  }
  // The line through the cut is searched with its offset within 6 mm and its slope within
  // max_slope_deg (the cut was made square to the face's axis; the seam may cross it obliquely):
  // each slope's sample index of the line's centre on each line, once for all offsets.
  constexpr int kWindow = 4;
  constexpr int kShiftMost = 12;
  const double middle = (from + to) / 2.0;
  const double half_span = std::max(std::abs(to - from) / 2.0, 1e-3);
  const double slope_step = kStep / half_span;  // half a millimetre at the ends
  const int slopes = static_cast<int>(std::floor(std::tan(options_.max_slope_deg * kDegToRad) / slope_step));
  std::vector<int> slope_centre(static_cast<std::size_t>((2 * slopes + 1) * kLines));
  int reach = 0;
  for (int slope = -slopes; slope <= slopes; ++slope) {
    for (int line = 0; line < kLines; ++line) {
      const double along = (line_at[static_cast<std::size_t>(line)] - middle) * slope * slope_step;
      const int centre = kHalf + static_cast<int>(std::lround(along / kStep));
      slope_centre[row_index(slope + slopes, kLines, line)] = centre;
      reach = std::max(reach, std::abs(centre - kHalf));
    }
  }
  reach += kShiftMost + kWindow;
  // Where each line sees a seam: darker than both sides (valley_offset_m out) by min_valley, or one
  // channel darker or brighter than both by min_colour_valley, the centre within 0.5 mm; as prefix
  // counts, over the samples a searched line's window can reach.
  const int offset = static_cast<int>(std::lround(options_.valley_offset_m / kStep));
  constexpr int kCentre = 1;
  const int first_seen = std::max(0, kHalf - reach), last_seen = std::min(kSamples - 1, kHalf + reach);
  std::vector<int> seen_before(static_cast<std::size_t>(kLines * (kSamples + 1)), 0);
  for (int line = 0; line < kLines; ++line) {
    const float* grey = &greys[row_index(line, kSamples)];
    int* count = &seen_before[row_index(line, kSamples + 1)];
    for (int k = 0; k < kSamples; ++k) {
      bool sees = false;
      if (k >= first_seen && k <= last_seen && k - offset >= 0 && k + offset < kSamples && grey[k - offset] >= 0.0f &&
          grey[k + offset] >= 0.0f) {
        float darkest = 255.0f;
        bool whole = true;
        for (int j = std::max(0, k - kCentre); j <= std::min(kSamples - 1, k + kCentre); ++j) {
          whole = whole && grey[j] >= 0.0f;
          darkest = std::min(darkest, grey[j]);
        }
        if (whole) {
          sees = static_cast<double>(std::min(grey[k - offset], grey[k + offset]) - darkest) >= options_.min_valley;
          for (std::size_t ch = 0; ch < 3 && !sees; ++ch) {
            const float* x = &channels[ch][row_index(line, kSamples)];
            float low = 255.0f, high = 0.0f;
            for (int j = std::max(0, k - kCentre); j <= std::min(kSamples - 1, k + kCentre); ++j) {
              low = std::min(low, x[j]);
              high = std::max(high, x[j]);
            }
            const float l = x[k - offset], r = x[k + offset];
            const float contrast = std::max(std::min(l, r) - low, high - std::max(l, r));
            sees = static_cast<double>(contrast) >= options_.min_colour_valley;
          }
        }
      }
      count[k + 1] = count[k] + (sees ? 1 : 0);
    }
  }
  // The line that the most lines see within 2 mm of.
  const auto centre_of = [&](int line, int shift, int slope) {
    return shift + slope_centre[row_index(slope + slopes, kLines, line)];
  };
  int best_seen = -1, best_shift = 0, best_slope = 0;
  for (int shift = -kShiftMost; shift <= kShiftMost; ++shift) {
    for (int slope = -slopes; slope <= slopes; ++slope) {
      int seen = 0;
      for (int line = 0; line < kLines; ++line) {
        const int k = centre_of(line, shift, slope);
        const int lo = std::clamp(k - kWindow, 0, kSamples), hi = std::clamp(k + kWindow + 1, 0, kSamples);
        const int* count = &seen_before[row_index(line, kSamples + 1)];
        if (count[hi] > count[lo]) ++seen;
      }
      // Of equal counts, the line nearest the cut as made.
      const bool nearer = std::abs(shift) + std::abs(slope) < std::abs(best_shift) + std::abs(best_slope);
      if (seen > best_seen || (seen == best_seen && nearer)) {
        best_seen = seen;
        best_shift = shift;
        best_slope = slope;
      }
    }
  }
  CutReading reading;
  reading.share = static_cast<double>(best_seen) / kLines;
  // Each line's greys over its own darker side (its median 4-10 mm out), the lines' median of that at
  // each distance from the line, and its darkest within 1.5 mm. Print beside the seam on some lines
  // only (a black patch on one box) makes those lines' darker side as dark as the gap, and a median
  // of the greys themselves read such seams as print; over each line's own side, the lines with a
  // light side still show the gap dark.
  constexpr int kProfile = 20, kNear = 3, kSideFrom = 8;
  std::vector<float> darker_side(static_cast<std::size_t>(kLines), -1.0f);
  std::vector<float> column;
  for (int line = 0; line < kLines; ++line) {
    const float* grey = &greys[row_index(line, kSamples)];
    const int centre = centre_of(line, best_shift, best_slope);
    float darker = 256.0f;
    for (const int sign : {-1, 1}) {
      column.clear();
      for (int r = kSideFrom; r <= kProfile; ++r) {
        const int k = centre + sign * r;
        if (k >= 0 && k < kSamples && grey[k] >= 0.0f) column.push_back(grey[k]);
      }
      if (column.empty()) {
        darker = -1.0f;
        break;
      }
      const auto mid = column.begin() + static_cast<std::ptrdiff_t>(column.size() / 2);
      std::nth_element(column.begin(), mid, column.end());
      darker = std::min(darker, *mid);
    }
    darker_side[static_cast<std::size_t>(line)] = darker;
  }
  float darkest = std::numeric_limits<float>::infinity();
  for (int r = -kNear; r <= kNear; ++r) {
    column.clear();
    for (int line = 0; line < kLines; ++line) {
      const float side = darker_side[static_cast<std::size_t>(line)];
      const int k = centre_of(line, best_shift, best_slope) + r;
      // A side black or unread says nothing of how dark the line is.
      if (side < 1.0f || k < 0 || k >= kSamples) continue;
      const float grey = greys[row_index(line, kSamples, k)];
      if (grey >= 0.0f) column.push_back(grey / side);
    }
    if (2 * static_cast<int>(column.size()) < kLines) continue;
    const auto mid = column.begin() + static_cast<std::ptrdiff_t>(column.size() / 2);
    std::nth_element(column.begin(), mid, column.end());
    darkest = std::min(darkest, *mid);
  }
  // Unread on most lines: nothing says it is dark, so the share alone decides.
  reading.dark_ratio = std::isfinite(darkest) ? static_cast<double>(darkest) : 1.0;
  return reading;
}

void SeamSplitter::join_print_cuts(const Face& face, const cv::Mat& bgr, std::vector<Face>& parts,
                                   std::vector<PrintLine>& print_lines) const {
  if (options_.recheck_share <= 0.0 && options_.recheck_light_share <= 0.0) return;
  // Each part as a rectangle on the face's own axes: the parts of a cut share a side there.
  const Eigen::Vector3d x0 = face.T_base_face.linear().col(0);
  const Eigen::Vector3d y0 = face.T_base_face.linear().col(1);
  const Eigen::Vector3d c0 = face.T_base_face.translation();
  struct Span {
    std::array<double, 2> lo, hi;  ///< along x0 and y0
  };
  const auto span_of = [&](const Face& part) {
    const Eigen::Vector3d d = part.T_base_face.translation() - c0;
    const bool turned = std::abs(part.T_base_face.linear().col(0).dot(x0)) < 0.5;
    const double hx = (turned ? part.width_m : part.length_m) / 2.0;
    const double hy = (turned ? part.length_m : part.width_m) / 2.0;
    return Span{{d.dot(x0) - hx, d.dot(y0) - hy}, {d.dot(x0) + hx, d.dot(y0) + hy}};
  };
  constexpr double kSame = 1e-4;
  bool joined = true;
  while (joined && parts.size() > 1) {
    joined = false;
    for (std::size_t i = 0; i < parts.size() && !joined; ++i) {
      for (std::size_t j = 0; j < parts.size() && !joined; ++j) {
        if (i == j) continue;
        const Span a = span_of(parts[i]), b = span_of(parts[j]);
        for (int axis = 0; axis < 2 && !joined; ++axis) {
          // b follows a along `axis`, and both have the same extent across it: their union is a rectangle.
          const int other = 1 - axis;
          if (std::abs(a.hi[static_cast<std::size_t>(axis)] - b.lo[static_cast<std::size_t>(axis)]) > kSame ||
              std::abs(a.lo[static_cast<std::size_t>(other)] - b.lo[static_cast<std::size_t>(other)]) > kSame ||
              std::abs(a.hi[static_cast<std::size_t>(other)] - b.hi[static_cast<std::size_t>(other)]) > kSame) {
            continue;
          }
          const CutReading reading =
              read_cut(face, bgr, axis, a.hi[static_cast<std::size_t>(axis)], a.lo[static_cast<std::size_t>(other)],
                       a.hi[static_cast<std::size_t>(other)]);
          // Print: on too few lines and not dark, or on most lines but as light as its sides (a hue line).
          const bool print =
              (reading.share < options_.recheck_share && reading.dark_ratio > options_.recheck_dark_ratio) ||
              (reading.share < options_.recheck_light_share && reading.dark_ratio > options_.recheck_light_ratio);
          if (!print) continue;
          const Eigen::Vector3d across = axis == 0 ? x0 : y0;
          const Eigen::Vector3d along = axis == 0 ? y0 : x0;
          const double from = a.lo[static_cast<std::size_t>(other)], to = a.hi[static_cast<std::size_t>(other)];
          print_lines.push_back({c0 + across * a.hi[static_cast<std::size_t>(axis)] + along * ((from + to) / 2.0),
                                 across, along, (to - from) / 2.0});
          // The union, as the split would have left it without this cut.
          Span both = a;
          both.hi[static_cast<std::size_t>(axis)] = b.hi[static_cast<std::size_t>(axis)];
          const bool whole = std::abs(both.lo[0] + face.length_m / 2.0) < kSame &&
                             std::abs(both.hi[0] - face.length_m / 2.0) < kSame &&
                             std::abs(both.lo[1] + face.width_m / 2.0) < kSame &&
                             std::abs(both.hi[1] - face.width_m / 2.0) < kSame;
          Face merged = face;
          if (!whole) {
            merged.T_base_face.translation() =
                c0 + x0 * ((both.lo[0] + both.hi[0]) / 2.0) + y0 * ((both.lo[1] + both.hi[1]) / 2.0);
            double length = both.hi[0] - both.lo[0];
            double width = both.hi[1] - both.lo[1];
            if (width > length) {
              std::swap(length, width);
              merged.T_base_face.linear().col(0) = y0;
              merged.T_base_face.linear().col(1) = face.T_base_face.linear().col(2).cross(y0);
            }
            merged.length_m = length;
            merged.width_m = width;
            merged.support = parts[i].support;
            merged.support.insert(merged.support.end(), parts[j].support.begin(), parts[j].support.end());
            merged.mask_rgb_polygon.clear();
            merged.rgb_outline = true;
          }
          parts[std::min(i, j)] = std::move(merged);
          parts.erase(parts.begin() + static_cast<std::ptrdiff_t>(std::max(i, j)));
          joined = true;
        }
      }
    }
  }
}

}  // namespace binpick::vision

namespace binpick::vision {

namespace {

/// Area of a contour over the area of its minimum-area rectangle (both on pixel centres); 0 when degenerate.
double rectangle_fill(const std::vector<cv::Point>& contour) {
  if (contour.size() < 3) return 0.0;
  const cv::RotatedRect rect = cv::minAreaRect(contour);
  const double rect_area = static_cast<double>(rect.size.width) * static_cast<double>(rect.size.height);
  return rect_area > 1.0 ? cv::contourArea(contour) / rect_area : 0.0;
}

/// The largest external contour of a binary mask.
std::vector<cv::Point> largest_contour(const cv::Mat& mask) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::size_t best = 0;
  double best_area = -1.0;
  for (std::size_t k = 0; k < contours.size(); ++k) {
    const double area = cv::contourArea(contours[k]);
    if (area > best_area) {
      best_area = area;
      best = k;
    }
  }
  return contours.empty() ? std::vector<cv::Point>{} : contours[best];
}

/// A cut of a region's mask along one line into two parts: the smaller one's label and how well both fill their
/// rectangles.
struct Cut {
  cv::Mat labels;
  int part_b = -1;  ///< the smaller part's label (the new region); -1: no cut
  int part_b_pixels = 0;
  double fill = 0.0;
};

Cut cut_along(const cv::Mat& mask, const cv::Point2f& from, const cv::Point2f& to, int min_part_pixels,
              int thickness = 2) {
  Cut cut;
  cv::Mat parts = mask.clone();
  cv::line(parts, from, to, cv::Scalar(0), thickness, cv::LINE_8);
  cv::Mat stats, centroids;
  const int count = cv::connectedComponentsWithStats(parts, cut.labels, stats, centroids, 4, CV_32S);
  std::vector<std::pair<int, int>> by_area;  // (pixels, label)
  for (int label = 1; label < count; ++label) {
    const int area = stats.at<int>(label, cv::CC_STAT_AREA);
    if (area >= min_part_pixels) by_area.emplace_back(area, label);
  }
  // Two parts exactly: a line that leaves a third sizeable piece has not cut one corner off.
  if (by_area.size() != 2) return cut;
  std::sort(by_area.rbegin(), by_area.rend());
  cut.part_b = by_area[1].second;
  cut.part_b_pixels = by_area[1].first;
  double weighted = 0.0;
  for (int k = 0; k < 2; ++k) {
    const cv::Mat part = cut.labels == by_area[static_cast<std::size_t>(k)].second;
    weighted += rectangle_fill(largest_contour(part)) * by_area[static_cast<std::size_t>(k)].first;
  }
  cut.fill = weighted / (by_area[0].first + by_area[1].first);
  return cut;
}

/// The region's plane point at a fractional grid position, from the four pixels around it; false
/// where one of them has no depth.
bool plane_point_at(const OrganizedCloud& cloud, const Plane& plane, cv::Point2f at, Eigen::Vector3d& out) {
  const int u = static_cast<int>(std::floor(at.x)), v = static_cast<int>(std::floor(at.y));
  if (u < 0 || v < 0 || u + 1 >= cloud.width || v + 1 >= cloud.height) return false;
  const auto fu = static_cast<double>(at.x - static_cast<float>(u)),
             fv = static_cast<double>(at.y - static_cast<float>(v));
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& [du, dv, w] : {std::tuple{0, 0, (1.0 - fu) * (1.0 - fv)}, std::tuple{1, 0, fu * (1.0 - fv)},
                                  std::tuple{0, 1, (1.0 - fu) * fv}, std::tuple{1, 1, fu * fv}}) {
    const auto i = static_cast<std::size_t>(cloud.index(u + du, v + dv));
    if (!cloud.valid(i)) return false;
    sum += w * cloud.points[i].cast<double>();
  }
  out = sum - plane.normal * plane.distance(sum);
  return true;
}

/// Share of the samples, every half grid pixel where a cut line runs over the region (`mask`, whose
/// pixel (0, 0) is the grid's `origin`; the line in the mask's coordinates), at which the colour
/// image shows a seam along it: within 3.5 mm of the line (it runs through pixel centres, 6.5 mm
/// apart, and the seam between them) a grey level `min_valley` darker than both sides, read 4.5 to
/// 6 mm away. Read on the region's plane, not on the noisy depth.
double seam_share_along(const OrganizedCloud& cloud, const cv::Mat& mask, cv::Point2f origin, const Plane& plane,
                        cv::Point2f from, cv::Point2f to, const cv::Mat& bgr, const CameraIntrinsics& rgb,
                        const Transform& T_rgb_base, double min_valley) {
  const cv::Point2f d = to - from;
  const float length = std::hypot(d.x, d.y);
  if (length <= 0.0f) return 0.0;
  const cv::Point2f step = d / length;
  constexpr double kMm = 0.001;
  int samples = 0, seams = 0;
  for (float t = 0.0f; t <= length; t += 0.5f) {
    const cv::Point2f on_mask = from + step * t;
    const int x = static_cast<int>(std::lround(on_mask.x)), y = static_cast<int>(std::lround(on_mask.y));
    if (x < 0 || y < 0 || x >= mask.cols || y >= mask.rows || mask.at<std::uint8_t>(y, x) == 0) continue;
    const cv::Point2f at = on_mask + origin;
    Eigen::Vector3d p, ahead;
    if (!plane_point_at(cloud, plane, at, p) || !plane_point_at(cloud, plane, at + step, ahead)) continue;
    const Eigen::Vector3d across = plane.normal.cross(ahead - p).normalized();
    std::array<float, 25> grey{};  // every 0.5 mm from -6 to 6 mm
    bool read = true;
    for (std::size_t k = 0; k < grey.size() && read; ++k) {
      Eigen::Vector2d uv;
      std::array<float, 3> colour{};
      const double offset = (static_cast<double>(k) - 12.0) * 0.5 * kMm;
      read = project_to_rgb(rgb, T_rgb_base, p + across * offset, uv) &&
             detail::colour_at(bgr, cv::Point2d(uv.x(), uv.y()), colour);
      grey[k] = detail::grey_of(colour);
    }
    if (!read) continue;
    ++samples;
    const float left = (grey[0] + grey[1] + grey[2] + grey[3]) / 4.0f;
    const float right = (grey[21] + grey[22] + grey[23] + grey[24]) / 4.0f;
    const float centre = *std::min_element(grey.begin() + 5, grey.begin() + 20);
    if (static_cast<double>(std::min(left, right) - centre) >= min_valley) ++seams;
  }
  return samples > 0 ? static_cast<double>(seams) / samples : 0.0;
}

}  // namespace

ConcaveSplitter::ConcaveSplitter(const ConcaveSplitOptions& options, const CellCalibration& calibration)
    : options_(options), calibration_(calibration), T_rgb_base_(rgb_from_base(calibration)) {}

int ConcaveSplitter::split(const OrganizedCloud& cloud, const OrganizedCloud& measured,
                           const std::vector<Plane>& planes, Regions& regions, const cv::Mat& bgr) const {
  if (!options_.enabled || planes.size() != regions.pixels.size()) return 0;
  std::vector<Plane> plane_of = planes;
  std::vector<int> cuts_of(regions.pixels.size(), 0);
  int cuts = 0;
  constexpr int kPad = 2;
  std::size_t r = 0;
  while (r < regions.pixels.size()) {
    const std::vector<int>& pixels = regions.pixels[r];
    const int n = static_cast<int>(pixels.size());
    if (n < options_.min_region_pixels || n > options_.max_region_pixels || cuts_of[r] >= options_.max_cuts) {
      ++r;
      continue;
    }
    int x0 = cloud.width, y0 = cloud.height, x1 = -1, y1 = -1;
    for (const int i : pixels) {
      x0 = std::min(x0, i % cloud.width);
      x1 = std::max(x1, i % cloud.width);
      y0 = std::min(y0, i / cloud.width);
      y1 = std::max(y1, i / cloud.width);
    }
    cv::Mat mask(y1 - y0 + 1 + 2 * kPad, x1 - x0 + 1 + 2 * kPad, CV_8UC1, cv::Scalar(0));
    for (const int i : pixels) mask.at<std::uint8_t>(i / cloud.width - y0 + kPad, i % cloud.width - x0 + kPad) = 255;
    // Dropout holes and ragged borders are not concave corners.
    cv::Mat solid;
    cv::morphologyEx(mask, solid, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
    const std::vector<cv::Point> contour = largest_contour(solid);
    const double fill = rectangle_fill(contour);
    std::vector<cv::Vec4i> defects;
    if (fill > 0.0 && fill < options_.max_fill && contour.size() >= 8) {
      std::vector<int> hull;
      cv::convexHull(contour, hull, false, false);
      try {
        if (hull.size() >= 3) cv::convexityDefects(contour, hull, defects);
      } catch (const cv::Exception&) {
        defects.clear();  // a self-touching contour: left as it is
      }
    }
    std::erase_if(defects, [&](const cv::Vec4i& d) { return d[3] / 256.0 < options_.min_defect_px; });
    if (defects.empty()) {
      ++r;
      continue;
    }
    std::sort(defects.begin(), defects.end(), [](const cv::Vec4i& a, const cv::Vec4i& b) { return a[3] > b[3]; });
    // The concavity must be seen, and not higher: a higher box lying on the region makes a covered
    // face, and a glossy face's saturated part leaves a hole without depth, not a second box.
    std::vector<cv::Point> hull_points;
    cv::convexHull(contour, hull_points);
    cv::Mat in_hull(mask.size(), CV_8UC1, cv::Scalar(0));
    cv::fillConvexPoly(in_hull, hull_points, cv::Scalar(255));
    int missing = 0, seen = 0, higher = 0;
    for (int y = 0; y < in_hull.rows; ++y) {
      for (int x = 0; x < in_hull.cols; ++x) {
        if (in_hull.at<std::uint8_t>(y, x) == 0 || mask.at<std::uint8_t>(y, x) != 0) continue;
        const int gx = x + x0 - kPad, gy = y + y0 - kPad;
        if (gx < 0 || gy < 0 || gx >= cloud.width || gy >= cloud.height) continue;
        ++missing;
        const auto i = static_cast<std::size_t>(cloud.index(gx, gy));
        if (!cloud.valid(i)) continue;
        ++seen;
        if (plane_of[r].distance(cloud.points[i].cast<double>()) > options_.occluder_height_m) ++higher;
      }
    }
    if (seen * 2 < missing || higher * 4 > seen) {
      ++r;
      continue;
    }
    // Cuts: between the two deepest concave corners, and from the deepest one along either side meeting there.
    const auto at = [&](int k) {
      const int m = static_cast<int>(contour.size());
      return cv::Point2f(contour[static_cast<std::size_t>(((k % m) + m) % m)]);
    };
    const float reach = static_cast<float>(mask.cols + mask.rows);
    std::vector<std::pair<cv::Point2f, cv::Point2f>> lines;
    const cv::Point2f corner = at(defects[0][2]);
    if (defects.size() >= 2) {
      const cv::Point2f other = at(defects[1][2]);
      const cv::Point2f d = other - corner;
      const float length = std::hypot(d.x, d.y);
      if (length > 0.0f) lines.emplace_back(corner - d * (2.0f / length), other + d * (2.0f / length));
    }
    constexpr int kSideSpan = 4;     // contour points over which a side's direction is read
    std::vector<cv::Point2f> sides;  // unit directions of the sides meeting at the deepest corner
    for (const cv::Point2f& side : {corner - at(defects[0][2] - kSideSpan), corner - at(defects[0][2] + kSideSpan)}) {
      const float length = std::hypot(side.x, side.y);
      if (length <= 0.0f) continue;
      sides.push_back(side / length);
      lines.emplace_back(corner, corner + side * (reach / length));
    }
    // The sides read over a few contour points turn with a ragged border; the boxes' edges run
    // along the region's rectangle, so the cuts through the corner along its two axes are tried
    // too. Such a line may also run through one box with a notch (a corner lost in shadow): it is
    // taken only where the two parts' tops differ, as two touching boxes' do, or where the colour
    // image shows the boundary between them (below).
    const std::size_t side_lines = lines.size();
    const float rect_angle = cv::minAreaRect(contour).angle * static_cast<float>(kPi / 180.0);
    const auto cos_side = static_cast<float>(std::cos(options_.side_axis_deg * kPi / 180.0));
    std::array<bool, 2> axis_along_side{};
    for (const cv::Point2f axis : {cv::Point2f(std::cos(rect_angle), std::sin(rect_angle)),
                                   cv::Point2f(-std::sin(rect_angle), std::cos(rect_angle))}) {
      axis_along_side[lines.size() - side_lines] =
          options_.side_axis_deg > 0.0 && std::any_of(sides.begin(), sides.end(), [&](const cv::Point2f& side) {
            return std::abs(side.dot(axis)) >= cos_side;
          });
      lines.emplace_back(corner - axis * reach, corner + axis * reach);
    }
    const auto step_between_parts = [&](const Cut& cut) {
      std::array<double, 2> sum{};
      std::array<int, 2> count{};
      for (const int i : pixels) {
        if (!measured.valid(static_cast<std::size_t>(i))) continue;
        const std::size_t side =
            cut.labels.at<int>(i / cloud.width - y0 + kPad, i % cloud.width - x0 + kPad) == cut.part_b ? 1 : 0;
        sum[side] += plane_of[r].distance(measured.points[static_cast<std::size_t>(i)].cast<double>());
        ++count[side];
      }
      return count[0] > 0 && count[1] > 0 ? std::abs(sum[1] / count[1] - sum[0] / count[0]) : 0.0;
    };
    // Without the step, a cut along an axis is taken where a side read at the corner runs along it,
    // the part it cuts off is as large as the sides' own cuts leave, and the colour image shows a
    // seam along it (touching boxes' rounded edges): of the cuts that make rectangles of an L of
    // boxes, the shape alone cannot tell the one between them.
    const cv::Point2f origin(static_cast<float>(x0 - kPad), static_cast<float>(y0 - kPad));
    const auto along_a_seen_side = [&](std::size_t k, const Cut& cut) {
      return !bgr.empty() && axis_along_side[k - side_lines] && cut.part_b_pixels >= options_.min_part_pixels &&
             seam_share_along(cloud, mask, origin, plane_of[r], lines[k].first, lines[k].second, bgr, calibration_.rgb,
                              T_rgb_base_, options_.min_seam_valley) >= options_.min_seam_share;
    };
    Cut best;
    for (std::size_t k = 0; k < lines.size(); ++k) {
      // Along an axis the part cut off can be a neighbour's ledge a few pixels wide, which a
      // two-pixel line would eat into; a one-pixel 8-connected line already parts 4-connected pixels.
      Cut cut = k < side_lines ? cut_along(mask, lines[k].first, lines[k].second, options_.min_part_pixels)
                               : cut_along(mask, lines[k].first, lines[k].second, options_.min_part_pixels / 2, 1);
      if (cut.part_b < 0 || cut.fill <= best.fill) continue;
      if (k >= side_lines && step_between_parts(cut) < options_.min_axis_step_m && !along_a_seen_side(k, cut)) {
        continue;
      }
      best = std::move(cut);
    }
    if (best.part_b < 0 || best.fill < fill + options_.min_gain) {
      ++r;
      continue;
    }
    const int part = static_cast<int>(regions.pixels.size());
    std::vector<int> kept, moved;
    for (const int i : regions.pixels[r]) {
      const int label = best.labels.at<int>(i / cloud.width - y0 + kPad, i % cloud.width - x0 + kPad);
      (label == best.part_b ? moved : kept).push_back(i);
    }
    for (const int i : moved) regions.id[static_cast<std::size_t>(i)] = part;
    regions.pixels[r] = std::move(kept);
    regions.pixels.push_back(std::move(moved));
    plane_of.push_back(plane_of[r]);
    cuts_of.push_back(cuts_of[r] + 1);
    ++cuts_of[r];
    ++cuts;  // r is looked at again: a region may need a second cut
  }
  return cuts;
}

}  // namespace binpick::vision
