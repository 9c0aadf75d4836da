#include "binpick/vision/ranking.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace binpick::vision {

namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
}

PickRanker::PickRanker(const RankingOptions& options, std::optional<BinGeometry> bin)
    : options_(options), bin_(std::move(bin)) {}

bool PickRanker::over(const std::vector<Eigen::Vector3f>& points, const Face& face, double grow_m) const {
  const Transform face_from_base = face.T_base_face.inverse();
  const double half_length = face.length_m / 2.0 + grow_m;
  const double half_width = face.width_m / 2.0 + grow_m;
  int above = 0;
  for (const auto& p : points) {
    const Eigen::Vector3d q = face_from_base * p.cast<double>();
    if (q.z() > options_.stack_threshold_m && std::abs(q.x()) < half_length && std::abs(q.y()) < half_width) {
      if (++above >= options_.min_cover_points) return true;
    }
  }
  return false;
}

bool PickRanker::covers(const Face& other, const Face& face) const { return over(other.support, face, 0.0); }

bool PickRanker::leans_on(const Face& other, const Face& face) const {
  if (options_.lean_reach_m <= 0.0) return false;
  // A box's face, not a fragment, a strip of the bin's wall or two faces in one; leaning on a
  // level face (leaning boxes leaning on each other are left to the other rules).
  if (static_cast<int>(other.support.size()) < options_.min_box_points || on_bin_wall(other) ||
      other.fold_deg > options_.max_fold_deg) {
    return false;
  }
  const double sin_level = std::sin(options_.level_first_deg * kDegToRad);
  if (face.T_base_face.linear().col(2).head<2>().norm() >= sin_level) return false;
  // A plane's normal leans towards its lower side: the face rises along the opposite direction,
  // and a box leaning on another rises towards it.
  const Eigen::Vector3d normal = other.T_base_face.linear().col(2);
  const Eigen::Vector2d downhill = normal.head<2>();
  if (downhill.norm() < sin_level) return false;
  const Eigen::Vector2d uphill = -downhill.normalized();
  const Eigen::Vector2d towards_face = (face.T_base_face.translation() - other.T_base_face.translation()).head<2>();
  constexpr double kCosCone = 0.5;  // within 60 deg of straight uphill
  if (uphill.dot(towards_face) < kCosCone * towards_face.norm()) return false;
  // Its upper end reaches over the face's plane to near its outline: the points there lie at the
  // top of the leaning face, where it rests (a leaning box passing beside a face is near it lower down).
  double top = -std::numeric_limits<double>::infinity();
  for (const auto& p : other.support) top = std::max(top, uphill.dot(p.head<2>().cast<double>()));
  std::vector<Eigen::Vector3f> upper_end;
  for (const auto& p : other.support) {
    if (uphill.dot(p.head<2>().cast<double>()) >= top - 2.0 * options_.lean_reach_m) upper_end.push_back(p);
  }
  return over(upper_end, face, options_.lean_reach_m);
}

bool PickRanker::cup_lands_on_surface(const Face& face) const {
  if (face.support.empty()) return false;
  const double area = std::max(face.length_m * face.width_m, 1e-9);
  const double radius = options_.cup_diameter_m / 2.0;
  const double expected = static_cast<double>(face.support.size()) * (3.14159265358979323846 * radius * radius) / area;
  const Eigen::Vector3d centre = face.T_base_face.translation();
  const Eigen::Vector3d normal = face.T_base_face.linear().col(2);
  int under_cup = 0;
  for (const auto& p : face.support) {
    Eigen::Vector3d d = p.cast<double>() - centre;
    d -= normal * normal.dot(d);
    if (d.squaredNorm() <= radius * radius) ++under_cup;
  }
  return under_cup >= options_.min_cup_support * expected;
}

bool PickRanker::on_bin_wall(const Face& face) const {
  if (!bin_) return false;
  const double half_min_side = (options_.cup_diameter_m + 2.0 * options_.cup_margin_m) / 2.0;
  const Eigen::Vector3d in_bin = bin_->T_base_bin.inverse() * face.T_base_face.translation();
  return !bin_->over_floor(in_bin, -half_min_side);
}

double PickRanker::overlap(const Face& a, const Face& b) const {
  const Face& smaller = a.length_m * a.width_m <= b.length_m * b.width_m ? a : b;
  const Face& larger = &smaller == &a ? b : a;
  const Transform larger_from_smaller = larger.T_base_face.inverse() * smaller.T_base_face;
  if (std::abs(larger_from_smaller.translation().z()) > options_.stack_threshold_m) return 0.0;
  // A 7 x 7 grid over the smaller rectangle, at the centres of its cells.
  constexpr int kSteps = 7;
  int inside = 0;
  for (int i = 0; i < kSteps; ++i) {
    for (int j = 0; j < kSteps; ++j) {
      const Eigen::Vector3d p =
          larger_from_smaller * Eigen::Vector3d(smaller.length_m * ((i + 0.5) / kSteps - 0.5),
                                                smaller.width_m * ((j + 0.5) / kSteps - 0.5), 0.0);
      if (std::abs(p.x()) <= larger.length_m / 2.0 && std::abs(p.y()) <= larger.width_m / 2.0 &&
          std::abs(p.z()) <= options_.stack_threshold_m) {
        ++inside;
      }
    }
  }
  return static_cast<double>(inside) / (kSteps * kSteps);
}

RankingSummary PickRanker::rank(const std::vector<Face>& faces) const {
  RankingSummary summary;
  const double cos_tilt = std::cos(options_.max_tilt_deg * kDegToRad);
  const double min_side = options_.cup_diameter_m + 2.0 * options_.cup_margin_m;
  const double cup_reach = options_.cup_diameter_m / 2.0 + options_.wall_clearance_m;
  std::optional<Transform> bin_from_base;
  if (bin_) bin_from_base = bin_->T_base_bin.inverse();

  struct Ranked {
    BoxCandidate candidate;
    double height;
    bool leaning;
    std::size_t face;  ///< index into `faces`
  };
  const double cos_level = std::cos(options_.level_first_deg * kDegToRad);
  std::vector<Ranked> ranked;
  std::vector<Ranked> last_resort;
  for (std::size_t k = 0; k < faces.size(); ++k) {
    const Face& face = faces[k];
    const Eigen::Vector3d centre = face.T_base_face.translation();
    const Eigen::Vector3d normal = face.T_base_face.linear().col(2);
    std::optional<Eigen::Vector3d> in_bin;
    if (bin_from_base) in_bin = *bin_from_base * centre;
    const auto reject = [&](const char* why) {
      ++summary.rejected[why];
      summary.verdicts.back() = why;
    };
    summary.verdicts.emplace_back("offered");
    if (static_cast<int>(face.support.size()) < options_.min_box_points) {
      reject("noise");
      continue;
    }
    if (in_bin && in_bin->z() < options_.min_box_height_m) {
      reject("floor");
      continue;
    }
    // Not a box seen, so an emptied bin answers EMPTY.
    if (on_bin_wall(face)) {
      reject("bin_wall");
      continue;
    }
    if (face.length_m > options_.max_face_size_m) {
      reject("too_large");
      continue;
    }
    if (face.width_m < min_side) {
      reject("too_small");
      continue;
    }
    if (normal.z() < cos_tilt) {
      reject("tilted");
      continue;
    }
    if (face.fold_deg > options_.max_fold_deg) {
      reject("folded");
      continue;
    }
    if (in_bin && bin_ && !bin_->over_floor(*in_bin, -cup_reach)) {
      reject("near_wall");
      continue;
    }
    if (in_bin && bin_) {
      // Every corner of the face inside the bin's opening (the wall tops are not boxes).
      const Transform face_in_bin = *bin_from_base * face.T_base_face;
      bool inside = true;
      for (const double sx : {-1.0, 1.0}) {
        for (const double sy : {-1.0, 1.0}) {
          const Eigen::Vector3d corner =
              face_in_bin * Eigen::Vector3d(sx * face.length_m / 2.0, sy * face.width_m / 2.0, 0.0);
          if (!bin_->over_floor(corner, options_.outside_tolerance_m)) inside = false;
        }
      }
      if (!inside) {
        reject("outside_bin");
        continue;
      }
    }
    // Without depth under the cup a face is a ring or an L, unless its outline came from the image
    // and nothing deeper shows through it: then the depth was lost (glossy film saturates the ToF).
    const bool depth_lost =
        face.rgb_outline && face.sunken_share.has_value() && *face.sunken_share <= options_.max_sunken_share;
    if (!depth_lost && !cup_lands_on_surface(face)) {
      reject("hollow");
      continue;
    }
    bool free = face.raised_share <= options_.max_raised_share;
    for (std::size_t j = 0; j < faces.size() && free; ++j) {
      if (j != k && (covers(faces[j], face) || leans_on(faces[j], face))) free = false;
    }
    if (!free) {
      reject("covered");
      if (!options_.include_covered) continue;
    }
    // What it stands on: the highest lower face under its centre, else the bin floor.
    double below = in_bin ? centre.z() - in_bin->z() : std::nan("");
    for (std::size_t j = 0; j < faces.size(); ++j) {
      if (j == k) continue;
      const Eigen::Vector3d q = faces[j].T_base_face.inverse() * centre;
      if (q.z() > options_.stack_threshold_m && std::abs(q.x()) < faces[j].length_m / 2.0 &&
          std::abs(q.y()) < faces[j].width_m / 2.0) {
        const double z = faces[j].T_base_face.translation().z();
        if (std::isnan(below) || z > below) below = z;
      }
    }
    const bool continues_under =
        (face.higher_border > options_.continued_border && face.continued_side_m > options_.max_continued_m) ||
        face.continued_side_m > options_.continued_alone_m;
    const bool hidden = face.higher_border > options_.max_higher_border ||
                        face.hidden_share > options_.max_hidden_share || continues_under;
    if (face.higher_border > options_.max_higher_border) {
      reject("bordered_by_higher");
    } else if (face.hidden_share > options_.max_hidden_share) {
      reject("partly_hidden");
    } else if (continues_under) {
      reject("continues_under");
    }
    BoxCandidate candidate;
    candidate.T_base_face = face.T_base_face;
    candidate.face_length_m = face.length_m;
    candidate.face_width_m = face.width_m;
    candidate.height_m = std::isnan(below) ? 0.0 : std::max(0.0, centre.z() - below);
    candidate.confidence = face.confidence;
    candidate.free = free;
    candidate.layer = 0;
    candidate.mask_rgb_polygon = face.mask_rgb_polygon;
    const bool leaning = options_.level_first_deg > 0.0 && normal.z() < cos_level;
    (hidden ? last_resort : ranked).push_back({std::move(candidate), centre.z(), leaning, k});
  }
  // Boxes of one height do not overlap: of two offered faces that do, one is wrong, and which is not known.
  std::vector<bool> overlapping(ranked.size(), false);
  for (std::size_t i = 0; i < ranked.size(); ++i) {
    for (std::size_t j = i + 1; j < ranked.size(); ++j) {
      if (overlap(faces[ranked[i].face], faces[ranked[j].face]) > options_.max_overlap) {
        overlapping[i] = overlapping[j] = true;
      }
    }
  }
  for (std::size_t i = ranked.size(); i-- > 0;) {
    if (!overlapping[i]) continue;
    ++summary.rejected["overlapping"];
    summary.verdicts[ranked[i].face] = "overlapping";
    last_resort.push_back(std::move(ranked[i]));
    ranked.erase(ranked.begin() + static_cast<std::ptrdiff_t>(i));
  }
  // A face against higher surfaces may be the visible part of a box under another one; it is
  // offered only when nothing else is, so that the bin is still emptied when it is not.
  if (ranked.empty()) ranked = std::move(last_resort);
  const double tolerance = std::max(options_.height_tolerance_m, 1e-6);
  std::stable_sort(ranked.begin(), ranked.end(), [&](const Ranked& a, const Ranked& b) {
    if (a.candidate.free != b.candidate.free) return a.candidate.free;
    if (a.leaning != b.leaning) return !a.leaning;
    const double level_a = std::floor(a.height / tolerance);
    const double level_b = std::floor(b.height / tolerance);
    if (level_a != level_b) return level_a > level_b;
    return a.candidate.confidence > b.candidate.confidence;
  });
  for (auto& r : ranked) summary.candidates.push_back(std::move(r.candidate));
  return summary;
}

}  // namespace binpick::vision
