#pragma once
// Faces of one level that overlap at an end strip, the larger one cut back to the smaller one's side.
//
// Boxes of one height do not overlap. Where a region grew a strip into its neighbour (a concave
// cut through an L of pressed boxes runs slanted when the corner's border is ragged, and the
// parts' rectangles take in the triangle beyond), the seam split leaves a face a third too long
// over the neighbour's end, while the neighbour's own face, found whole, ends at the seam. The
// snapped face's side is the seam; the larger face is cut back to it and fitted again.

#include <vector>

#include "binpick/core/schema.hpp"
#include "binpick/vision/face.hpp"

namespace binpick::vision {

struct OverlapTrimOptions {
  bool enabled = true;
  double level_m = 0.015;           ///< the smaller face's centre this near the larger one's plane is on its level
  double max_turn_deg = 5.0;        ///< their normals this near parallel, their sides too (or at right angles)
  double min_overlap_m = 0.010;     ///< the smaller face reaches this far into the larger one, past edge noise
  double max_overlap_share = 0.45;  ///< and no more than this share of the larger face's extent along it
  double end_tolerance_m = 0.006;   ///< the smaller face's far side at most this far inside the larger one's end
  double min_across_share = 0.7;    ///< the strip runs across this share of the larger face

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("enabled", enabled,
            "Cut back a face that overlaps a smaller face of its level at an end strip to that face's side, and fit "
            "it again: boxes of one height do not overlap, and a face snapped to the image's edges on 3 or 4 sides "
            "ends at the seam.");
    v.field("level_m", level_m, "The smaller face's centre within this of the larger face's plane is on its level (m).",
            schema::range(0.001, 0.1));
    v.field("max_turn_deg", max_turn_deg,
            "The two faces' normals within this angle of each other, and their sides within it of parallel or of "
            "right angles (deg).",
            schema::range(0.0, 45.0));
    v.field("min_overlap_m", min_overlap_m,
            "The smaller face reaches at least this far inside the larger one; less is the two rectangles' edge "
            "noise (m).",
            schema::range(0.0, 0.2));
    v.field("max_overlap_share", max_overlap_share,
            "It reaches at most this share of the larger face's extent along the strip: deeper, the larger face is "
            "not a box with a strip of its neighbour.",
            schema::range(0.0, 1.0));
    v.field("end_tolerance_m", end_tolerance_m,
            "The smaller face's far side lies at most this far inside the larger face's end, so that the overlap is "
            "an end strip of the larger face (m).",
            schema::range(0.0, 0.1));
    v.field("min_across_share", min_across_share,
            "The strip runs across at least this share of the larger face: a neighbour's end runs across the whole "
            "of it, a fragment of the face itself (a label snapped as a face) across part of it.",
            schema::range(0.0, 1.0));
  }
};

class OverlapTrimmer {
 public:
  explicit OverlapTrimmer(const OverlapTrimOptions& options) : options_(options) {}
  /// Cuts back, in place, each of `candidates` (indices into `faces`) that overlaps a smaller candidate at an end
  /// strip; only a smaller face whose outline came from the image (`rgb_outline`) cuts. Each face is cut at most
  /// once. Returns the indices of the faces cut, to be fitted again.
  std::vector<int> trim(std::vector<Face>& faces, const std::vector<int>& candidates) const;

 private:
  OverlapTrimOptions options_;
};

}  // namespace binpick::vision
