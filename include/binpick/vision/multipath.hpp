#pragma once
// The bin walls' multipath: a ToF pixel also receives its own light bounced off
// a nearby wall, which arrives late, so surfaces inside the bin read farther
// than they are, most at the walls. Modelled as a range bias of
// wall_bias_mm * exp(-d / decay_m), d the horizontal distance to the nearest
// wall, for points inside the bin below its rim: removed from the depth before
// any stage sees it, and measured on the floor of an empty bin
// (binpick-multipath).

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "binpick/core/schema.hpp"
#include "binpick/core/types.hpp"

namespace binpick::vision {

/// The multipath model's two numbers.
struct WallMultipathOptions {
  double wall_bias_mm = 4.0;  ///< range bias at a wall; 0 = no correction
  double decay_m = 0.05;      ///< distance from the wall over which the bias falls to 1/e

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("wall_bias_mm", wall_bias_mm,
            "Range bias of the bin walls' multipath at a wall (mm), removed from every reading inside the "
            "bin below its rim before any stage sees the depth; it falls off as exp(-d / decay_m) with the "
            "distance d to the nearest wall. Measure it on an empty bin with binpick-multipath; the default "
            "is the simulated sensor's. 0 = no correction (also when the calibration has no bin).",
            schema::range(0.0, 50.0));
    v.field("decay_m", decay_m, "Distance from the wall over which the multipath bias falls to 1/e (m).",
            schema::range(0.001, 0.5));
  }
};

/// Removes the modelled wall multipath (WallMultipathOptions) from a depth image in metres.
class WallMultipathCorrector {
 public:
  WallMultipathCorrector(const CellCalibration& calibration, const WallMultipathOptions& options);

  /// False when the bias is 0 or the calibration has no bin: correct() then changes nothing.
  bool enabled() const { return enabled_; }

  /// The modelled range bias (m) of a point given in the depth sensor's frame; 0 outside the bin's
  /// footprint or above its rim.
  double range_bias_m(const Eigen::Vector3d& p_depth) const;

  /// Subtracts the bias along each pixel's ray from `depth_m` (CV_32FC1 metres, 0 = none) in place;
  /// returns the number of readings changed.
  int correct(cv::Mat& depth_m) const;

 private:
  /// The bias (m) of a point in the bin's frame; nothing outside its footprint or above its rim.
  std::optional<float> bias_in_bin(const Eigen::Vector3f& p_bin) const;

  bool enabled_ = false;
  Eigen::Matrix3f bin_rotation_ = Eigen::Matrix3f::Identity();  ///< depth frame -> bin frame
  Eigen::Vector3f bin_translation_ = Eigen::Vector3f::Zero();
  float half_length_m_ = 0.0f;
  float half_width_m_ = 0.0f;
  float rim_height_m_ = 0.0f;
  float inverse_lut_step_ = 0.0f;          ///< table entries per metre of distance to the wall
  std::vector<float> bias_lut_;            ///< range bias (m) against the distance to the wall
  std::vector<Eigen::Vector3f> bin_rays_;  ///< per depth pixel, its ray at z = 1 turned into the bin frame
  std::vector<float> ray_lengths_;         ///< |ray|: range per unit of depth
};

/// What the floor of an empty bin says about the multipath (fit_wall_multipath).
struct WallMultipathFit {
  bool ok = false;
  std::string why_not;             ///< when not ok: what was missing
  double wall_bias_mm = 0.0;       ///< the range bias at a wall
  double decay_m = 0.0;            ///< over which it falls to 1/e
  double floor_offset_mm = 0.0;    ///< the floor's reading beyond the calibrated floor, far from the walls
  double rms_mm = 0.0;             ///< of the readings around the fitted curve
  int points = 0;                  ///< floor readings used
  std::vector<double> profile_mm;  ///< mean range residual per profile_step_m of distance to the wall
  std::vector<int> profile_count;  ///< readings in each step
  double profile_step_m = 0.005;
};

struct WallMultipathFitOptions {
  double max_residual_m = 0.05;        ///< readings farther than this from the calibrated floor are not floor
  double min_wall_distance_m = 0.005;  ///< nearer the wall a pixel mixes the floor with the wall's foot
  double min_decay_m = 0.005;          ///< the decay lengths searched
  double max_decay_m = 0.2;
  int min_points = 500;  ///< fewer floor readings: no fit
};

/// Fits the multipath model to the range residuals of the bin floor's readings (`depth_m`: CV_32FC1
/// metres, one or more frames of the empty bin) against the calibrated floor, with a free offset.
WallMultipathFit fit_wall_multipath(const std::vector<cv::Mat>& depth_m, const CellCalibration& calibration,
                                    const WallMultipathFitOptions& options = {});

}  // namespace binpick::vision
