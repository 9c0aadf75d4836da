#pragma once
// Constructed bin scenes for the perception tests and the benchmark: boxes
// as oriented cuboids, a ray-cast ToF frame with Gaussian noise and dropouts,
// an RGB frame drawn face by face (painter's order) with dark seams, and a
// segmenter that returns the true top-face outlines. Deterministic per seed.

#include <cstdint>
#include <string>
#include <vector>

#include "binpick/core/types.hpp"
#include "binpick/recording/recording.hpp"
#include "binpick/vision/segmentation.hpp"

namespace binpick::vision::testing {

struct SceneBox {
  int id = 0;
  Eigen::Vector3d size{0.2, 0.15, 0.1};  ///< along box x, y, z (m)
  Transform T_base_box = Transform::Identity();
  cv::Vec3b color{60, 120, 200};
  std::string surface = "minimal";  ///< none | minimal | high | glossy
  std::vector<int> rests_on;
};

struct SceneOptions {
  double depth_noise_m = 0.0015;  ///< ToF noise sigma at the bin
  double dropout_share = 0.002;   ///< random missing pixels
  double rgb_noise = 2.0;         ///< grey-level sigma
  std::uint32_t seed = 1;
};

/// The test cell: ToF 224x172 and RGB 2048x1536 1.2 m above the bin floor,
/// bin 600x400x250 with its floor at base z = 0.
CellCalibration test_calibration();

struct Scene {
  std::string name;
  std::vector<SceneBox> boxes;
  CellCalibration calibration;
  FrameSet frames;
  recording::FrameTruth truth;
  SegmentationResult true_segments;  ///< one segment per visible top face, labels painted in view order
};

/// Renders `boxes` (their poses in base frame) into a scene.
Scene render_scene(std::string name, std::vector<SceneBox> boxes, const SceneOptions& options = {});

/// A box lying flat on the floor (z up), centred at (x, y) in the bin, yaw in degrees.
SceneBox flat_box(int id, double x, double y, double yaw_deg, Eigen::Vector3d size, double floor_z = 0.0);

/// The named test scenes: single, adjacent, stacked, tilted, cluttered.
Scene make_scene(const std::string& name, std::uint32_t seed = 1);
std::vector<std::string> scene_names();

/// A segmenter that returns a fixed result (the scene's true segments).
class FixedSegmenter final : public Segmenter {
 public:
  explicit FixedSegmenter(SegmentationResult result) : result_(std::move(result)) {}
  SegmentationResult segment(const cv::Mat&, const cv::Rect&) const override { return result_; }

 private:
  SegmentationResult result_;
};

}  // namespace binpick::vision::testing
