#include "binpick/vision/overlap_trim.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "binpick/core/transform.hpp"

namespace binpick::vision {

namespace {

/// Where `smaller` cuts `larger` back: along larger's axis `axis`, on the side `sign`, to `to_m`
/// (in larger's frame, outward along sign * axis).
struct TrimCut {
  int axis = -1;
  double sign = 1.0;
  double to_m = 0.0;
  double overlap_m = 0.0;
};

}  // namespace

std::vector<int> OverlapTrimmer::trim(std::vector<Face>& faces, const std::vector<int>& candidates) const {
  std::vector<int> cut_faces;
  if (!options_.enabled) return cut_faces;
  const auto area = [&](int k) {
    const Face& f = faces[static_cast<std::size_t>(k)];
    return f.length_m * f.width_m;
  };
  std::vector<int> by_area = candidates;
  std::stable_sort(by_area.begin(), by_area.end(), [&](int a, int b) { return area(a) > area(b); });
  std::vector<bool> cut(faces.size(), false);
  const double max_turn = deg_to_rad(options_.max_turn_deg);
  const double cos_turn = std::cos(max_turn);
  for (const int p : by_area) {
    Face& larger = faces[static_cast<std::size_t>(p)];
    const Transform larger_from_base = larger.T_base_face.inverse();
    const std::array<double, 2> half{larger.length_m / 2.0, larger.width_m / 2.0};
    TrimCut best;
    for (const int q : candidates) {
      const Face& smaller = faces[static_cast<std::size_t>(q)];
      if (q == p || cut[static_cast<std::size_t>(q)] || !smaller.rgb_outline || area(q) > area(p)) continue;
      const Transform in_larger = larger_from_base * smaller.T_base_face;
      if (std::abs(in_larger.translation().z()) > options_.level_m || in_larger.linear()(2, 2) < cos_turn) continue;
      const Eigen::Vector3d x_axis = in_larger.linear().col(0);
      const double turn = std::fmod(std::atan2(x_axis.y(), x_axis.x()) + 2.0 * kPi + kPi / 4.0, kPi / 2.0) - kPi / 4.0;
      if (std::abs(turn) > max_turn) continue;
      // The smaller face's extent along the larger one's axes, from its corners.
      std::array<double, 2> lo{1e9, 1e9}, hi{-1e9, -1e9};
      for (const double su : {-1.0, 1.0}) {
        for (const double sv : {-1.0, 1.0}) {
          const Eigen::Vector3d corner =
              in_larger * Eigen::Vector3d(su * smaller.length_m / 2.0, sv * smaller.width_m / 2.0, 0.0);
          for (std::size_t a = 0; a < 2; ++a) {
            lo[a] = std::min(lo[a], corner[static_cast<Eigen::Index>(a)]);
            hi[a] = std::max(hi[a], corner[static_cast<Eigen::Index>(a)]);
          }
        }
      }
      for (std::size_t a = 0; a < 2; ++a) {
        const std::size_t b = 1 - a;
        const double across = std::min(hi[b], half[b]) - std::max(lo[b], -half[b]);
        if (across < options_.min_across_share * 2.0 * half[b]) continue;
        for (const double sign : {1.0, -1.0}) {
          // In the outward coordinate of this side: the smaller face's near and far sides.
          const double near = sign > 0.0 ? lo[a] : -hi[a];
          const double far = sign > 0.0 ? hi[a] : -lo[a];
          const double overlap = half[a] - near;
          if (overlap < options_.min_overlap_m || overlap > options_.max_overlap_share * 2.0 * half[a] ||
              far < half[a] - options_.end_tolerance_m || overlap <= best.overlap_m) {
            continue;
          }
          best = {static_cast<int>(a), sign, near, overlap};
        }
      }
    }
    if (best.axis < 0) continue;
    // The kept part runs from the far end (-half) to the cut, in the outward coordinate.
    const auto a = static_cast<std::size_t>(best.axis);
    const double extent = best.to_m + half[a];
    const Eigen::Vector3d axis = larger.T_base_face.linear().col(best.axis);
    larger.T_base_face.translation() += axis * (best.sign * (best.to_m - half[a]) / 2.0);
    (a == 0 ? larger.length_m : larger.width_m) = extent;
    keep_long_side_on_x(larger);
    cut[static_cast<std::size_t>(p)] = true;
    cut_faces.push_back(p);
  }
  return cut_faces;
}

}  // namespace binpick::vision
