#pragma once
// A box face found by either profile's localization, before ranking.

#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "binpick/core/transform.hpp"
#include "binpick/core/types.hpp"

namespace binpick::vision {

struct Face {
  Transform T_base_face = Transform::Identity();  ///< origin at the face centre, z = outward normal, x = long side
  double length_m = 0.0;
  double width_m = 0.0;
  double rms_m = 0.0;                         ///< plane fit residual
  double confidence = 0.0;                    ///< 0..1
  int segment = -1;                           ///< RGB segment it came from, or -1
  bool rgb_outline = false;                   ///< centre and axis from the RGB outline (else from the depth points)
  double higher_border = 0.0;                 ///< share of the outline against a surface higher than the face
  double hidden_share = 0.0;                  ///< share of its top that higher neighbours may hide from the ToF
  double continued_side_m = 0.0;              ///< its level going on past a side against higher surfaces (m)
  double raised_share = 0.0;                  ///< share of the depth points inside it well above its plane
  std::optional<double> sunken_share;         ///< share of them well below it (seen through a hole); unset: not read
  double fold_deg = 0.0;                      ///< angle between the planes of two parts of it that surely differ
  std::vector<Eigen::Vector3f> support;       ///< the plane's inlier points (base frame)
  std::vector<cv::Point2f> mask_rgb_polygon;  ///< outline in RGB pixels
};

/// Plane through `centroid` with unit `normal`.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double rms_m = 0.0;
  int inliers = 0;
  double distance(const Eigen::Vector3d& p) const { return normal.dot(p - centroid); }
};

/// Least-squares plane (PCA) of points; the normal is turned towards `up`.
Plane fit_plane(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3d& up);

/// The image rectangle holding the bin's inner box (floor and rim corners), grown by `margin_m` on
/// all four sides, as `camera` at `T_camera_bin` sees it, clipped to the image; nullopt when a
/// corner lies behind the camera or nothing of it is in the image.
std::optional<cv::Rect> bin_rect_in_image(const CameraIntrinsics& camera, const Transform& T_camera_bin,
                                          const BinGeometry& bin, double margin_m);

/// The robot base frame as seen from the cell's RGB camera.
Transform rgb_from_base(const CellCalibration& calibration);

/// The RGB pixel of base point `p` (camera `rgb`, at `T_rgb_base`); false when it lies behind the camera.
bool project_to_rgb(const CameraIntrinsics& rgb, const Transform& T_rgb_base, const Eigen::Vector3d& p,
                    Eigen::Vector2d& uv);

/// The base-frame points where the rays of RGB `pixels` (camera `rgb`, at `T_rgb_base`) meet
/// `plane`; false when a ray runs along it or meets it behind the camera.
bool back_project_onto_plane(const CameraIntrinsics& rgb, const Transform& T_rgb_base,
                             const std::vector<cv::Point2f>& pixels, const Plane& plane,
                             std::vector<Eigen::Vector3d>& out);

/// The face frame and size from points lying on `plane`: the minimum-area
/// rectangle of their projection gives the centre and the long side.
/// `pad_m` is added to both sides (the half pixel a sampled outline misses).
void frame_from_outline(const std::vector<Eigen::Vector3d>& outline, const Plane& plane, double pad_m, Face& face);

/// Keeps x along the long side once a cut changed the face's size: where the width is now the
/// larger, the frame turns by 90 degrees about its normal and length and width swap.
void keep_long_side_on_x(Face& face);

}  // namespace binpick::vision
