#include "binpick/vision/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace binpick::vision {

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

/// Angle between two in-plane directions modulo `period_deg`.
double axis_angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& normal,
                      double period_deg) {
  const Eigen::Vector3d pa = (a - normal * normal.dot(a)).normalized();
  const Eigen::Vector3d pb = (b - normal * normal.dot(b)).normalized();
  const double angle = std::atan2(normal.dot(pa.cross(pb)), pa.dot(pb)) * kRadToDeg;
  double wrapped = std::fmod(std::abs(angle), period_deg);
  return std::min(wrapped, period_deg - wrapped);
}

void accumulate(ErrorStats& stats, const FaceMatch& m) {
  const double n = stats.count;
  stats.centre_mean_mm = (stats.centre_mean_mm * n + m.centre_error_mm) / (n + 1.0);
  stats.normal_mean_deg = (stats.normal_mean_deg * n + m.normal_error_deg) / (n + 1.0);
  stats.centre_max_mm = std::max(stats.centre_max_mm, m.centre_error_mm);
  stats.normal_max_deg = std::max(stats.normal_max_deg, m.normal_error_deg);
  ++stats.count;
  if (m.axis_defined) {
    const double k = stats.axis_count;
    stats.axis_mean_deg = (stats.axis_mean_deg * k + m.axis_error_deg) / (k + 1.0);
    stats.axis_max_deg = std::max(stats.axis_max_deg, m.axis_error_deg);
    ++stats.axis_count;
  }
}

}  // namespace

FrameEvaluation evaluate_frame(const std::vector<BoxCandidate>& detections, const recording::FrameTruth& truth,
                               const EvaluationOptions& options) {
  FrameEvaluation out;
  out.detections = static_cast<int>(detections.size());
  std::vector<recording::TopFace> faces;
  std::vector<bool> pickable;
  for (const auto& box : truth.boxes) {
    faces.push_back(recording::top_face(box));
    pickable.push_back(recording::is_pickable(box, truth));
    if (pickable.back()) {
      ++out.pickable;
      ++out.pickable_by_surface[box.surface];
    }
  }
  std::vector<bool> taken(faces.size(), false);
  for (std::size_t rank = 0; rank < detections.size(); ++rank) {
    const BoxCandidate& d = detections[rank];
    FaceMatch match;
    match.rank = static_cast<int>(rank);
    double best = options.match_distance_m;
    int best_index = -1;
    for (std::size_t k = 0; k < faces.size(); ++k) {
      const double distance = (faces[k].T_base_face.translation() - d.T_base_face.translation()).norm();
      if (distance < best) {
        best = distance;
        best_index = static_cast<int>(k);
      }
    }
    if (best_index >= 0) {
      const auto k = static_cast<std::size_t>(best_index);
      const recording::TopFace& face = faces[k];
      match.box_id = truth.boxes[k].id;
      match.surface = truth.boxes[k].surface;
      match.pickable = pickable[k];
      match.centre_error_mm = best * 1000.0;
      const Eigen::Vector3d n_true = face.T_base_face.linear().col(2);
      const Eigen::Vector3d n_found = d.T_base_face.linear().col(2);
      match.normal_error_deg = std::acos(std::clamp(n_true.dot(n_found), -1.0, 1.0)) * kRadToDeg;
      match.axis_defined = face.length > face.width * 1.05;
      match.axis_error_deg = axis_angle_deg(face.T_base_face.linear().col(0), d.T_base_face.linear().col(0), n_true,
                                            match.axis_defined ? 180.0 : 90.0);
      match.size_error = std::max(std::abs(d.face_length_m - face.length) / face.length,
                                  std::abs(d.face_width_m - face.width) / face.width);
      match.size_ok = match.size_error <= options.max_size_error;
      if (match.pickable && match.size_ok && !taken[k]) {
        taken[k] = true;
        ++out.true_positives;
      } else {
        ++out.false_positives;
        match.pickable = false;
      }
    } else {
      ++out.false_positives;
    }
    if (rank == 0) out.rank0_free = match.pickable;
    out.matches.push_back(match);
  }
  if (detections.empty()) out.rank0_free = out.pickable == 0;
  for (std::size_t k = 0; k < faces.size(); ++k) {
    if (pickable[k] && !taken[k]) out.missed.push_back(truth.boxes[k].id);
  }
  return out;
}

void EvaluationSummary::add(const FrameEvaluation& frame) {
  ++frames;
  pickable += frame.pickable;
  detections += frame.detections;
  true_positives += frame.true_positives;
  false_positives += frame.false_positives;
  if (!frame.rank0_free) ++rank0_failures;
  for (const auto& [surface, count] : frame.pickable_by_surface) pickable_by_surface[surface] += count;
  for (const FaceMatch& m : frame.matches) {
    if (!m.pickable) continue;
    accumulate(overall, m);
    accumulate(by_surface[m.surface], m);
  }
}

}  // namespace binpick::vision
