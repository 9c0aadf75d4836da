#pragma once
// Detections against ground truth (truth.yaml): recall and precision of the
// pickable top faces, whether rank 0 is a free box, and the pose errors of
// each matched face (centre, normal, long axis), per surface type.

#include <map>
#include <string>
#include <vector>

#include "binpick/core/schema.hpp"
#include "binpick/core/types.hpp"
#include "binpick/recording/recording.hpp"

namespace binpick::vision {

struct EvaluationOptions {
  double match_distance_m = 0.04;  ///< a detection matches the truth face whose centre is nearest, within this
  double max_size_error = 0.25;    ///< and finds it only with its long and short side within this share of true

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("match_distance_m", match_distance_m, "Largest centre distance for a detection to match a face (m).",
            schema::range(0.001, 1.0));
    v.field("max_size_error", max_size_error,
            "A matched detection finds the face only when its length and width are each within this share of the "
            "face's: two boxes of one height found as one face, centred on the middle one of three, do not count.",
            schema::range(0.0, 10.0));
  }
};

struct FaceMatch {
  int rank = 0;
  int box_id = -1;        ///< matched truth box, -1 when none
  bool pickable = false;  ///< the matched box is pickable
  std::string surface;
  double centre_error_mm = 0.0;
  double normal_error_deg = 0.0;
  double axis_error_deg = 0.0;  ///< long side, modulo 180 deg (90 deg for square faces)
  bool axis_defined = true;     ///< false for square faces, where the long side is arbitrary
  double size_error = 0.0;      ///< the larger of its length's and width's error, as a share of the true ones
  bool size_ok = true;          ///< size_error within max_size_error
};

/// One frame's evaluation; the counts add up over frames.
struct FrameEvaluation {
  int pickable = 0;  ///< pickable boxes in the truth
  int detections = 0;
  int true_positives = 0;   ///< detections matching a pickable box, once each
  int false_positives = 0;  ///< unmatched, duplicate or not pickable
  bool rank0_free = true;   ///< rank 0 is a pickable box (true when nothing is detected and nothing is pickable)
  std::vector<FaceMatch> matches;
  std::vector<int> missed;                         ///< ids of the pickable boxes no detection matched
  std::map<std::string, int> pickable_by_surface;  ///< pickable boxes per surface type
};

FrameEvaluation evaluate_frame(const std::vector<BoxCandidate>& detections, const recording::FrameTruth& truth,
                               const EvaluationOptions& options = {});

/// Statistics over many frames, overall and per surface type.
struct ErrorStats {
  int count = 0;
  double centre_mean_mm = 0.0, centre_max_mm = 0.0;
  double normal_mean_deg = 0.0, normal_max_deg = 0.0;
  double axis_mean_deg = 0.0, axis_max_deg = 0.0;
  int axis_count = 0;
};

struct EvaluationSummary {
  int frames = 0;
  int pickable = 0;
  int detections = 0;
  int true_positives = 0;
  int false_positives = 0;
  int rank0_failures = 0;
  ErrorStats overall;
  std::map<std::string, ErrorStats> by_surface;  ///< of the true positives: count is the boxes found
  std::map<std::string, int> pickable_by_surface;
  double recall() const { return pickable > 0 ? static_cast<double>(true_positives) / pickable : 1.0; }
  double precision() const { return detections > 0 ? static_cast<double>(true_positives) / detections : 1.0; }
  void add(const FrameEvaluation& frame);
};

}  // namespace binpick::vision
