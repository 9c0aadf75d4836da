#include "binpick/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "appearance.hpp"
#include "physics.hpp"
#include "renderer.hpp"
#include "scene.hpp"

#include "binpick/core/depth_average.hpp"

namespace binpick::sim {

const char* to_string(Surface surface) {
  switch (surface) {
    case Surface::none:
      return "none";
    case Surface::minimal:
      return "minimal";
    case Surface::high:
      return "high";
    case Surface::glossy:
      return "glossy";
  }
  return "none";
}

Surface surface_from_string(const std::string& name) {
  for (Surface s : {Surface::none, Surface::minimal, Surface::high, Surface::glossy}) {
    if (name == to_string(s)) return s;
  }
  throw std::invalid_argument("unknown surface '" + name + "' (none, minimal, high, glossy)");
}

const char* to_string(PickOutcome outcome) {
  switch (outcome) {
    case PickOutcome::success:
      return "success";
    case PickOutcome::no_box:
      return "no_box";
    case PickOutcome::tilted:
      return "tilted";
    case PickOutcome::too_high:
      return "too_high";
    case PickOutcome::too_low:
      return "too_low";
    case PickOutcome::off_face:
      return "off_face";
    case PickOutcome::not_free:
      return "not_free";
    case PickOutcome::hidden:
      return "hidden";
  }
  return "no_box";
}

namespace {

physics::BinWalls walls_of(const BinGeometry& bin) { return {bin.size.x() / 2.0, bin.size.y() / 2.0, bin.size.z()}; }

bool is_item(const Box& box) { return box.kind == BoxKind::box || box.kind == BoxKind::plate; }

// A camera above the bin looking straight down: x along bin x, y along -bin y, z down.
Transform looking_down(const Eigen::Vector3d& position) {
  Transform pose = Transform::Identity();
  pose.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  pose.translation() = position;
  return pose;
}

Eigen::Vector3d random_unit(Random& random) {
  for (;;) {
    const Eigen::Vector3d v(random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1));
    if (v.norm() > 0.1 && v.norm() <= 1.0) return v.normalized();
  }
}

recording::TruthBox truth_box(const Box& box, const Transform& T_base_bin) {
  recording::TruthBox t;
  t.id = box.id;
  t.size = box.size;
  t.T_base_box = T_base_bin * box.T_bin_box;
  t.barcode = box.barcode;
  t.surface = to_string(box.surface);
  t.rests_on = box.rests_on;
  return t;
}

}  // namespace

namespace {

// What the per-field ranges cannot say.
void check_consistency(const SimOptions& options) {
  const SceneOptions& s = options.scene;
  for (std::size_t i = 0; i < 3; ++i) {
    if (s.min_box_mm[i] <= 0.0 || s.min_box_mm[i] > s.max_box_mm[i]) {
      throw schema::ConfigError({}, 0, "sim.scene.min_box_mm", "each size must be positive and at most max_box_mm's");
    }
  }
  if (s.charuco_marker_mm >= s.charuco_square_mm) {
    throw schema::ConfigError({}, 0, "sim.scene.charuco_marker_mm", "must be smaller than charuco_square_mm");
  }
  for (std::size_t i = 0; i < 3; ++i) {
    if (options.rig.bin_size_m[i] <= 0.0) throw schema::ConfigError({}, 0, "sim.rig.bin_size_m", "must be positive");
  }
  if (options.rig.camera_height_m <= options.rig.bin_size_m[2] + 0.1) {
    throw schema::ConfigError({}, 0, "sim.rig.camera_height_m", "must clear the bin's rim by more than 0.1 m");
  }
}

}  // namespace

World::World(const SimOptions& options) : options_(options) {
  schema::validate(options_, "sim");
  check_consistency(options_);
  build_calibration();
  boxes_ = generate_scene(options_.scene, walls_of(bin_));
  update_supports();
}

World::World(const SimOptions& options, std::vector<Box> boxes) : options_(options), boxes_(std::move(boxes)) {
  schema::validate(options_, "sim");
  check_consistency(options_);
  build_calibration();
  update_supports();
}

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

void World::update_supports() {
  physics::update_supports(boxes_);
  // A barcode is only true if it is printed somewhere.
  for (Box& box : boxes_) {
    if (!box.barcode.empty() && barcode_faces(box, options_.scene).empty()) box.barcode.clear();
  }
}

void World::build_calibration() {
  const RigOptions& rig = options_.rig;
  bin_.T_base_bin = Transform::Identity();
  bin_.T_base_bin.linear() =
      Eigen::AngleAxisd(deg_to_rad(rig.bin_yaw_deg), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  bin_.T_base_bin.translation() =
      Eigen::Vector3d(rig.bin_floor_in_base_m[0], rig.bin_floor_in_base_m[1], rig.bin_floor_in_base_m[2]);
  bin_.size = Eigen::Vector3d(rig.bin_size_m[0], rig.bin_size_m[1], rig.bin_size_m[2]);

  CellCalibration& c = true_calibration_;
  c.rgb = pinhole(rig.rgb_width, rig.rgb_height, rig.rgb_hfov_deg, 0.0, rig.rgb_dist);
  c.depth = pinhole(rig.tof_width, rig.tof_height, rig.tof_hfov_deg, rig.tof_vfov_deg, rig.tof_dist);
  c.depth_unit_m = 0.001;
  const Transform T_bin_rgb = looking_down({rig.rgb_offset_m[0], rig.rgb_offset_m[1], rig.camera_height_m});
  const Transform T_bin_tof = looking_down({rig.tof_offset_m[0], rig.tof_offset_m[1], rig.camera_height_m});
  c.T_base_depth = bin_.T_base_bin * T_bin_tof;
  c.T_rgb_depth = T_bin_rgb.inverse() * T_bin_tof;
  c.bin = bin_;

  reported_calibration_ = c;
  const CalibrationErrorOptions& e = options_.calibration_error;
  Random random(static_cast<std::uint64_t>(e.seed) * 104729 + 3);
  Transform hand_eye_error = Transform::Identity();
  hand_eye_error.linear() = Eigen::AngleAxisd(deg_to_rad(e.rotation_deg), random_unit(random)).toRotationMatrix();
  hand_eye_error.translation() = random_unit(random) * e.translation_mm * 0.001;
  reported_calibration_.T_base_depth = hand_eye_error * c.T_base_depth;
  reported_calibration_.T_rgb_depth.translation() += random_unit(random) * e.rgb_translation_mm * 0.001;
  const double focal = 1.0 + (random.chance(0.5) ? 1.0 : -1.0) * e.focal_percent * 0.01;
  for (CameraIntrinsics* camera : {&reported_calibration_.rgb, &reported_calibration_.depth}) {
    camera->fx *= focal;
    camera->fy *= focal;
  }
  renderer_.reset();
}

const Box* World::find(int id) const {
  for (const Box& box : boxes_) {
    if (box.id == id) return &box;
  }
  return nullptr;
}

int World::item_count() const { return static_cast<int>(std::count_if(boxes_.begin(), boxes_.end(), is_item)); }

SceneRenderer& World::renderer() const {
  if (!renderer_) renderer_ = std::make_unique<SceneRenderer>(options_, bin_, true_calibration_);
  return *renderer_;
}

FrameSet World::render(int frame_index, std::uint64_t stamp_ns, int depth_frames) const {
  FrameSet frames = renderer().render(boxes_, frame_index, stamp_ns);
  frames.name = std::to_string(frame_index);
  if (depth_frames > 1) {
    std::vector<DepthFrame> depths{frames.depth};
    for (int repeat = 1; repeat < depth_frames; ++repeat) {
      depths.push_back(renderer().measure_depth(boxes_, frame_index, repeat, frames.depth.stamp_ns));
    }
    frames.depth = average_depth_frames(depths);
  }
  return frames;
}

recording::FrameTruth World::truth() const {
  const std::map<int, double> visible = renderer().visible_top_fractions(boxes_);
  recording::FrameTruth truth;
  for (const Box& box : boxes_) {
    if (!is_item(box)) continue;
    recording::TruthBox t = truth_box(box, bin_.T_base_bin);
    // Scenery (the board, the plate's post) is not a box the truth speaks of.
    t.rests_on.erase(std::remove_if(t.rests_on.begin(), t.rests_on.end(),
                                    [&](int id) {
                                      const Box* support = find(id);
                                      return support == nullptr || !is_item(*support);
                                    }),
                     t.rests_on.end());
    const auto found = visible.find(box.id);
    t.visible_top_fraction = found == visible.end() ? 0.0 : std::round(found->second * 1000.0) / 1000.0;
    truth.boxes.push_back(t);
  }
  return truth;
}

PickDecision World::judge_pick(const PickPose& pose) const {
  const JudgeOptions& j = options_.judge;
  const Eigen::Vector3d cup = pose.position_mm * 0.001;
  const Eigen::Vector3d tool_z = rotation_from_quaternion_wxyz(pose.quaternion_wxyz).col(2);
  const double radius = j.cup_diameter_mm * 0.0005;
  const double compliance = j.compliance_mm * 0.001;

  // The box whose top face lies under the cup: the nearest face plane among
  // those whose outline (grown by the cup radius) contains the cup centre.
  const Box* target = nullptr;
  recording::TopFace face;
  Eigen::Vector3d local = Eigen::Vector3d::Zero();
  double best = std::numeric_limits<double>::infinity();
  for (const Box& box : boxes_) {
    if (!is_item(box)) continue;
    const recording::TopFace candidate = recording::top_face(truth_box(box, bin_.T_base_bin));
    const Eigen::Vector3d p = candidate.T_base_face.inverse() * cup;
    if (std::abs(p.x()) > candidate.length / 2.0 + radius || std::abs(p.y()) > candidate.width / 2.0 + radius) continue;
    if (p.z() < -box.size.minCoeff() || p.z() > 0.1) continue;
    // Prefer a face the centre is on over one it only overhangs.
    const bool on = std::abs(p.x()) <= candidate.length / 2.0 && std::abs(p.y()) <= candidate.width / 2.0;
    const double score = std::abs(p.z()) + (on ? 0.0 : 1.0);
    if (score < best) {
      best = score;
      target = &box;
      face = candidate;
      local = p;
    }
  }
  PickDecision decision;
  if (target == nullptr) {
    decision.outcome = PickOutcome::no_box;
    decision.reason = "no box top face under the suction cup";
    return decision;
  }
  decision.box_id = target->id;
  const Eigen::Vector3d inward = -face.T_base_face.linear().col(2);
  decision.tilt_deg = rad_to_deg(std::acos(std::clamp(tool_z.normalized().dot(inward), -1.0, 1.0)));
  decision.height_error_mm = local.z() * 1000.0;
  decision.edge_margin_mm =
      std::min(face.length / 2.0 - std::abs(local.x()), face.width / 2.0 - std::abs(local.y())) * 1000.0 -
      radius * 1000.0;
  const std::string box_name = "box " + std::to_string(target->id);
  if (decision.tilt_deg > j.max_tilt_deg) {
    decision.outcome = PickOutcome::tilted;
    decision.reason = box_name + ": tool tilted " + std::to_string(decision.tilt_deg) + " deg from the face normal";
  } else if (local.z() > compliance) {
    decision.outcome = PickOutcome::too_high;
    decision.reason = box_name + ": cup " + std::to_string(decision.height_error_mm) + " mm above the face, no seal";
  } else if (local.z() < -compliance) {
    decision.outcome = PickOutcome::too_low;
    decision.reason = box_name + ": cup pushed " + std::to_string(-decision.height_error_mm) +
                      " mm into the face, beyond the compliance";
  } else if (decision.edge_margin_mm < 0.0) {
    decision.outcome = PickOutcome::off_face;
    decision.reason =
        box_name + ": the cup overhangs the face edge by " + std::to_string(-decision.edge_margin_mm) + " mm";
  } else {
    for (const Box& other : boxes_) {
      if (other.id != target->id &&
          std::find(other.rests_on.begin(), other.rests_on.end(), target->id) != other.rests_on.end()) {
        decision.outcome = PickOutcome::not_free;
        decision.reason = box_name + ": box " + std::to_string(other.id) + " rests on it";
        return decision;
      }
    }
    decision.outcome = PickOutcome::success;
    decision.reason = box_name + " picked";
    if (j.min_visible_fraction > 0.0) {
      const auto visible = renderer().visible_top_fractions(boxes_);
      const auto found = visible.find(target->id);
      if (found == visible.end() || found->second < j.min_visible_fraction) {
        decision.outcome = PickOutcome::hidden;
        decision.reason = box_name + ": too little of its top face is reachable";
      }
    }
  }
  return decision;
}

PickDecision World::pick(const PickPose& pose, SettleReport* settled) {
  const PickDecision decision = judge_pick(pose);
  if (decision.success()) {
    const SettleReport report = remove_box(decision.box_id);
    if (settled) *settled = report;
  }
  return decision;
}

SettleReport World::remove_box(int id) {
  boxes_.erase(std::remove_if(boxes_.begin(), boxes_.end(), [id](const Box& b) { return b.id == id; }), boxes_.end());
  SettleReport report = physics::settle(boxes_, walls_of(bin_));
  update_supports();
  return report;
}

PickPose World::ideal_pick(int id) const {
  const Box* box = find(id);
  if (box == nullptr) throw std::invalid_argument("no box " + std::to_string(id) + " in the world");
  const recording::TopFace face = recording::top_face(truth_box(*box, bin_.T_base_bin));
  BoxCandidate candidate;
  candidate.T_base_face = face.T_base_face;
  candidate.face_length_m = face.length;
  candidate.face_width_m = face.width;
  candidate.height_m = face.T_base_face.translation().z() - bin_.T_base_bin.translation().z();
  candidate.confidence = 1.0;
  return make_pick_pose(candidate, 0.0, static_cast<std::uint32_t>(id));
}

cv::Mat World::render_barcode_view(int id, int frame_index) const {
  const Box* box = find(id);
  if (box == nullptr || box->barcode.empty()) return {};
  return renderer().render_barcode_view(*box, frame_index);
}

double World::max_interpenetration() const {
  double worst = 0.0;
  for (std::size_t i = 0; i < boxes_.size(); ++i) {
    for (std::size_t j = i + 1; j < boxes_.size(); ++j)
      worst = std::max(worst, physics::penetration(boxes_[i], boxes_[j]));
    // The walls and the floor.
    for (const Eigen::Vector3d& c : physics::corners(boxes_[i])) {
      worst = std::max({worst, -c.z(), std::abs(c.x()) - bin_.size.x() / 2.0, std::abs(c.y()) - bin_.size.y() / 2.0});
    }
  }
  return worst;
}

double World::max_floating() const {
  double worst = 0.0;
  for (const Box& box : boxes_) {
    if (box.leaning || box.kind == BoxKind::plate) continue;  // held by their prop, checked when placed
    const double bottom = physics::bottom_z(box);
    if (box.rests_on.empty()) {
      worst = std::max(worst, bottom);
      continue;
    }
    double support_top = 0.0;
    for (int id : box.rests_on) {
      const Box* support = find(id);
      if (support) support_top = std::max(support_top, physics::top_z(*support));
    }
    worst = std::max(worst, std::abs(bottom - support_top));
  }
  return worst;
}

}  // namespace binpick::sim
