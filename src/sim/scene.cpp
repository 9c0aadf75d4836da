#include "scene.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "binpick/sim/barcode.hpp"

namespace binpick::sim {

std::uint64_t Random::next() {
  // splitmix64
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double Random::uniform(double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0));
}

int Random::integer(int lo, int hi) { return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1)); }

std::string random_barcode(Random& random, Symbology symbology) {
  if (symbology == Symbology::ean13) {
    std::string digits;
    for (int i = 0; i < 12; ++i) digits += static_cast<char>('0' + random.integer(0, 9));
    return digits + ean13_check_digit(digits);
  }
  static const char* kPrefixes[] = {"BP", "SKU", "PK", "AX"};
  std::string text = kPrefixes[random.integer(0, 3)];
  for (int i = 0; i < 5; ++i) text += static_cast<char>('0' + random.integer(0, 9));
  return text;
}

namespace {

using physics::BinWalls;
using physics::Rest;

constexpr double kMm = 0.001;
constexpr double kTopLimit = 0.5;  // boxes may stick out of the bin, but not into the cameras

class SceneBuilder {
 public:
  SceneBuilder(const SceneOptions& options, const BinWalls& walls)
      : options_(options), walls_(walls), random_(static_cast<std::uint64_t>(options.seed) * 7919 + 17) {}

  std::vector<Box> build() {
    if (options_.charuco) add_charuco();
    const std::string& arrangement = options_.arrangement;
    if (arrangement == "single") {
      single();
    } else if (arrangement == "adjacent") {
      adjacent();
    } else if (arrangement == "stacked") {
      stacked();
    } else if (arrangement == "tilted") {
      tilted();
    } else if (arrangement == "cluttered") {
      cluttered();
    } else if (arrangement == "plate") {
      plate();
    } else {
      throw std::invalid_argument("sim.scene.arrangement: unknown arrangement '" + arrangement + "'");
    }
    return boxes_;  // the World that asked for them works out their supports
  }

 private:
  Eigen::Vector3d random_size(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    const double l = std::round(random_.uniform(lo.x(), hi.x()));
    const double w = std::round(random_.uniform(lo.y(), std::max(lo.y(), std::min(hi.y(), l))));
    const double h = std::round(random_.uniform(lo.z(), hi.z()));
    return Eigen::Vector3d(l, w, h) / 1000.0;  // divided, so that 71 mm is written 0.071
  }
  Eigen::Vector3d min_size() const { return {options_.min_box_mm[0], options_.min_box_mm[1], options_.min_box_mm[2]}; }
  Eigen::Vector3d max_size() const { return {options_.max_box_mm[0], options_.max_box_mm[1], options_.max_box_mm[2]}; }

  Box make_box(const Eigen::Vector3d& size) {
    Box box;
    box.id = next_id_++;
    box.size = size;
    box.appearance_seed = static_cast<std::uint32_t>(random_.next());
    static const Surface kSurfaces[] = {Surface::none, Surface::minimal, Surface::high, Surface::glossy};
    box.surface =
        options_.surface == "mixed" ? kSurfaces[random_.integer(0, 3)] : surface_from_string(options_.surface);
    box.symbology = random_.chance(0.5) ? Symbology::ean13 : Symbology::code128;
    if (options_.barcodes) box.barcode = random_barcode(random_, box.symbology);
    return box;
  }

  int layer_of(int id) const {
    for (const Box& b : boxes_) {
      if (b.id != id) continue;
      int layer = 0;
      for (int support : b.rests_on) layer = std::max(layer, layer_of(support) + 1);
      return layer;
    }
    return 0;
  }

  /// Lowers an upright box at xy, turned by yaw; keeps it when it rests stably inside the bin.
  bool drop(Box box, double yaw, const Eigen::Vector2d& xy, int max_layer, bool floor_only = false) {
    const Rest rest = physics::rest_upright(boxes_, box.size, yaw, xy, box.id, 1e9);
    if (!rest.stable || rest.on_tilted) return false;
    if (floor_only && rest.bottom_z > 0.0) return false;
    box.T_bin_box = physics::upright_pose(yaw, xy, rest.bottom_z + box.size.z() / 2.0);
    box.rests_on = rest.supports;
    if (physics::top_z(box) > kTopLimit || !physics::inside_bin(box, walls_) || physics::collides(box, boxes_))
      return false;
    int layer = 0;
    for (int support : rest.supports) layer = std::max(layer, layer_of(support) + 1);
    if (layer > max_layer) return false;
    boxes_.push_back(box);
    return true;
  }

  Eigen::Vector2d random_xy(const Eigen::Vector3d& size) {
    const double reach = std::hypot(size.x(), size.y()) / 2.0;
    const double hx = std::max(0.0, walls_.half_length - std::min(reach, size.x() / 2.0));
    const double hy = std::max(0.0, walls_.half_width - std::min(reach, size.y() / 2.0));
    return {random_.uniform(-hx, hx), random_.uniform(-hy, hy)};
  }

  bool drop_anywhere(const Box& box, int max_layer, int attempts, bool floor_only = false) {
    for (int attempt = 0; attempt < attempts; ++attempt) {
      if (drop(box, random_.uniform(-kPi, kPi), random_xy(box.size), max_layer, floor_only)) return true;
    }
    return false;
  }

  void single() {
    for (int attempt = 0; attempt < 50; ++attempt) {
      if (drop_anywhere(make_box(random_size(min_size(), max_size())), 0, 50, true)) return;
      --next_id_;
    }
    throw std::invalid_argument("sim.scene: no single box fits the bin");
  }

  void adjacent() {
    const int n = std::max(1, options_.boxes);
    const int cols = static_cast<int>(std::ceil(std::sqrt(n * 1.5)));
    const int rows = (n + cols - 1) / cols;
    const double max_gap = 0.003;
    // The same carton n times: shrink the draw until the grid fits.
    Eigen::Vector3d hi = max_size();
    for (int attempt = 0; attempt < 200; ++attempt) {
      const Eigen::Vector3d size = random_size(min_size(), hi);
      const double group_yaw = random_.uniform(-0.05, 0.05);
      const double length = cols * size.x() + (cols - 1) * max_gap;
      const double width = rows * size.y() + (rows - 1) * max_gap;
      if (length > 2.0 * walls_.half_length - 0.02 || width > 2.0 * walls_.half_width - 0.02) {
        hi = (hi * 0.95).cwiseMax(min_size());
        continue;
      }
      const Eigen::Vector2d origin(
          random_.uniform(-(walls_.half_length - length / 2.0 - 0.01), walls_.half_length - length / 2.0 - 0.01),
          random_.uniform(-(walls_.half_width - width / 2.0 - 0.01), walls_.half_width - width / 2.0 - 0.01));
      const std::vector<Box> before = boxes_;
      const int first_id = next_id_;
      const Box prototype = make_box(size);
      bool placed_all = true;
      double y = -width / 2.0;
      for (int r = 0, placed = 0; r < rows && placed_all; ++r) {
        double x = -length / 2.0;
        for (int c = 0; c < cols && placed < n; ++c, ++placed) {
          Box box = prototype;
          box.id = next_id_++;
          box.appearance_seed = static_cast<std::uint32_t>(random_.next());
          if (options_.barcodes) box.barcode = random_barcode(random_, box.symbology);
          const Eigen::Vector2d local(x + size.x() / 2.0, y + size.y() / 2.0);
          const Eigen::Vector2d xy = origin + Eigen::Rotation2Dd(group_yaw) * local;
          if (!drop(box, group_yaw, xy, 0, true)) {
            placed_all = false;
            break;
          }
          x += size.x() + random_.uniform(0.0, max_gap);
        }
        y += size.y() + random_.uniform(0.0, max_gap);
      }
      if (placed_all) return;
      boxes_ = before;
      next_id_ = first_id;
    }
    throw std::invalid_argument("sim.scene: cannot fit " + std::to_string(n) + " adjacent boxes");
  }

  void stacked() {
    const int n = std::max(2, options_.boxes);
    const int parents = (n + 1) / 2;
    const Eigen::Vector3d big_lo = min_size().cwiseMax(Eigen::Vector3d(160.0, 120.0, 40.0));
    for (int i = 0; i < parents; ++i) {
      bool placed = false;
      Eigen::Vector3d hi = max_size();
      for (int attempt = 0; attempt < 40 && !placed; ++attempt) {
        placed = drop_anywhere(make_box(random_size(big_lo, hi)), 0, 40, true);
        if (!placed) {
          --next_id_;
          hi = (hi * 0.95).cwiseMax(big_lo);
        }
      }
      if (!placed) break;
    }
    std::vector<Box> parent_boxes = boxes_;
    int children = n - static_cast<int>(parent_boxes.size());
    for (int i = 0; i < children; ++i) {
      const Box& parent = parent_boxes[static_cast<std::size_t>(i) % parent_boxes.size()];
      if (parent.kind != BoxKind::box) continue;
      bool placed = false;
      for (int attempt = 0; attempt < 60 && !placed; ++attempt) {
        // A child clearly smaller than its parent, wholly on its top.
        const Eigen::Vector3d hi(std::max(min_size().x(), parent.size.x() * 1000.0 * 0.7),
                                 std::max(min_size().y(), parent.size.y() * 1000.0 * 0.7), max_size().z() * 0.6);
        Box child = make_box(random_size(min_size(), hi.cwiseMax(min_size())));
        const double yaw = physics::yaw_of(parent) + random_.uniform(-0.3, 0.3);
        const Eigen::Vector2d slack((parent.size.x() - child.size.x()) / 2.0, (parent.size.y() - child.size.y()) / 2.0);
        const Eigen::Vector2d local(random_.uniform(-slack.x(), slack.x()) * 0.6,
                                    random_.uniform(-slack.y(), slack.y()) * 0.6);
        const Eigen::Vector2d xy(parent.T_bin_box.translation().x(), parent.T_bin_box.translation().y());
        const Eigen::Vector2d at = xy + Eigen::Rotation2Dd(physics::yaw_of(parent)) * local;
        const std::size_t before = boxes_.size();
        placed = drop(child, yaw, at, 1) && boxes_.back().rests_on == std::vector<int>{parent.id};
        if (!placed) {
          boxes_.resize(before);
          --next_id_;
        }
      }
    }
  }

  // A flat box ramped from the floor onto a lower neighbour's top edge.
  bool ramp() {
    const std::vector<Box> before = boxes_;
    const int first_id = next_id_;
    const double height = std::round(random_.uniform(std::max(40.0, min_size().z()), 150.0)) / 1000.0;
    Box neighbour = make_box(
        random_size(Eigen::Vector3d(100.0, 100.0, height * 1000.0), Eigen::Vector3d(250.0, 200.0, height * 1000.0)));
    if (!drop_anywhere(neighbour, 0, 30, true)) {
      next_id_ = first_id;
      return false;
    }
    neighbour = boxes_.back();
    const double alpha = deg_to_rad(random_.uniform(10.0, 45.0));
    const double d_edge = height / std::sin(alpha);
    const double l_lo = d_edge + 0.015;
    const double l_hi = std::min(max_size().x() * kMm, 2.0 * d_edge);
    if (l_lo > l_hi) {
      boxes_ = before;
      next_id_ = first_id;
      return false;
    }
    Box lean = make_box(Eigen::Vector3d(std::round(random_.uniform(l_lo, l_hi) * 1000.0),
                                        std::round(random_.uniform(min_size().y(), std::min(max_size().y(), 250.0))),
                                        std::round(random_.uniform(min_size().z(), 80.0))) /
                        1000.0);
    // Which of the neighbour's four top edges, in its own frame.
    const int side = random_.integer(0, 3);
    const double neighbour_yaw = physics::yaw_of(neighbour);
    const double heading = neighbour_yaw + side * kPi / 2.0;  // the lean rises along this direction
    const double edge_offset = (side % 2 == 0 ? neighbour.size.x() : neighbour.size.y()) / 2.0;
    const double edge_length = (side % 2 == 0 ? neighbour.size.y() : neighbour.size.x());
    const double lateral = random_.uniform(-1.0, 1.0) * std::max(0.0, (edge_length - 0.04) / 2.0);
    // Local frame: x along the heading, origin at the neighbour's centre on the floor.
    const Eigen::Vector2d p_local(-edge_offset - height / std::tan(alpha), lateral);
    const Eigen::Vector2d along(std::cos(alpha), std::sin(alpha));
    const Eigen::Vector2d up(-std::sin(alpha), std::cos(alpha));
    const Eigen::Vector2d centre_xz =
        Eigen::Vector2d(p_local.x(), 0.0) + along * (lean.size.x() / 2.0) + up * (lean.size.z() / 2.0);
    const Eigen::Matrix3d frame = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d origin(neighbour.T_bin_box.translation().x(), neighbour.T_bin_box.translation().y(), 0.0);
    lean.T_bin_box.linear() = frame * Eigen::AngleAxisd(-alpha, Eigen::Vector3d::UnitY()).toRotationMatrix();
    lean.T_bin_box.translation() = origin + frame * Eigen::Vector3d(centre_xz.x(), lateral, centre_xz.y());
    lean.leaning = true;
    lean.rests_on = {neighbour.id};
    const Eigen::Vector3d contact = origin + frame * Eigen::Vector3d(-edge_offset, lateral, height);
    const Eigen::Vector3d push = frame * Eigen::Vector3d(-std::sin(alpha), 0.0, std::cos(alpha));
    const double needed = physics::lean_friction_needed(lean, contact, push);
    // The centre of mass must lie between the floor edge and the neighbour's edge.
    const double com_arm = lean.size.x() / 2.0 * std::cos(alpha) - lean.size.z() / 2.0 * std::sin(alpha);
    const bool between = com_arm > 0.0 && com_arm < d_edge * std::cos(alpha);
    if (!between || needed > options_.friction || !physics::inside_bin(lean, walls_) ||
        physics::collides(lean, boxes_) || physics::top_z(lean) > kTopLimit) {
      boxes_ = before;
      next_id_ = first_id;
      return false;
    }
    boxes_.push_back(lean);
    return true;
  }

  // A box standing on end, its top leaning against a bin wall.
  bool wall_lean() {
    const int first_id = next_id_;
    const double beta = deg_to_rad(random_.uniform(10.0, 45.0));
    Eigen::Vector3d dims = random_size(min_size(), max_size());
    std::sort(dims.data(), dims.data() + 3);  // thickness, width, tall
    const double thickness = dims.x();
    const double tall = dims.z();
    if (thickness / tall >= std::tan(beta) * 0.9 || tall * std::cos(beta) > walls_.height - 0.01) {
      return false;
    }
    Box lean = make_box(Eigen::Vector3d(thickness, dims.y(), tall));
    const int wall = random_.integer(0, 3);
    const double heading = wall * kPi / 2.0;  // toward +x, +y, -x, -y walls
    const double wall_distance = wall % 2 == 0 ? walls_.half_length : walls_.half_width;
    const double along_wall = (wall % 2 == 0 ? walls_.half_width : walls_.half_length) - dims.y() / 2.0 - 0.005;
    if (along_wall <= 0.0) {
      next_id_ = first_id;
      return false;
    }
    const Eigen::Matrix3d frame = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    lean.T_bin_box.linear() = frame * Eigen::AngleAxisd(beta, Eigen::Vector3d::UnitY()).toRotationMatrix();
    lean.T_bin_box.translation().setZero();
    // Shift so the lowest edge touches the floor and the top edge the wall.
    double max_forward = -1e9;
    double min_z = 1e9;
    Eigen::Vector3d contact = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& c : physics::corners(lean)) {
      const double forward = (frame.transpose() * c).x();
      if (forward > max_forward + 1e-9) {
        max_forward = forward;
        contact = c;
      }
      min_z = std::min(min_z, c.z());
    }
    const double lateral = random_.uniform(-along_wall, along_wall);
    const Eigen::Vector3d shift =
        frame * Eigen::Vector3d(wall_distance - max_forward - 0.0002, lateral, 0.0) + Eigen::Vector3d(0.0, 0.0, -min_z);
    lean.T_bin_box.translation() = shift;
    contact += shift;
    lean.leaning = true;
    const double needed = physics::lean_friction_needed(lean, contact, frame * Eigen::Vector3d(-1.0, 0.0, 0.0));
    if (needed > options_.friction || contact.z() > walls_.height || physics::collides(lean, boxes_)) {
      next_id_ = first_id;
      return false;
    }
    boxes_.push_back(lean);
    return true;
  }

  void tilted() {
    const int n = std::max(1, options_.boxes);
    int leaning = 0;
    for (int attempt = 0; attempt < 400 && static_cast<int>(boxes_.size()) < n && leaning < (n + 1) / 2; ++attempt) {
      const bool want_wall = random_.chance(0.4) || static_cast<int>(boxes_.size()) + 2 > n;
      if (want_wall ? wall_lean() : ramp()) ++leaning;
    }
    if (leaning == 0) throw std::invalid_argument("sim.scene: no leaning box found a stable place");
    for (int attempt = 0; attempt < 100 && static_cast<int>(boxes_.size()) < n; ++attempt) {
      if (!drop_anywhere(make_box(random_size(min_size(), max_size() * 0.6)), 0, 20, true)) --next_id_;
    }
  }

  void cluttered() {
    const int n = std::max(1, options_.boxes);
    // Smaller cartons than the extremes, so that a full bin builds layers.
    const Eigen::Vector3d hi = min_size().cwiseMax(Eigen::Vector3d(260.0, 200.0, 120.0).cwiseMin(max_size()));
    for (int attempt = 0; attempt < 60 * n && static_cast<int>(boxes_.size()) < n; ++attempt) {
      if (!drop_anywhere(make_box(random_size(min_size(), hi)), options_.max_layers - 1, 1)) --next_id_;
    }
  }

  void plate() {
    const int orientation = options_.plate_orientation >= 0 ? options_.plate_orientation : random_.integer(0, 8);
    const double tilt = deg_to_rad(options_.plate_tilt_deg);
    const double roll = (orientation % 3 - 1) * tilt;
    const double pitch = (orientation / 3 - 1) * tilt;
    Box plate;
    plate.id = next_id_++;
    plate.kind = BoxKind::plate;
    plate.size = Eigen::Vector3d(0.300, 0.200, 0.010);
    plate.surface = Surface::none;
    plate.appearance_seed = static_cast<std::uint32_t>(random_.next());
    plate.T_bin_box.linear() = rotation_from_euler_zyx({0.0, pitch, roll});
    plate.T_bin_box.translation() = Eigen::Vector3d(0.0, 0.0, 0.150);
    // The post ends where the plate's underside is lowest over its top, so they touch without overlapping.
    const Eigen::Vector3d normal = plate.T_bin_box.linear().col(2);
    const Eigen::Vector3d underside = plate.T_bin_box.translation() - normal * plate.size.z() / 2.0;
    const double post = 0.030;
    double post_top = 1e9;
    for (double sx : {-1.0, 1.0})
      for (double sy : {-1.0, 1.0}) {
        const double x = sx * post / 2.0 - underside.x();
        const double y = sy * post / 2.0 - underside.y();
        post_top = std::min(post_top, underside.z() - (normal.x() * x + normal.y() * y) / normal.z());
      }
    Box fixture;
    fixture.id = next_id_++;
    fixture.kind = BoxKind::fixture;
    fixture.size = Eigen::Vector3d(post, post, post_top - 0.0002);
    fixture.T_bin_box = physics::upright_pose(0.0, Eigen::Vector2d::Zero(), fixture.size.z() / 2.0);
    boxes_.push_back(fixture);
    boxes_.push_back(plate);
  }

  void add_charuco() {
    Box board;
    board.id = next_id_++;
    board.kind = BoxKind::charuco;
    board.size = Eigen::Vector3d(options_.charuco_squares_x * options_.charuco_square_mm + 20.0,
                                 options_.charuco_squares_y * options_.charuco_square_mm + 20.0, 3.0) *
                 kMm;
    board.appearance_seed = 0;
    if (!drop(board, random_.uniform(-0.15, 0.15), Eigen::Vector2d(random_.uniform(-0.03, 0.03), 0.0), 0, true)) {
      throw std::invalid_argument("sim.scene.charuco: the board does not fit on the bin floor");
    }
  }

  const SceneOptions& options_;
  BinWalls walls_;
  Random random_;
  std::vector<Box> boxes_;
  int next_id_ = 1;
};

}  // namespace

std::vector<Box> generate_scene(const SceneOptions& options, const physics::BinWalls& walls) {
  return SceneBuilder(options, walls).build();
}

}  // namespace binpick::sim
