#include "binpick/vision/edge_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <optional>
#include <utility>
#include <vector>

#include "image_sampling.hpp"
#include "row_index.hpp"
#include "shifted_rows.hpp"
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

namespace binpick::vision {

using detail::colour_at;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;

/// One side of the rectangle found in the image: shift outwards and slope, both on the face's plane.
struct SideLine {
  double shift_m = 0.0;
  double slope = 0.0;  ///< outward shift per metre along the side
  double edge_share = 0.0;
  bool snapped = false;
};

/// 2D point where two lines u = a0 + a1 * v (x sides) and v = b0 + b1 * u (y sides) meet.
Eigen::Vector2d intersect(double a0, double a1, double b0, double b1) {
  // u = a0 + a1 (b0 + b1 u)  =>  u (1 - a1 b1) = a0 + a1 b0
  const double denominator = 1.0 - a1 * b1;
  const double u = (a0 + a1 * b0) / (std::abs(denominator) > 1e-9 ? denominator : 1e-9);
  return {u, b0 + b1 * u};
}

/// A depth point and its weight (inverse noise variance, up to a constant).
struct WeightedPoint {
  Eigen::Vector3d p;
  double w;
  Eigen::Vector3d in_depth;  ///< p in the depth camera's frame, for the inverse-depth fit
};

/// Weighted least-squares plane, and what the fit knows of its own tilt error.
struct WeightedPlane {
  Plane plane;
  Eigen::Matrix2d moments = Eigen::Matrix2d::Zero();  ///< sum of w d d^T of in-plane offsets (e1, e2)
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitX(), e2 = Eigen::Vector3d::UnitY();
  double variance = 0.0;  ///< of a unit-weight residual
};

/// Sums over weighted depth points from which their plane follows: a part's sums are the whole's
/// minus the rest's, so the parts of a face are fitted without a pass over their points each.
/// Offsets d are taken from a common origin near the points (precision of the second moments).
struct PlaneSums {
  int count = 0;
  double weight = 0.0;                                       ///< sum of w
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero();        ///< sum of w d
  Eigen::Matrix3d weighted_outer = Eigen::Matrix3d::Zero();  ///< sum of w d d^T
  Eigen::Vector3d plain = Eigen::Vector3d::Zero();           ///< sum of d
  Eigen::Matrix3d plain_outer = Eigen::Matrix3d::Zero();     ///< sum of d d^T
  Eigen::Matrix3d rays = Eigen::Matrix3d::Zero();            ///< normal equations of the inverse-depth fit
  Eigen::Vector3d rays_rhs = Eigen::Vector3d::Zero();

  void add(const WeightedPoint& q, const Eigen::Vector3d& origin) {
    const Eigen::Vector3d d = q.p - origin;
    ++count;
    weight += q.w;
    weighted += q.w * d;
    weighted_outer += q.w * d * d.transpose();
    plain += d;
    plain_outer += d * d.transpose();
    const Eigen::Vector3d& c = q.in_depth;
    if (c.z() <= 0.0) return;
    const Eigen::Vector3d ray(c.x() / c.z(), c.y() / c.z(), 1.0);
    const double z2 = c.z() * c.z();
    const double w = q.w * z2 * z2;
    rays += w * ray * ray.transpose();
    rays_rhs += w * ray / c.z();
  }

  PlaneSums minus(const PlaneSums& part) const {
    PlaneSums rest = *this;
    rest.count -= part.count;
    rest.weight -= part.weight;
    rest.weighted -= part.weighted;
    rest.weighted_outer -= part.weighted_outer;
    rest.plain -= part.plain;
    rest.plain_outer -= part.plain_outer;
    rest.rays -= part.rays;
    rest.rays_rhs -= part.rays_rhs;
    return rest;
  }
};

/// Weighted plane through depth points whose noise lies along their sensor rays, from their sums.
///
/// A principal-component (total least squares) fit assumes isotropic noise; on a
/// small face the ToF's range noise (about 1 cm at 1.2 m) is as large as the
/// face's own extent after the inset, and the smallest principal axis then
/// swings tens of degrees. Instead the fit uses that a plane n.q = c is linear
/// in inverse depth: 1/z = (n_x x/z + n_y y/z + n_z) / c, with the ray
/// coordinates x/z, y/z free of range noise; a weighted least-squares fit of
/// 1/z (variance var(z) / z^4) gives the plane without the tilt bias.
WeightedPlane plane_from_sums(const PlaneSums& sums, const Eigen::Vector3d& origin, const Eigen::Vector3d& up,
                              const Transform& T_depth_base) {
  WeightedPlane out;
  if (sums.count < 3 || sums.weight <= 0.0) return out;
  const Eigen::Vector3d mean_offset = sums.weighted / sums.weight;
  const Eigen::Vector3d mean = origin + mean_offset;
  const Eigen::LDLT<Eigen::Matrix3d> solver(sums.rays);
  const Eigen::Vector3d n_over_c = solver.solve(sums.rays_rhs);
  if (solver.info() != Eigen::Success || !n_over_c.allFinite() || n_over_c.norm() < 1e-9) return out;
  Eigen::Vector3d normal = (T_depth_base.linear().transpose() * n_over_c).normalized();
  if (normal.dot(up) < 0.0) normal = -normal;
  // A point of the fitted plane: the foot of the perpendicular from the sensor.
  const Eigen::Vector3d foot_cam = n_over_c / n_over_c.squaredNorm();
  const Eigen::Vector3d foot = T_depth_base.inverse() * foot_cam;
  out.plane.normal = normal;
  out.plane.centroid = mean - normal * normal.dot(mean - foot);
  out.plane.inliers = sums.count;
  // In-plane axes: any orthonormal pair; the long one of the spread reads best in a trace.
  const Eigen::Matrix3d covariance = sums.weighted_outer / sums.weight - mean_offset * mean_offset.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> spread(covariance);
  Eigen::Vector3d e1 = spread.eigenvectors().col(2);
  e1 -= normal * normal.dot(e1);
  if (e1.norm() < 1e-9) e1 = normal.unitOrthogonal();
  out.e1 = e1.normalized();
  out.e2 = normal.cross(out.e1);
  // Second moments about the plane's centroid, from those about the origin.
  const Eigen::Vector3d k = out.plane.centroid - origin;
  const Eigen::Matrix3d about_weighted = sums.weighted_outer - sums.weighted * k.transpose() -
                                         k * sums.weighted.transpose() + sums.weight * k * k.transpose();
  const Eigen::Matrix3d about_plain = sums.plain_outer - sums.plain * k.transpose() - k * sums.plain.transpose() +
                                      static_cast<double>(sums.count) * k * k.transpose();
  Eigen::Matrix<double, 2, 3> in_plane;
  in_plane.row(0) = out.e1.transpose();
  in_plane.row(1) = out.e2.transpose();
  out.moments = in_plane * about_weighted * in_plane.transpose();
  const double unbiased = std::max(0.0, normal.dot(about_weighted * normal));
  const double plain = std::max(0.0, normal.dot(about_plain * normal));
  out.variance = unbiased / std::max<double>(1.0, static_cast<double>(sums.count) - 3.0);
  out.plane.rms_m = std::sqrt(plain / static_cast<double>(sums.count));
  return out;
}

/// The weighted plane of `points` (see plane_from_sums).
WeightedPlane weighted_plane(const std::vector<WeightedPoint>& points, const Eigen::Vector3d& up,
                             const Transform& T_depth_base) {
  if (points.empty()) return {};
  const Eigen::Vector3d origin = points.front().p;
  PlaneSums sums;
  for (const auto& q : points) sums.add(q, origin);
  return plane_from_sums(sums, origin, up, T_depth_base);
}

/// Weighted plane, refitted without residuals beyond `sigma` of their own expected noise.
WeightedPlane robust_plane(std::vector<WeightedPoint>& points, const Eigen::Vector3d& up, double sigma,
                           const Transform& T_depth_base) {
  WeightedPlane fit = weighted_plane(points, up, T_depth_base);
  for (int round = 0; round < 3; ++round) {
    const double unit_sigma = std::sqrt(std::max(fit.variance, 1e-12));
    std::vector<WeightedPoint> kept;
    kept.reserve(points.size());
    for (const auto& q : points) {
      // A point of weight w has noise unit_sigma / sqrt(w); at least 2 mm is never an outlier.
      const double limit = std::max(sigma * unit_sigma / std::sqrt(q.w), 0.002);
      if (std::abs(fit.plane.distance(q.p)) <= limit) kept.push_back(q);
    }
    if (kept.size() == points.size() || kept.size() < 8) break;
    WeightedPlane refit = weighted_plane(kept, up, T_depth_base);
    if (refit.plane.inliers == 0) break;  // degenerate: the last good fit stands
    points = std::move(kept);
    fit = refit;
  }
  return fit;
}

/// A plane's tilt as slopes along (e1, e2) of a reference frame, and their covariance.
struct Tilt {
  Eigen::Vector2d slope = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();
};

Tilt tilt_in(const WeightedPlane& fit, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2, const Eigen::Vector3d& n) {
  Tilt out;
  const Eigen::Vector3d& m = fit.plane.normal;
  const double along = m.dot(n);
  out.slope = Eigen::Vector2d(m.dot(e1), m.dot(e2)) / along;
  // The fit's slope covariance is variance * moments^-1 in its own in-plane axes; turned into (e1, e2).
  const Eigen::Matrix2d own = fit.variance * fit.moments.inverse();
  Eigen::Matrix2d turn;
  turn << e1.dot(fit.e1), e1.dot(fit.e2), e2.dot(fit.e1), e2.dot(fit.e2);
  out.covariance = turn * own * turn.transpose();
  return out;
}

/// The largest angle between the planes of two parts of `points` (cut along the face's axes at a
/// third, half and two thirds) whose tilts differ by at least `min_chi2`; 0 when no cut does.
double fold_deg(const std::vector<WeightedPoint>& points, const WeightedPlane& whole, const Eigen::Matrix3d& axes,
                double min_chi2, const Transform& T_depth_base) {
  constexpr int kMinPart = 12;
  if (min_chi2 <= 0.0 || points.size() < 2 * static_cast<std::size_t>(kMinPart)) return 0.0;
  const Eigen::Vector3d& n = whole.plane.normal;
  const Eigen::Vector3d origin = points.front().p;
  PlaneSums all;
  for (const auto& q : points) all.add(q, origin);
  double fold = 0.0;
  std::vector<double> along(points.size());
  std::vector<std::size_t> order(points.size());
  for (int axis = 0; axis < 2; ++axis) {
    const Eigen::Vector3d direction = axes.col(axis);
    for (std::size_t k = 0; k < points.size(); ++k) along[k] = direction.dot(points[k].p);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return along[a] < along[b]; });
    // Each cut keeps the points at or below the value a third, half and two thirds up the order.
    std::array<std::size_t, 3> low_counts{};
    const std::array<double, 3> shares{1.0 / 3.0, 0.5, 2.0 / 3.0};
    for (std::size_t c = 0; c < shares.size(); ++c) {
      const double cut = along[order[static_cast<std::size_t>(shares[c] * static_cast<double>(points.size() - 1))]];
      low_counts[c] =
          static_cast<std::size_t>(std::upper_bound(order.begin(), order.end(), cut,
                                                    [&](double value, std::size_t i) { return value < along[i]; }) -
                                   order.begin());
    }
    PlaneSums low;
    std::size_t taken = 0;
    for (const std::size_t low_count : low_counts) {
      for (; taken < low_count; ++taken) low.add(points[order[taken]], origin);
      const PlaneSums high = all.minus(low);
      if (low.count < kMinPart || high.count < kMinPart) continue;
      const WeightedPlane a = plane_from_sums(low, origin, n, T_depth_base);
      const WeightedPlane b = plane_from_sums(high, origin, n, T_depth_base);
      if (a.plane.inliers == 0 || b.plane.inliers == 0) continue;
      if (std::abs(a.moments.determinant()) < 1e-18 || std::abs(b.moments.determinant()) < 1e-18) continue;
      const Tilt ta = tilt_in(a, whole.e1, whole.e2, n);
      const Tilt tb = tilt_in(b, whole.e1, whole.e2, n);
      const Eigen::Vector2d difference = ta.slope - tb.slope;
      const Eigen::Matrix2d covariance = ta.covariance + tb.covariance;
      if (std::abs(covariance.determinant()) < 1e-24) continue;
      const double chi2 = difference.dot(covariance.inverse() * difference);
      if (chi2 < min_chi2) continue;
      const double angle = std::acos(std::clamp(a.plane.normal.dot(b.plane.normal), -1.0, 1.0)) / kDegToRad;
      fold = std::max(fold, angle);
    }
  }
  return fold;
}

/// Moves each side of `face` (u+, u-, v+, v-) out by `out_m` (in where negative), on the face's plane;
/// both sides of an axis may move, and the face keeps what lies between them.
void move_sides_out(Face& face, const std::array<double, 4>& out_m) {
  const Eigen::Matrix3d axes = face.T_base_face.linear();
  const double du = (out_m[0] - out_m[1]) / 2.0, dv = (out_m[2] - out_m[3]) / 2.0;
  face.T_base_face.translation() += axes.col(0) * du + axes.col(1) * dv;
  face.length_m += out_m[0] + out_m[1];
  face.width_m += out_m[2] + out_m[3];
  keep_long_side_on_x(face);
}

}  // namespace

EdgeFitter::EdgeFitter(const EdgeFitOptions& options, const CellCalibration& calibration)
    : options_(options),
      calibration_(calibration),
      T_rgb_base_(rgb_from_base(calibration)),
      T_base_rgb_(T_rgb_base_.inverse()),
      T_depth_base_(calibration.T_base_depth.inverse()) {
  schema::validate(options_, "perception.fast.edge_fit");
}

bool EdgeFitter::to_pixel(const Eigen::Vector3d& p, cv::Point2d& uv) const {
  Eigen::Vector2d pixel;
  if (!project_to_rgb(calibration_.rgb, T_rgb_base_, p, pixel)) return false;
  uv = {pixel.x(), pixel.y()};
  return true;
}

std::optional<std::size_t> EdgeFitter::depth_grid_pixel(const OrganizedCloud& cloud, const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = T_depth_base_ * p;
  if (q.z() <= 0.0) return std::nullopt;
  const Eigen::Vector2d uv = calibration_.depth.project(q);
  const int x = static_cast<int>(std::lround(uv.x()));
  const int y = static_cast<int>(std::lround(uv.y()));
  if (x < 0 || y < 0 || x >= cloud.width || y >= cloud.height) return std::nullopt;
  return static_cast<std::size_t>(cloud.index(x, y));
}

std::optional<std::size_t> EdgeFitter::depth_pixel(const OrganizedCloud& cloud, const Eigen::Vector3d& p) const {
  const std::optional<std::size_t> index = depth_grid_pixel(cloud, p);
  if (!index || !cloud.valid(*index)) return std::nullopt;
  return index;
}

void EdgeFitter::read_border(Face& face, const OrganizedCloud& cloud) const {
  const Eigen::Matrix3d axes = face.T_base_face.linear();
  const Eigen::Vector3d centre = face.T_base_face.translation();
  const Eigen::Vector3d up = axes.col(2);
  const Eigen::Vector3d sensor = calibration_.T_base_depth.translation();
  const double half_l = face.length_m / 2.0 + options_.border_offset_m;
  const double half_w = face.width_m / 2.0 + options_.border_offset_m;
  constexpr double kSpacing = 0.005;
  // Per side: samples read, higher ones, and the outline length where the face's own level goes on.
  struct Side {
    int seen = 0;
    int higher = 0;
    double level_m = 0.0;
  };
  std::array<Side, 4> sides{};
  double hidden_m2 = 0.0;
  std::optional<Transform> bin_from_base;
  if (calibration_.bin) bin_from_base = calibration_.bin->T_base_bin.inverse();
  // (u, v) on the face's axes, just outside the side counted in `side`, whose outward direction is
  // `outward`; `step` is the length of outline the sample stands for.
  const auto sample = [&](Side& side, double u, double v, const Eigen::Vector3d& outward, double step) {
    const Eigen::Vector3d p = centre + axes.col(0) * u + axes.col(1) * v;
    if (bin_from_base) {
      // Beyond the inner walls is the wall itself: higher, but nothing that hides the face.
      if (!calibration_.bin->over_floor(*bin_from_base * p)) return;
    }
    const std::optional<std::size_t> index = depth_pixel(cloud, p);
    if (!index) return;
    const double rise = up.dot(cloud.points[*index].cast<double>() - centre);
    if (rise <= options_.border_height_m) {
      ++side.seen;
      if (rise >= -options_.border_height_m) side.level_m += step;
      return;
    }
    // The edge of the higher surface that ends the sensor's view of the face lies rise x the ray's slope
    // from the face's edge; when that is outwards, the face may go on under the higher surface that far.
    const Eigen::Vector3d edge = p - outward * options_.border_offset_m;
    const Eigen::Vector3d to_sensor = sensor - edge;
    if (up.dot(to_sensor) > 0.0) hidden_m2 += std::max(0.0, rise * outward.dot(to_sensor) / up.dot(to_sensor)) * step;
    // Higher, and over the sample, or only in front of it from the camera: a tall box beside the
    // face hides its surroundings in perspective without lying over them, and what it hides lies
    // rise x the ray's slope beyond its edge. The higher surface must reach to within
    // border_reach_m of the point above the sample; a sample it only hides is left out of the share.
    const Eigen::Vector3d lifted = p + up * rise;
    Eigen::Vector3d towards_hit = cloud.points[*index].cast<double>() - lifted;
    towards_hit -= up * up.dot(towards_hit);
    if (towards_hit.norm() > options_.border_reach_m) {
      const std::optional<std::size_t> above =
          depth_pixel(cloud, lifted + towards_hit.normalized() * options_.border_reach_m);
      if (!above || up.dot(cloud.points[*above].cast<double>() - centre) <= rise - options_.border_height_m) return;
    }
    ++side.seen;
    ++side.higher;
  };
  const int along_l = std::max(2, static_cast<int>(2.0 * half_l / kSpacing));
  const int along_w = std::max(2, static_cast<int>(2.0 * half_w / kSpacing));
  for (int k = 0; k <= along_l; ++k) {
    const double u = -half_l + 2.0 * half_l * k / along_l;
    sample(sides[0], u, half_w, axes.col(1), 2.0 * half_l / (along_l + 1));
    sample(sides[1], u, -half_w, -axes.col(1), 2.0 * half_l / (along_l + 1));
  }
  for (int k = 0; k <= along_w; ++k) {
    const double v = -half_w + 2.0 * half_w * k / along_w;
    sample(sides[2], half_l, v, axes.col(0), 2.0 * half_w / (along_w + 1));
    sample(sides[3], -half_l, v, -axes.col(0), 2.0 * half_w / (along_w + 1));
  }
  int seen = 0, higher = 0;
  for (const Side& s : sides) {
    seen += s.seen;
    higher += s.higher;
  }
  face.higher_border = seen > 0 ? static_cast<double>(higher) / seen : 0.0;
  // The visible part of a box under another one ends where the upper box's side crosses it, rarely
  // along the lower box's own edges: past the outline's side against the upper box, the lower top
  // goes on at the face's level where the crossing side leaves room. A free box beside a taller one
  // has a drop or the taller box there.
  face.continued_side_m = 0.0;
  for (const Side& s : sides) {
    if (s.seen > 0 && s.higher >= options_.higher_side_share * s.seen) {
      face.continued_side_m = std::max(face.continued_side_m, s.level_m);
    }
  }
  const double area = face.length_m * face.width_m;
  face.hidden_share = area + hidden_m2 > 0.0 ? hidden_m2 / (area + hidden_m2) : 0.0;
}

double EdgeFitter::visible_side_band(const Eigen::Vector3d& edge_point, const Eigen::Vector3d& normal,
                                     const Eigen::Vector3d& outward) const {
  if (!calibration_.bin) return 0.0;
  const Eigen::Vector3d floor_origin = calibration_.bin->T_base_bin.translation();
  const Eigen::Vector3d floor_up = calibration_.bin->T_base_bin.linear().col(2);
  const double height = floor_up.dot(edge_point - floor_origin);
  if (height <= 0.0) return 0.0;
  // The foot of the side (on the floor) seen through the face's plane from the camera.
  const Eigen::Vector3d camera = T_base_rgb_.translation();
  const Eigen::Vector3d foot = edge_point - floor_up * height;
  const double towards_foot = normal.dot(foot - camera);
  if (std::abs(towards_foot) < 1e-9) return 0.0;
  const double s = normal.dot(edge_point - camera) / towards_foot;
  const Eigen::Vector3d seen = camera + (foot - camera) * s;
  return outward.dot(seen - edge_point);
}

bool EdgeFitter::face_goes_on(const OrganizedCloud& cloud, const Eigen::Vector3d& centre, const Eigen::Vector3d& normal,
                              const Eigen::Vector3d& outward, const Eigen::Vector3d& along, double half_m,
                              double half_along_m, double shift_m) const {
  // Depth pixels (6.5 mm at 1.2 m) sampled densely enough to meet each one in the strip once.
  constexpr double kSpacing = 0.002;
  constexpr double kClearOfEitherLine = 0.002;
  std::vector<std::size_t> pixels;
  for (double u = half_m + shift_m + kClearOfEitherLine; u <= half_m - kClearOfEitherLine; u += kSpacing) {
    for (double t = -half_along_m; t <= half_along_m; t += kSpacing) {
      if (const std::optional<std::size_t> index = depth_pixel(cloud, centre + outward * u + along * t)) {
        pixels.push_back(*index);
      }
    }
  }
  std::sort(pixels.begin(), pixels.end());
  pixels.erase(std::unique(pixels.begin(), pixels.end()), pixels.end());
  constexpr std::size_t kMinPixels = 4;
  if (pixels.size() < kMinPixels) return false;  // too narrow a strip to say: the image decides
  std::vector<double> heights;
  heights.reserve(pixels.size());
  for (const std::size_t index : pixels) heights.push_back(normal.dot(cloud.points[index].cast<double>() - centre));
  const auto middle = heights.begin() + static_cast<long>(heights.size() / 2);
  std::nth_element(heights.begin(), middle, heights.end());
  return std::abs(*middle) <= options_.inward_tolerance_m;
}

cv::Rect EdgeFitter::depth_window(const OrganizedCloud& cloud, const Eigen::Vector3d& centre,
                                  const Eigen::Matrix3d& axes, double half_u, double half_v) const {
  // The rectangle's corners projected into the depth grid, plus a margin.
  int x_lo = cloud.width, y_lo = cloud.height, x_hi = -1, y_hi = -1;
  for (const double su : {-1.0, 1.0}) {
    for (const double sv : {-1.0, 1.0}) {
      const Eigen::Vector3d corner = centre + axes.col(0) * (su * half_u) + axes.col(1) * (sv * half_v);
      const Eigen::Vector3d q = T_depth_base_ * corner;
      if (q.z() <= 0.0) continue;
      const Eigen::Vector2d uv = calibration_.depth.project(q);
      x_lo = std::min(x_lo, static_cast<int>(std::floor(uv.x())) - 2);
      y_lo = std::min(y_lo, static_cast<int>(std::floor(uv.y())) - 2);
      x_hi = std::max(x_hi, static_cast<int>(std::ceil(uv.x())) + 2);
      y_hi = std::max(y_hi, static_cast<int>(std::ceil(uv.y())) + 2);
    }
  }
  x_lo = std::max(x_lo, 0);
  y_lo = std::max(y_lo, 0);
  x_hi = std::min(x_hi, cloud.width - 1);
  y_hi = std::min(y_hi, cloud.height - 1);
  if (x_hi < x_lo || y_hi < y_lo) return {};
  return {x_lo, y_lo, x_hi - x_lo + 1, y_hi - y_lo + 1};
}

int EdgeFitter::last_inside_bin(const Eigen::Vector3d& side_point, const Eigen::Vector3d& outward, int reach,
                                double step) const {
  const int span = 2 * reach + 1;
  if (!calibration_.bin) return span - 1;
  const Transform bin_from_base = calibration_.bin->T_base_bin.inverse();
  const Eigen::Vector3d camera = bin_from_base * T_base_rgb_.translation();
  // Where the camera's ray through a point meets the floor (bin frame, z = 0): over the floor, the
  // image shows the floor or what stands on it there; past the wall's foot, the wall (or a box).
  const auto seen_over_floor = [&](int i) {
    const Eigen::Vector3d p = bin_from_base * (side_point + outward * ((i - reach) * step));
    if (camera.z() <= p.z() + 1e-6) return true;
    const Eigen::Vector3d on_floor = camera + (p - camera) * (camera.z() / (camera.z() - p.z()));
    return calibration_.bin->over_floor(on_floor);
  };
  if (seen_over_floor(span - 1)) return span - 1;
  if (!seen_over_floor(0)) return -1;
  int inside = 0, outside = span - 1;  // seen_over_floor(inside) holds, seen_over_floor(outside) does not
  while (outside - inside > 1) {
    const int middle = (inside + outside) / 2;
    (seen_over_floor(middle) ? inside : outside) = middle;
  }
  return inside;
}

double EdgeFitter::off_face_height_m(double depth_noise_m) const {
  return std::max(options_.raised_height_m, options_.raised_noise_sigmas * depth_noise_m);
}

int EdgeFitter::trim_sunken_ends(Face& face, const OrganizedCloud& cloud, double depth_noise_m) const {
  if (options_.sunken_end_bands <= 0 || face.length_m <= 0.0 || face.width_m <= 0.0) return 0;
  const Eigen::Matrix3d axes = face.T_base_face.linear();
  const Eigen::Vector3d centre = face.T_base_face.translation();
  const std::array<double, 2> half{face.length_m / 2.0, face.width_m / 2.0};
  const double band = options_.end_band_m;
  const double below_m = off_face_height_m(depth_noise_m);
  // Per side (u+, u-, v+, v-) and band inwards from it: depth points at the face's level and well below it.
  constexpr int kMaxBands = 16;
  std::array<std::array<int, kMaxBands>, 4> level{}, below{};
  const Eigen::Matrix3d to_face = axes.transpose();
  const cv::Rect window = depth_window(cloud, centre, axes, half[0], half[1]);
  for (int y = window.y; y < window.y + window.height; ++y) {
    for (int x = window.x; x < window.x + window.width; ++x) {
      const auto i = static_cast<std::size_t>(cloud.index(x, y));
      if (!cloud.valid(i)) continue;
      const Eigen::Vector3d q = to_face * (cloud.points[i].cast<double>() - centre);
      if (std::abs(q.x()) >= half[0] || std::abs(q.y()) >= half[1] || q.z() > below_m) continue;
      for (int side = 0; side < 4; ++side) {
        const int axis = side / 2;
        const double outward = side % 2 == 0 ? q[axis] : -q[axis];
        const int k = static_cast<int>((half[static_cast<std::size_t>(axis)] - outward) / band);
        if (k < 0 || k >= kMaxBands) continue;
        (q.z() < -below_m ? below : level)[static_cast<std::size_t>(side)][static_cast<std::size_t>(k)]++;
      }
    }
  }
  // A side moves in over the bands whose depth lies well below the face, as the floor beyond a box's
  // end does, up to the first that holds the face (mixed pixels at a true edge are one band deep).
  std::array<double, 4> moved{};
  int sides = 0;
  for (int side = 0; side < 4; ++side) {
    const auto axis = static_cast<std::size_t>(side / 2);
    const int limit = std::min(kMaxBands, static_cast<int>(options_.max_end_trim_share * 2.0 * half[axis] / band));
    int k = 0;
    while (k < limit && below[static_cast<std::size_t>(side)][static_cast<std::size_t>(k)] >= 3 &&
           below[static_cast<std::size_t>(side)][static_cast<std::size_t>(k)] >
               2 * level[static_cast<std::size_t>(side)][static_cast<std::size_t>(k)]) {
      ++k;
    }
    if (k < options_.sunken_end_bands) continue;
    moved[static_cast<std::size_t>(side)] = k * band;
    ++sides;
  }
  if (sides == 0) return 0;
  move_sides_out(face, {-moved[0], -moved[1], -moved[2], -moved[3]});
  return sides;
}

int EdgeFitter::extend_over_holes(const Face& face, const OrganizedCloud& cloud, Face& extended) const {
  if (options_.hole_end_bands <= 0 || face.length_m <= 0.0 || face.width_m <= 0.0) return 0;
  const Eigen::Matrix3d axes = face.T_base_face.linear();
  const Eigen::Vector3d centre = face.T_base_face.translation();
  const Eigen::Vector3d up = axes.col(2);
  const std::array<double, 2> half{face.length_m / 2.0, face.width_m / 2.0};
  const double band = options_.end_band_m;
  const double level_m = options_.border_height_m;
  const int max_bands = static_cast<int>(options_.max_hole_extension_m / band);
  std::optional<Transform> bin_from_base;
  if (calibration_.bin) bin_from_base = calibration_.bin->T_base_bin.inverse();
  // A hole that is the face's own shows where the face's depth has holes too: the ToF loses a glossy
  // top in specks as well as over its specular patch. Beside a matte face, a hole is another box's.
  {
    int holes = 0, samples = 0;
    // Well inside the rectangle, whose sides may still lie a centimetre off over a neighbour's hole.
    constexpr double kInner = 0.7;
    for (double u = -kInner * half[0]; u <= kInner * half[0]; u += band) {
      for (double v = -kInner * half[1]; v <= kInner * half[1]; v += band) {
        const std::optional<std::size_t> index = depth_grid_pixel(cloud, centre + axes.col(0) * u + axes.col(1) * v);
        if (!index) continue;
        ++samples;
        if (!cloud.valid(*index)) ++holes;
      }
    }
    if (samples == 0 || holes < options_.min_own_hole_share * samples) return 0;
  }
  std::array<double, 4> moved{};
  int sides = 0;
  for (int side = 0; side < 4; ++side) {
    const auto axis = static_cast<std::size_t>(side / 2);
    const Eigen::Vector3d outward = axes.col(static_cast<Eigen::Index>(axis)) * (side % 2 == 0 ? 1.0 : -1.0);
    const Eigen::Vector3d along = axes.col(static_cast<Eigen::Index>(1 - axis));
    const double half_along = 0.9 * half[1 - axis];
    const int lines = std::max(3, static_cast<int>(2.0 * half_along / options_.end_band_m));
    // Band k outwards: its samples without depth, measured, and measured at the face's level. The
    // hole runs over bands 0 .. k-1; without depth beyond max_bands, or up to a wall, nothing moves.
    int k = 0;
    bool beyond_is_off_level = false;
    for (; k <= max_bands; ++k) {
      int holes = 0, measured = 0, level = 0;
      bool left_bin = false;
      for (int j = 0; j < lines && !left_bin; ++j) {
        const double t = -half_along + (j + 0.5) * (2.0 * half_along / lines);
        const Eigen::Vector3d p = centre + along * t + outward * (half[axis] + (k + 0.5) * band);
        // The bin's walls and their dark feet are no box; a hole running up to them is not followed.
        if (bin_from_base && !calibration_.bin->over_floor(*bin_from_base * p)) left_bin = true;
        const std::optional<std::size_t> index = depth_grid_pixel(cloud, p);
        if (!index) {
          left_bin = true;
        } else if (!cloud.valid(*index)) {
          ++holes;
        } else {
          ++measured;
          if (std::abs(up.dot(cloud.points[*index].cast<double>() - centre)) <= level_m) ++level;
        }
      }
      if (left_bin) break;
      if (holes >= options_.hole_share * (holes + measured)) continue;
      // Depth again: where it is the face's level the face goes on past the hole, which is then
      // inside it, not at its end.
      beyond_is_off_level = 2 * level < measured;
      break;
    }
    if (k < options_.hole_end_bands || !beyond_is_off_level) continue;
    moved[static_cast<std::size_t>(side)] = k * band;
    ++sides;
  }
  if (sides == 0) return 0;
  extended = face;
  move_sides_out(extended, moved);
  return sides;
}

EdgeFitReport EdgeFitter::fit(Face& face, const OrganizedCloud& cloud, const cv::Mat& amplitude, const cv::Mat& bgr,
                              double depth_noise_m) const {
  if (!options_.enabled) return fit_rectangle(face, cloud, amplitude, bgr, depth_noise_m);
  // Over a hole the side is a guess until the image confirms it: the moved rectangle is kept only
  // when its fit snaps three sides or more, and at least as many as the rectangle as it was.
  Face extended;
  const int over_holes = extend_over_holes(face, cloud, extended);
  const int ends_trimmed = trim_sunken_ends(face, cloud, depth_noise_m);
  EdgeFitReport report = fit_rectangle(face, cloud, amplitude, bgr, depth_noise_m);
  report.ends_trimmed = ends_trimmed;
  if (over_holes > 0) {
    const int extended_trimmed = trim_sunken_ends(extended, cloud, depth_noise_m);
    EdgeFitReport extended_report = fit_rectangle(extended, cloud, amplitude, bgr, depth_noise_m);
    if (extended_report.sides_snapped >= 3 && extended_report.sides_snapped >= report.sides_snapped) {
      face = std::move(extended);
      report = extended_report;
      report.ends_trimmed = extended_trimmed;
      report.sides_over_holes = over_holes;
    }
  }
  return report;
}

EdgeFitReport EdgeFitter::fit_rectangle(Face& face, const OrganizedCloud& cloud, const cv::Mat& amplitude,
                                        const cv::Mat& bgr, double depth_noise_m) const {
  const Face unfitted = face;
  const EdgeFitReport first = fit_once(face, cloud, amplitude, bgr, depth_noise_m);
  // When the snapped sides moved the rectangle, searched again from there the other sides' sample
  // lines run where the box is. A rectangle that hardly moved would be searched as before.
  const double moved_m = (face.T_base_face.translation() - unfitted.T_base_face.translation()).norm() +
                         std::abs(face.length_m - unfitted.length_m) + std::abs(face.width_m - unfitted.width_m);
  if (first.sides_snapped >= 1 && first.sides_snapped < 3 && options_.refit_partial &&
      moved_m >= options_.refit_min_move_m) {
    Face again = face;
    EdgeFitReport second = fit_once(again, cloud, amplitude, bgr, depth_noise_m);
    if (second.sides_snapped >= 3) {
      face = std::move(again);
      return second;
    }
  }
  if (first.sides_snapped >= 3 || options_.reorient_min_deg <= 0.0 || !options_.enabled || bgr.empty() ||
      unfitted.length_m > options_.reorient_max_length_m) {
    return first;
  }
  const std::optional<double> turn = image_edge_direction(unfitted, bgr);
  if (!turn || std::abs(*turn) < options_.reorient_min_deg * kDegToRad) return first;
  Face turned = unfitted;
  const Eigen::Matrix3d axes = unfitted.T_base_face.linear();
  turned.T_base_face.linear() = Eigen::AngleAxisd(*turn, axes.col(2)).toRotationMatrix() * axes;
  EdgeFitReport second = fit_once(turned, cloud, amplitude, bgr, depth_noise_m);
  if (second.sides_snapped < 3) return first;
  second.turned_deg = *turn / kDegToRad;
  face = std::move(turned);
  return second;
}

std::optional<double> EdgeFitter::image_edge_direction(const Face& face, const cv::Mat& bgr) const {
  if (bgr.empty() || face.length_m <= 0.0 || face.width_m <= 0.0) return std::nullopt;
  const Eigen::Matrix3d axes = face.T_base_face.linear();
  const Eigen::Vector3d centre = face.T_base_face.translation();
  // The face's rectangle grown by the side search, as an image polygon.
  std::vector<cv::Point> polygon;
  for (const auto& [su, sv] : {std::pair{1.0, 1.0}, {-1.0, 1.0}, {-1.0, -1.0}, {1.0, -1.0}}) {
    const Eigen::Vector3d corner = centre + axes.col(0) * su * (face.length_m / 2.0 + options_.search_m) +
                                   axes.col(1) * sv * (face.width_m / 2.0 + options_.search_m);
    cv::Point2d uv;
    if (!to_pixel(corner, uv)) return std::nullopt;
    polygon.emplace_back(static_cast<int>(std::lround(uv.x)), static_cast<int>(std::lround(uv.y)));
  }
  const cv::Rect box = cv::boundingRect(polygon) & cv::Rect(0, 0, bgr.cols, bgr.rows);
  if (box.width < 8 || box.height < 8) return std::nullopt;
  cv::Mat grey, gx, gy;
  cv::cvtColor(bgr(box), grey, cv::COLOR_BGR2GRAY);
  cv::Sobel(grey, gx, CV_32F, 1, 0);
  cv::Sobel(grey, gy, CV_32F, 0, 1);
  cv::Mat mask = cv::Mat::zeros(box.size(), CV_8UC1);
  for (auto& p : polygon) p -= box.tl();
  cv::fillConvexPoly(mask, polygon, cv::Scalar(255));
  // Gradient directions modulo 90 deg (a rectangle's two edge families fall together), weighted by
  // strength up to a cap so that one strong print mark does not outweigh the box's edges.
  constexpr int kBins = 180;  // half a degree each
  constexpr float kMinStrength = 40.0f, kCap = 400.0f;
  std::array<double, kBins> histogram{};
  double total = 0.0;
  for (int v = 0; v < box.height; ++v) {
    const float* x = gx.ptr<float>(v);
    const float* y = gy.ptr<float>(v);
    const std::uint8_t* inside = mask.ptr<std::uint8_t>(v);
    for (int u = 0; u < box.width; ++u) {
      if (inside[u] == 0) continue;
      const float magnitude = std::hypot(x[u], y[u]);
      if (magnitude < kMinStrength) continue;
      double angle = std::atan2(static_cast<double>(y[u]), static_cast<double>(x[u]));  // -pi..pi
      angle = std::fmod(angle + 4.0 * kPi, kPi / 2.0);                                  // 0..pi/2
      const int bin = std::min(kBins - 1, static_cast<int>(angle / (kPi / 2.0) * kBins));
      const auto weight = static_cast<double>(std::min(magnitude, kCap));
      histogram[static_cast<std::size_t>(bin)] += weight;
      total += weight;
    }
  }
  if (total <= 0.0) return std::nullopt;
  // The peak of the histogram smoothed over +-2 deg (circularly: 0 and 90 deg are one direction).
  int peak = 0;
  double peak_weight = 0.0;
  for (int bin = 0; bin < kBins; ++bin) {
    double sum = 0.0;
    for (int d = -4; d <= 4; ++d) sum += histogram[static_cast<std::size_t>((bin + d + kBins) % kBins)];
    if (sum > peak_weight) {
      peak_weight = sum;
      peak = bin;
    }
  }
  // A clear direction holds well over its uniform share (9 of 180 bins: 5 %).
  if (peak_weight < 0.15 * total) return std::nullopt;
  // The gradient direction in the image, as an edge direction on the face's plane: two pixels
  // along the edge through the face's centre, back-projected.
  const double gradient_angle = (peak + 0.5) * (kPi / 2.0) / kBins;
  cv::Point2d centre_px;
  if (!to_pixel(centre, centre_px)) return std::nullopt;
  const double reach_px = 40.0;
  const std::vector<cv::Point2f> pixels{
      cv::Point2f(static_cast<float>(centre_px.x), static_cast<float>(centre_px.y)),
      cv::Point2f(static_cast<float>(centre_px.x - reach_px * std::sin(gradient_angle)),
                  static_cast<float>(centre_px.y + reach_px * std::cos(gradient_angle)))};
  Plane plane;
  plane.normal = axes.col(2);
  plane.centroid = centre;
  std::vector<Eigen::Vector3d> on_plane;
  if (!back_project_onto_plane(calibration_.rgb, T_rgb_base_, pixels, plane, on_plane)) return std::nullopt;
  const Eigen::Vector3d edge = on_plane[1] - on_plane[0];
  double turn = std::atan2(edge.dot(axes.col(1)), edge.dot(axes.col(0)));
  // Modulo 90 deg into [-45, 45) deg.
  turn = std::fmod(turn + 4.0 * kPi + kPi / 4.0, kPi / 2.0) - kPi / 4.0;
  return turn;
}

EdgeFitReport EdgeFitter::fit_once(Face& face, const OrganizedCloud& cloud, const cv::Mat& amplitude,
                                   const cv::Mat& bgr, double depth_noise_m) const {
  EdgeFitReport report;
  if (!options_.enabled || bgr.empty() || face.length_m <= 0.0 || face.width_m <= 0.0) return report;
  const Eigen::Matrix3d axes = face.T_base_face.linear();
  const Eigen::Vector3d centre = face.T_base_face.translation();
  const Eigen::Vector3d normal = axes.col(2);
  const std::array<double, 2> half{face.length_m / 2.0, face.width_m / 2.0};
  const double step = options_.step_m;
  const int reach = std::max(1, static_cast<int>(std::lround(options_.search_m / step)));
  const int span = 2 * reach + 1;  // candidate positions -reach..reach steps from the depth side
  const double cap = options_.strength_cap;

  // Sides 0/1: u = +-half[0] (running along y); sides 2/3: v = +-half[1] (running along x).
  std::array<SideLine, 4> sides;
  std::vector<float> strength;
  std::vector<double> along_m;
  std::vector<std::array<float, 3>> colours(static_cast<std::size_t>(span + 2));
  for (int side = 0; side < 4; ++side) {
    const int axis = side / 2;
    const double sign = side % 2 == 0 ? 1.0 : -1.0;
    const Eigen::Vector3d outward = axes.col(axis) * sign;
    const Eigen::Vector3d along = axes.col(1 - axis);
    const double half_along = half[static_cast<std::size_t>(1 - axis)] * 0.9;
    const int lines = std::max(4, static_cast<int>(2.0 * half_along / options_.sample_spacing_m));
    strength.assign(detail::row_index(lines, span), 0.0f);
    along_m.assign(static_cast<std::size_t>(lines), 0.0);
    std::vector<bool> line_ok(static_cast<std::size_t>(lines), false);
    for (int j = 0; j < lines; ++j) {
      const double t = -half_along + (j + 0.5) * (2.0 * half_along / lines);
      along_m[static_cast<std::size_t>(j)] = t;
      const Eigen::Vector3d base = centre + along * t + outward * half[static_cast<std::size_t>(axis)];
      cv::Point2d inner, outer;
      if (!to_pixel(base - outward * ((reach + 1) * step), inner) ||
          !to_pixel(base + outward * ((reach + 1) * step), outer)) {
        continue;
      }
      // The sample line is a few centimetres long: straight in the image (distortion is smooth).
      bool inside = true;
      for (int k = 0; k < span + 2 && inside; ++k) {
        const double f = static_cast<double>(k) / (span + 1);
        inside = colour_at(bgr, inner + (outer - inner) * f, colours[static_cast<std::size_t>(k)]);
      }
      if (!inside) continue;
      line_ok[static_cast<std::size_t>(j)] = true;
      for (int i = 0; i < span; ++i) {
        const auto& a = colours[static_cast<std::size_t>(i)];
        const auto& b = colours[static_cast<std::size_t>(i) + 2];
        const float change = std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]);
        strength[detail::row_index(j, span, i)] = std::min(change, static_cast<float>(cap));
      }
    }
    const int usable = static_cast<int>(std::count(line_ok.begin(), line_ok.end(), true));
    if (usable < 3) continue;
    // Where the camera sees the bin wall's foot on the face's plane, per sample line: floor against
    // dark wall, a stronger edge than a box's end against the floor. A box 10-20 mm from the wall has
    // it on its side search, and a line along it is not taken; a box nearer the wall hides the foot
    // (it falls more than a third of the search inside the depth rectangle), and its own edge lies
    // beyond it.
    std::vector<int> foot_of_line(static_cast<std::size_t>(lines), -1);
    bool foot_seen = options_.wall_foot_band_m > 0.0;
    int foot_hi = -1;
    for (int j = 0; j < lines && foot_seen; ++j) {
      if (!line_ok[static_cast<std::size_t>(j)]) continue;
      const Eigen::Vector3d base =
          centre + along * along_m[static_cast<std::size_t>(j)] + outward * half[static_cast<std::size_t>(axis)];
      const int foot = last_inside_bin(base, outward, reach, step) + 1;
      foot_seen = foot > 0 && foot < span;
      foot_of_line[static_cast<std::size_t>(j)] = foot;
      foot_hi = std::max(foot_hi, foot);
    }
    foot_seen = foot_seen && foot_hi >= reach / 3;
    const int foot_band = static_cast<int>(std::lround(options_.wall_foot_band_m / step));
    // The straight line (shift, slope) with the most capped colour change along it.
    // Slopes in steps that move the side's ends by one sample, at most 8 each way.
    const double max_slope = std::tan(options_.max_slope_deg * kDegToRad);
    const int slopes = std::min(8, static_cast<int>(max_slope * half_along / step));
    const double slope_step = slopes > 0 ? max_slope / slopes : 0.0;
    // Sample index offset of each usable line for a slope, so the search below is additions only.
    std::vector<int> shift_of_line;
    std::vector<int> used_lines;
    for (int j = 0; j < lines; ++j) {
      if (line_ok[static_cast<std::size_t>(j)]) used_lines.push_back(j);
    }
    // Prefix sums over the usable lines, row by row, of the strengths and of the clear edges (half
    // the cap or more): the lines a slope shifts alike (a run of neighbours) are then added as one
    // difference of two rows.
    const auto used = used_lines.size();
    std::vector<double> prefix_strength((used + 1) * static_cast<std::size_t>(span), 0.0);
    std::vector<int> prefix_clear((used + 1) * static_cast<std::size_t>(span), 0);
    for (std::size_t k = 0; k < used; ++k) {
      const auto row = detail::row_index(used_lines[k], span);
      const std::size_t below = k * static_cast<std::size_t>(span), above = below + static_cast<std::size_t>(span);
      for (std::size_t i = 0; i < static_cast<std::size_t>(span); ++i) {
        const auto value = static_cast<double>(strength[row + i]);
        prefix_strength[above + i] = prefix_strength[below + i] + value;
        prefix_clear[above + i] = prefix_clear[below + i] + (value >= 0.5 * cap ? 1 : 0);
      }
    }
    const auto offsets_for = [&](double slope) {
      shift_of_line.resize(used_lines.size());
      for (std::size_t k = 0; k < used_lines.size(); ++k) {
        shift_of_line[k] =
            static_cast<int>(std::lround(slope * along_m[static_cast<std::size_t>(used_lines[k])] / step));
      }
    };
    const auto line_score = [&](int i0, int& clear) {
      double sum = 0.0;
      clear = 0;
      for (std::size_t k = 0; k < used_lines.size(); ++k) {
        const int i = i0 + shift_of_line[k];
        if (i < 0 || i >= span) continue;
        const auto value = static_cast<double>(strength[detail::row_index(used_lines[k], span, i)]);
        sum += value;
        if (value >= 0.5 * cap) ++clear;
      }
      return sum / (cap * usable);
    };
    // line_score for every start i0 of one slope at once: each run of lines at one shift is added
    // shifted, as a difference of prefix rows (contiguous).
    std::vector<double> row_sum(static_cast<std::size_t>(span));
    std::vector<int> row_clear(static_cast<std::size_t>(span));
    const auto score_all_starts = [&] {
      std::fill(row_sum.begin(), row_sum.end(), 0.0);
      std::fill(row_clear.begin(), row_clear.end(), 0);
      for (std::size_t first = 0; first < used;) {
        const int shift = shift_of_line[first];
        std::size_t end = first + 1;
        while (end < used && shift_of_line[end] == shift) ++end;
        const std::size_t lower = first * static_cast<std::size_t>(span), upper = end * static_cast<std::size_t>(span);
        // i = i0 + shift must lie in [0, span).
        detail::add_shifted_rows_between(prefix_strength.data() + upper, prefix_strength.data() + lower,
                                         prefix_clear.data() + upper, prefix_clear.data() + lower, shift,
                                         std::max(0, -shift), std::min(span, span - shift), row_sum.data(),
                                         row_clear.data());
        first = end;
      }
    };
    // Whether the line from start `i0` at the current slope runs within foot_band of the wall's foot
    // on half the lines or more.
    const auto along_the_foot = [&](int i0) {
      std::size_t near = 0;
      for (std::size_t k = 0; k < used_lines.size(); ++k) {
        const int foot = foot_of_line[static_cast<std::size_t>(used_lines[k])];
        if (std::abs(i0 + shift_of_line[k] - foot) <= foot_band) ++near;
      }
      return 2 * near >= used_lines.size();
    };
    // The straight line (shift, slope) of best score starting at sample `first_i0` to `last_i0`.
    const auto strongest_line = [&](int first_i0, int last_i0, SideLine& line, int& line_i0) {
      double best_score = -1e9;
      double line_strength = 0.0;
      for (int s = -slopes; s <= slopes; ++s) {
        const double slope = s * slope_step;
        offsets_for(slope);
        score_all_starts();
        for (int i0 = std::max(0, first_i0); i0 <= std::min(last_i0, span - 1); ++i0) {
          if (foot_seen && along_the_foot(i0)) continue;
          const int clear = row_clear[static_cast<std::size_t>(i0)];
          const double strength_share = row_sum[static_cast<std::size_t>(i0)] / (cap * usable);
          const double score =
              strength_share - options_.distance_weight * 0.01 * std::abs((i0 - reach) * step * 1000.0);
          if (score > best_score) {
            best_score = score;
            line_strength = strength_share;
            line_i0 = i0;
            line.shift_m = (i0 - reach) * step;
            line.slope = slope;
            line.edge_share = static_cast<double>(clear) / usable;
          }
        }
      }
      return line_strength;
    };
    SideLine best;
    int best_i0 = reach;
    const double best_strength = strongest_line(0, span - 1, best, best_i0);
    // Seen from the camera, the box's side on this edge may show as a band outside the top face:
    // then the strongest line can be the band's foot. A clear parallel line within the band's
    // predicted width inside it is the top edge.
    const double band =
        visible_side_band(centre + outward * (half[static_cast<std::size_t>(axis)] + best.shift_m), normal, outward);
    if (band > options_.min_side_band_m) {
      const int nearest = best_i0 - static_cast<int>(std::lround(0.3 * band / step));
      const int farthest = best_i0 - static_cast<int>(std::lround(1.1 * band / step));
      double inner_best = 0.0;
      int inner_i0 = -1, inner_clear = 0;
      offsets_for(best.slope);
      for (int i0 = std::max(0, farthest); i0 <= nearest; ++i0) {
        int clear = 0;
        const double value = line_score(i0, clear);
        if (value > inner_best) {
          inner_best = value;
          inner_i0 = i0;
          inner_clear = clear;
        }
      }
      // Unless the strongest line is the top edge itself: then the side's foot shows as a second
      // line about the band's width outside it, and a line inside is print (a label edge 6 mm in).
      bool strongest_is_top = false;
      if (options_.foot_edge_ratio > 0.0) {
        const int foot_nearest = best_i0 + static_cast<int>(std::lround(0.6 * band / step));
        const int foot_farthest = std::min(span - 1, best_i0 + static_cast<int>(std::lround(1.1 * band / step)));
        for (int i0 = foot_nearest; i0 <= foot_farthest && !strongest_is_top; ++i0) {
          int clear = 0;
          strongest_is_top = line_score(i0, clear) >= options_.foot_edge_ratio * best_strength;
        }
      }
      if (!strongest_is_top && inner_i0 >= 0 && inner_best >= options_.inner_edge_ratio * best_strength) {
        best.shift_m = (inner_i0 - reach) * step;
        best.edge_share = static_cast<double>(inner_clear) / usable;
        ++report.side_bands_skipped;
      }
    }
    // A tape stripe or a label edge runs parallel to the box edge a centimetre inside it and can
    // be stronger than an edge against a box of similar colour. The depth tells them apart where
    // the neighbour is lower: between such a line and the depth rectangle it still shows the face,
    // and a clear line near the depth side is the edge. Without one the inner line stays (near a
    // wall mixed returns can make the depth look like the face's).
    if (options_.inward_check_m > 0.0 && best.shift_m < -options_.inward_check_m &&
        face_goes_on(cloud, centre, normal, outward, along, half[static_cast<std::size_t>(axis)], half_along,
                     best.shift_m)) {
      const int near = static_cast<int>(std::lround(options_.inward_check_m / step));
      SideLine outer;
      int outer_i0 = reach;
      strongest_line(reach - near, reach + near, outer, outer_i0);
      if (outer.edge_share >= options_.min_edge_share) {
        best = outer;
        best_i0 = outer_i0;
        ++report.inward_lines_refused;
      }
    }
    if (best.edge_share >= options_.min_edge_share) {
      best.snapped = true;
      sides[static_cast<std::size_t>(side)] = best;
      ++report.sides_snapped;
      report.edge_share += best.edge_share;
    }
  }
  if (report.sides_snapped == 0) return report;
  report.edge_share /= report.sides_snapped;

  // Sides as lines in the face's (u, v) plane coordinates. A side's slope is its
  // outward shift per metre along it; along runs +y for u sides and +x for v sides.
  const auto u_line = [&](int side, double sign) {
    const SideLine& s = sides[static_cast<std::size_t>(side)];
    return std::pair<double, double>{sign * (half[0] + s.shift_m), sign * s.slope};
  };
  const auto v_line = [&](int side, double sign) {
    const SideLine& s = sides[static_cast<std::size_t>(side)];
    return std::pair<double, double>{sign * (half[1] + s.shift_m), sign * s.slope};
  };
  const auto [u_plus0, u_plus1] = u_line(0, 1.0);
  const auto [u_minus0, u_minus1] = u_line(1, -1.0);
  const auto [v_plus0, v_plus1] = v_line(2, 1.0);
  const auto [v_minus0, v_minus1] = v_line(3, -1.0);
  const std::array<Eigen::Vector2d, 4> corners_uv{
      intersect(u_plus0, u_plus1, v_plus0, v_plus1), intersect(u_minus0, u_minus1, v_plus0, v_plus1),
      intersect(u_minus0, u_minus1, v_minus0, v_minus1), intersect(u_plus0, u_plus1, v_minus0, v_minus1)};
  std::array<cv::Point2d, 4> corner_pixels;
  for (std::size_t k = 0; k < 4; ++k) {
    const Eigen::Vector3d p = centre + axes.col(0) * corners_uv[k].x() + axes.col(1) * corners_uv[k].y();
    if (!to_pixel(p, corner_pixels[k])) return report;
  }

  // Refit the plane on the depth points well inside the snapped rectangle.
  const Eigen::Vector2d mid = (corners_uv[0] + corners_uv[1] + corners_uv[2] + corners_uv[3]) / 4.0;
  const double half_u = 0.25 * ((corners_uv[0] - corners_uv[1]).norm() + (corners_uv[3] - corners_uv[2]).norm());
  const double half_v = 0.25 * ((corners_uv[0] - corners_uv[3]).norm() + (corners_uv[1] - corners_uv[2]).norm());
  const double gate_u = half_u - options_.inset_m;
  const double gate_v = half_v - options_.inset_m;
  Plane plane;
  plane.normal = normal;
  plane.centroid = centre;
  const bool weighted = !amplitude.empty() && amplitude.type() == CV_16UC1 && amplitude.cols == cloud.width &&
                        amplitude.rows == cloud.height;
  if (gate_u > 0.0 && gate_v > 0.0) {
    const Eigen::Matrix3d to_face = axes.transpose();
    const Eigen::Vector3d mid_base = centre + axes.col(0) * mid.x() + axes.col(1) * mid.y();
    const cv::Rect window = depth_window(cloud, mid_base, axes, half_u, half_v);
    // Points well above the face lie on something lying on it, points well below show through a
    // hole in it: neither is the face. Both are counted. "Well" is beyond the noise of a single frame
    // of a noisier sensor too: at 2 % of range a tenth of a free face's pixels lie 30 mm off it.
    const double raised_m = off_face_height_m(depth_noise_m);
    std::vector<WeightedPoint> inside;
    int measured = 0, sunken = 0;
    for (int y = window.y; y < window.y + window.height; ++y) {
      for (int x = window.x; x < window.x + window.width; ++x) {
        const auto i = static_cast<std::size_t>(cloud.index(x, y));
        if (!cloud.valid(i)) continue;
        const Eigen::Vector3d p = cloud.points[i].cast<double>();
        const Eigen::Vector3d q = to_face * (p - mid_base);
        if (std::abs(q.x()) >= gate_u || std::abs(q.y()) >= gate_v) continue;
        ++measured;
        if (q.z() > raised_m) {
          ++report.raised_points;
        } else if (q.z() < -raised_m) {
          ++sunken;
        } else {
          const double w = weighted ? std::max(1.0, static_cast<double>(amplitude.at<std::uint16_t>(y, x))) : 1.0;
          inside.push_back({p, w, T_depth_base_ * p});
        }
      }
    }
    if (inside.size() >= 8) {
      WeightedPlane fit = robust_plane(inside, normal, options_.outlier_sigma, T_depth_base_);
      if (fit.plane.inliers == 0) return report;                                     // degenerate points
      if (fit.plane.normal.dot(normal) < std::cos(20.0 * kDegToRad)) return report;  // not this face's plane
      face.fold_deg = fold_deg(inside, fit, axes, options_.fold_chi2, T_depth_base_);
      // The shares speak for the face once its plane is accepted, and only from enough pixels.
      constexpr int kMinMeasured = 20;
      if (measured >= kMinMeasured) {
        face.raised_share = static_cast<double>(report.raised_points) / measured;
        face.sunken_share = static_cast<double>(sunken) / measured;
      }
      if (options_.floor_parallel_chi2 > 0.0 && calibration_.bin) {
        // The floor normal's tilt from the fitted one, as slopes along e1, e2, against the fit's covariance.
        const Eigen::Vector3d floor_up = calibration_.bin->T_base_bin.linear().col(2);
        const Eigen::Vector3d& n_fit = fit.plane.normal;
        const double along_normal = floor_up.dot(n_fit);
        if (along_normal > 0.5) {
          const Eigen::Vector2d slope(floor_up.dot(fit.e1) / along_normal, floor_up.dot(fit.e2) / along_normal);
          const double chi2 = slope.dot(fit.moments * slope) / std::max(fit.variance, 1e-12);
          if (chi2 <= options_.floor_parallel_chi2) {
            fit.plane.normal = floor_up;
            report.floor_parallel = true;
          }
        }
      }
      plane = fit.plane;
      report.plane_points = plane.inliers;
      face.support.clear();
      for (const auto& q : inside) face.support.push_back(q.p.cast<float>());
      face.rms_m = plane.rms_m;
    }
  }

  // The corners back-projected onto the (refitted) plane.
  const std::vector<cv::Point2f> corner_polygon(corner_pixels.begin(), corner_pixels.end());
  std::vector<Eigen::Vector3d> corners;
  if (!back_project_onto_plane(calibration_.rgb, T_rgb_base_, corner_polygon, plane, corners)) return report;
  const Eigen::Vector3d& n = plane.normal;
  Eigen::Vector3d x_dir = (corners[0] - corners[1]) + (corners[3] - corners[2]);
  x_dir -= n * n.dot(x_dir);
  if (x_dir.norm() < 1e-9) return report;
  x_dir.normalize();
  double length = 0.5 * ((corners[0] - corners[1]).norm() + (corners[3] - corners[2]).norm());
  double width = 0.5 * ((corners[0] - corners[3]).norm() + (corners[1] - corners[2]).norm());
  if (width > length) {
    std::swap(length, width);
    x_dir = n.cross(x_dir);
  }
  face.T_base_face = Transform::Identity();
  face.T_base_face.linear().col(0) = x_dir;
  face.T_base_face.linear().col(1) = n.cross(x_dir);
  face.T_base_face.linear().col(2) = n;
  face.T_base_face.translation() = (corners[0] + corners[1] + corners[2] + corners[3]) / 4.0;
  face.length_m = length;
  face.width_m = width;
  face.mask_rgb_polygon = corner_polygon;
  face.rgb_outline = report.sides_snapped >= 3;
  face.confidence = std::clamp(0.5 * face.confidence + 0.5 * report.edge_share * report.sides_snapped / 4.0, 0.0, 1.0);
  return report;
}

}  // namespace binpick::vision
