#pragma once
// Rasterizing renderer of the cell: a z-buffer of face ids in a pinhole
// image (with a margin for the lens distortion), then per output sample the
// exact ray-plane hit of that face, shaded (colour camera) or measured
// (ToF: mixed returns over sub-rays, amplitude, noise, dropouts, multipath).

#include <map>
#include <memory>
#include <vector>

#include "appearance.hpp"
#include <opencv2/core.hpp>

#include "binpick/core/types.hpp"
#include "binpick/sim/options.hpp"
#include "binpick/sim/world.hpp"

namespace binpick::sim {

/// A camera as the renderer uses it: where it is, its lens, and the rays of
/// all output samples (supersampled for the ToF sensor).
struct View {
  CameraIntrinsics camera;  ///< the real lens (with distortion)
  Transform T_cam_bin;      ///< bin frame -> camera frame
  int samples = 1;          ///< sub-rays per pixel side
  // The pinhole raster that the faces are drawn into.
  int raster_width = 0;
  int raster_height = 0;
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  /// Normalized undistorted (x, y) per sample, row-major, the sub-rays of a pixel together; then one per
  /// pixel centre when samples > 1. Shared between views of the same lens (the table is costly to build).
  std::shared_ptr<const std::vector<cv::Vec2f>> ray_table;
  const cv::Vec2f* rays = nullptr;
  const cv::Vec2f* pixel_rays = nullptr;
};
View make_view(const CameraIntrinsics& camera, const Transform& T_cam_bin, int samples);

/// A pinhole camera from its field of view (vfov 0: square pixels), centred, with `dist` (up to 5).
CameraIntrinsics pinhole(int width, int height, double hfov_deg, double vfov_deg, const std::vector<double>& dist);

/// One thing to draw: a box (carton, plate, scenery) with its look.
struct RenderObject {
  Box box;  ///< geometry (T_bin_box, size); its id is negative for the bin and the floor
  std::shared_ptr<const Appearance> look;
};

/// The face ids of a raster: object index * 6 + face, -1 for nothing.
struct IdRaster {
  cv::Mat ids;  ///< CV_32SC1, raster size
};

class SceneRenderer {
 public:
  SceneRenderer(const SimOptions& options, const BinGeometry& bin, const CellCalibration& calibration);

  FrameSet render(const std::vector<Box>& boxes, int frame_index, std::uint64_t stamp_ns);
  /// One more ToF frame of the same scene, with noise of its own (repeat >= 1; repeat 0 is render()'s).
  DepthFrame measure_depth(const std::vector<Box>& boxes, int frame_index, int repeat, std::uint64_t stamp_ns);
  /// Visible share of each item's top face as the ToF sensor sees it.
  std::map<int, double> visible_top_fractions(const std::vector<Box>& boxes);
  /// The scanner camera's view of a box's barcode side (grey); empty without a barcode.
  cv::Mat render_barcode_view(const Box& box, int frame_index);

 private:
  std::vector<RenderObject> objects(const std::vector<Box>& boxes);
  std::shared_ptr<const Appearance> look_of(const Box& box);
  cv::Mat shade_rgb(const std::vector<RenderObject>& objects, const View& view, std::uint64_t noise_seed) const;
  void measure_tof(const std::vector<RenderObject>& objects, const View& view, std::uint64_t noise_seed, cv::Mat& depth,
                   cv::Mat& amplitude) const;

  SimOptions options_;
  BinGeometry bin_;
  View rgb_view_;
  View tof_view_;
  std::vector<RenderObject> scenery_;
  std::map<std::pair<int, std::uint32_t>, std::shared_ptr<const Appearance>> looks_;
};

/// Rasterizes the objects' faces into the view's pinhole raster.
IdRaster rasterize(const std::vector<RenderObject>& objects, const View& view);

}  // namespace binpick::sim
