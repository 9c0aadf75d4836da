#include "binpick/vision/face.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

namespace binpick::vision {

Plane fit_plane(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3d& up) {
  Plane plane;
  plane.inliers = static_cast<int>(points.size());
  if (points.size() < 3) return plane;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p.cast<double>();
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d d = p.cast<double>() - mean;
    covariance += d * d.transpose();
  }
  covariance /= static_cast<double>(points.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  Eigen::Vector3d normal = solver.eigenvectors().col(0).normalized();
  if (normal.dot(up) < 0.0) normal = -normal;
  plane.normal = normal;
  plane.centroid = mean;
  plane.rms_m = std::sqrt(std::max(0.0, solver.eigenvalues()(0)));
  return plane;
}

std::optional<cv::Rect> bin_rect_in_image(const CameraIntrinsics& camera, const Transform& T_camera_bin,
                                          const BinGeometry& bin, double margin_m) {
  double u_lo = 1e9, v_lo = 1e9, u_hi = -1e9, v_hi = -1e9;
  for (int corner = 0; corner < 8; ++corner) {
    const double sx = corner & 1 ? 1.0 : -1.0;
    const double sy = corner & 2 ? 1.0 : -1.0;
    const Eigen::Vector3d p(sx * (0.5 * bin.size.x() + margin_m), sy * (0.5 * bin.size.y() + margin_m),
                            corner & 4 ? bin.size.z() : 0.0);
    const Eigen::Vector3d q = T_camera_bin * p;
    if (q.z() <= 0.0) return std::nullopt;
    const Eigen::Vector2d uv = camera.project(q);
    u_lo = std::min(u_lo, uv.x());
    v_lo = std::min(v_lo, uv.y());
    u_hi = std::max(u_hi, uv.x());
    v_hi = std::max(v_hi, uv.y());
  }
  const cv::Rect box(cv::Point(static_cast<int>(std::floor(u_lo)), static_cast<int>(std::floor(v_lo))),
                     cv::Point(static_cast<int>(std::ceil(u_hi)) + 1, static_cast<int>(std::ceil(v_hi)) + 1));
  const cv::Rect clipped = box & cv::Rect(0, 0, camera.width, camera.height);
  if (clipped.area() <= 0) return std::nullopt;
  return clipped;
}

Transform rgb_from_base(const CellCalibration& calibration) {
  return calibration.T_rgb_depth * calibration.T_base_depth.inverse();
}

bool project_to_rgb(const CameraIntrinsics& rgb, const Transform& T_rgb_base, const Eigen::Vector3d& p,
                    Eigen::Vector2d& uv) {
  const Eigen::Vector3d q = T_rgb_base * p;
  if (q.z() <= 0.0) return false;
  uv = rgb.project(q);
  return true;
}

bool back_project_onto_plane(const CameraIntrinsics& rgb, const Transform& T_rgb_base,
                             const std::vector<cv::Point2f>& pixels, const Plane& plane,
                             std::vector<Eigen::Vector3d>& out) {
  const Eigen::Vector3d n = T_rgb_base.linear() * plane.normal;
  const Eigen::Vector3d c = T_rgb_base * plane.centroid;
  const Transform T_base_rgb = T_rgb_base.inverse();
  out.clear();
  out.reserve(pixels.size());
  for (const cv::Point2f& pixel : pixels) {
    const Eigen::Vector3d ray = rgb.unproject({pixel.x, pixel.y});
    const double denominator = n.dot(ray);
    if (std::abs(denominator) < 1e-6) return false;
    const double t = n.dot(c) / denominator;
    if (t <= 0.0) return false;
    out.push_back(T_base_rgb * (ray * t));
  }
  return true;
}

namespace {

/// The points that can be hull vertices (Akl-Toussaint): a point strictly
/// inside the polygon of the eight extremes along x, y and the diagonals is
/// not one. The floor region holds ~20k points and minAreaRect sorts them
/// all; after this filter a few hundred remain and the hull is the same.
std::vector<cv::Point2f> hull_candidates(const std::vector<cv::Point2f>& points) {
  if (points.size() < 64) return points;
  // Extremes in counter-clockwise order: +x, +x+y, +y, -x+y, -x, -x-y, -y, +x-y (the first point
  // of the highest score along each; the sums of two floats are exact in double).
  std::array<cv::Point2f, 8> extreme;
  std::array<double, 8> best;
  best.fill(-std::numeric_limits<double>::infinity());
  for (const cv::Point2f& p : points) {
    const auto x = static_cast<double>(p.x);
    const auto y = static_cast<double>(p.y);
    const std::array<double, 8> score = {x, x + y, y, y - x, -x, -(x + y), -y, x - y};
    for (std::size_t d = 0; d < 8; ++d) {
      if (score[d] > best[d]) {
        best[d] = score[d];
        extreme[d] = p;
      }
    }
  }
  std::vector<cv::Point2f> polygon;
  for (const cv::Point2f& p : extreme) {
    if (polygon.empty() || (p != polygon.back() && p != polygon.front())) polygon.push_back(p);
  }
  if (polygon.size() < 3) return points;
  // Each side as its start and direction, so that a point's test is one cross product per side.
  struct Side {
    double x, y, dx, dy;
  };
  std::vector<Side> sides;
  sides.reserve(polygon.size());
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const cv::Point2d a = polygon[i];
    const cv::Point2d b = polygon[(i + 1) % polygon.size()];
    sides.push_back({a.x, a.y, b.x - a.x, b.y - a.y});
  }
  const auto strictly_inside = [&](const cv::Point2f& p) {
    const auto x = static_cast<double>(p.x);
    const auto y = static_cast<double>(p.y);
    for (const Side& side : sides) {
      if (side.dx * (y - side.y) - side.dy * (x - side.x) <= 0.0) return false;
    }
    return true;
  };
  std::vector<cv::Point2f> kept;
  for (const cv::Point2f& p : points) {
    if (!strictly_inside(p)) kept.push_back(p);
  }
  return kept;
}

}  // namespace

void keep_long_side_on_x(Face& face) {
  if (face.width_m <= face.length_m) return;
  const Eigen::Vector3d x = face.T_base_face.linear().col(1);
  const Eigen::Vector3d z = face.T_base_face.linear().col(2);
  face.T_base_face.linear().col(0) = x;
  face.T_base_face.linear().col(1) = z.cross(x);
  std::swap(face.length_m, face.width_m);
}

void frame_from_outline(const std::vector<Eigen::Vector3d>& outline, const Plane& plane, double pad_m, Face& face) {
  // An in-plane basis: base x projected on the plane (or y when the plane faces sideways).
  const Eigen::Vector3d& n = plane.normal;
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitX() - n * n.x();
  if (e1.norm() < 1e-3) e1 = Eigen::Vector3d::UnitY() - n * n.y();
  e1.normalize();
  const Eigen::Vector3d e2 = n.cross(e1);
  // minAreaRect in millimetres keeps float precision at the 0.1 mm level.
  std::vector<cv::Point2f> flat;
  flat.reserve(outline.size());
  for (const auto& p : outline) {
    const Eigen::Vector3d d = p - plane.centroid;
    flat.emplace_back(static_cast<float>(d.dot(e1) * 1000.0), static_cast<float>(d.dot(e2) * 1000.0));
  }
  if (flat.size() < 3) return;
  const cv::RotatedRect rect = cv::minAreaRect(hull_candidates(flat));
  double length = static_cast<double>(rect.size.width) / 1000.0;
  double width = static_cast<double>(rect.size.height) / 1000.0;
  double angle = static_cast<double>(rect.angle) * 3.14159265358979323846 / 180.0;
  if (width > length) {
    std::swap(length, width);
    angle += 3.14159265358979323846 / 2.0;
  }
  const Eigen::Vector3d centre = plane.centroid + e1 * (static_cast<double>(rect.center.x) / 1000.0) +
                                 e2 * (static_cast<double>(rect.center.y) / 1000.0);
  const Eigen::Vector3d x_axis = (e1 * std::cos(angle) + e2 * std::sin(angle)).normalized();
  face.T_base_face = Transform::Identity();
  face.T_base_face.linear().col(0) = x_axis;
  face.T_base_face.linear().col(1) = n.cross(x_axis);
  face.T_base_face.linear().col(2) = n;
  face.T_base_face.translation() = centre;
  face.length_m = length + 2.0 * pad_m;
  face.width_m = width + 2.0 * pad_m;
}

}  // namespace binpick::vision
