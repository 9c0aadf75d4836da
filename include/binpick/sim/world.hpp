#pragma once
// The virtual cell: boxes in a bin with honest support, two sensors that
// render them, and a judge that decides picks from ground truth.
//
// Geometry lives in the bin frame (origin at the inner floor centre, z up);
// truth and picks are in the robot base frame like everything else.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "binpick/core/types.hpp"
#include "binpick/recording/recording.hpp"
#include "binpick/sim/options.hpp"

namespace binpick::sim {

enum class Surface { none, minimal, high, glossy };
const char* to_string(Surface surface);
/// "none", "minimal", "high" or "glossy"; throws std::invalid_argument otherwise.
Surface surface_from_string(const std::string& name);

enum class Symbology { ean13, code128 };

enum class BoxKind {
  box,      ///< a carton to pick (in truth.yaml)
  plate,    ///< the verification plate (in truth.yaml, it is what the pipeline must localise)
  fixture,  ///< the plate's post: scenery
  charuco,  ///< the calibration board: scenery
};

struct Box {
  int id = 0;
  BoxKind kind = BoxKind::box;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< along box x, y, z (m)
  Transform T_bin_box = Transform::Identity();     ///< box frame at the geometric centre, in the bin frame
  Surface surface = Surface::none;
  std::string barcode;  ///< empty when the box carries none
  Symbology symbology = Symbology::ean13;
  std::uint32_t appearance_seed = 0;  ///< print, label and tape layout
  std::vector<int> rests_on;          ///< ids of the boxes it stands or leans on (empty: floor or wall)
  bool leaning = false;               ///< tilted, held by a neighbour's edge or a wall
};

enum class PickOutcome {
  success,
  no_box,    ///< no top face under the suction cup
  tilted,    ///< tool z more than max_tilt_deg from the face's inward normal
  too_high,  ///< the cup stops above the face by more than the compliance: no seal
  too_low,   ///< the cup would be pushed into the face beyond the compliance: collision
  off_face,  ///< the cup overhangs the face's edge
  not_free,  ///< another box rests or leans on it
  hidden,    ///< too little of the face can be reached from above
};
const char* to_string(PickOutcome outcome);

/// The judge's decision on one pick, with the numbers it was made from.
struct PickDecision {
  PickOutcome outcome = PickOutcome::no_box;
  int box_id = -1;               ///< the box under the cup, -1 when none
  std::string reason;            ///< a sentence for logs
  double tilt_deg = 0.0;         ///< tool z against the inward normal
  double height_error_mm = 0.0;  ///< + above the face, - pushed into it
  double edge_margin_mm = 0.0;   ///< distance from the cup's rim to the nearest face edge (negative: overhang)
  bool success() const { return outcome == PickOutcome::success; }
};

/// What settling did after a removal.
struct SettleReport {
  std::vector<int> moved;  ///< boxes that dropped, slid or fell flat
  std::vector<int> lost;   ///< boxes that found no place in the bin and were taken out
};

class SceneRenderer;

/// Not thread-safe: render(), truth() and the judge share lazily built render
/// state; callers on several threads serialise (SimulatedFrameSource::world_mutex).
class World {
 public:
  /// Generates options.scene (throws std::invalid_argument on impossible options).
  explicit World(const SimOptions& options);
  /// A constructed scene: the boxes as given (supports are recomputed; no settling).
  World(const SimOptions& options, std::vector<Box> boxes);
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;

  const SimOptions& options() const { return options_; }
  const std::vector<Box>& boxes() const { return boxes_; }
  const Box* find(int id) const;
  /// Boxes and the plate: what truth.yaml lists.
  int item_count() const;
  const BinGeometry& bin() const { return bin_; }
  Transform T_base_box(const Box& box) const { return bin_.T_base_bin * box.T_bin_box; }

  /// The calibration the frames are to be read with (with the injected error).
  const CellCalibration& calibration() const { return reported_calibration_; }
  /// The calibration the frames were rendered with.
  const CellCalibration& true_calibration() const { return true_calibration_; }

  /// Renders the RGB and ToF frames; the noise follows from the seed and frame_index. With
  /// depth_frames > 1 the depth is the average of that many ToF frames, each with noise of its
  /// own, as a capture with sensors.pairing.depth_frames takes it.
  FrameSet render(int frame_index = 0, std::uint64_t stamp_ns = 0, int depth_frames = 1) const;
  /// Ground truth of the current state, with the visible share of each top face.
  recording::FrameTruth truth() const;

  /// Decides a pick from ground truth without changing the world.
  PickDecision judge_pick(const PickPose& pose) const;
  /// Judges the pick; on success the box leaves the bin and the rest settles.
  PickDecision pick(const PickPose& pose, SettleReport* settled = nullptr);
  /// Takes a box out (whatever rests on it) and settles the rest.
  SettleReport remove_box(int id);

  /// The tool pose at the centre of a box's top face, as a perfect pipeline would send it.
  PickPose ideal_pick(int id) const;
  /// The picked box's barcode as the scanner camera of the barcode zone sees
  /// it (8-bit grey): the box held by the gripper, the side carrying the
  /// barcode turned to the scanner. Empty when the box has no barcode.
  cv::Mat render_barcode_view(int id, int frame_index = 0) const;

  /// Deepest interpenetration between any two objects (m); 0 for an honest scene.
  double max_interpenetration() const;
  /// Distance the lowest corner of an unsupported box floats above its support (m); 0 for an honest scene.
  double max_floating() const;

 private:
  void build_calibration();
  void update_supports();

  SimOptions options_;
  BinGeometry bin_;
  std::vector<Box> boxes_;
  CellCalibration true_calibration_;
  CellCalibration reported_calibration_;
  SceneRenderer& renderer() const;  ///< built on first use: its ray tables take a moment
  mutable std::unique_ptr<SceneRenderer> renderer_;
};

}  // namespace binpick::sim
