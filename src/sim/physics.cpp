#include "physics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace binpick::sim::physics {

namespace {

constexpr double kRestTolerance = 0.001;    // boxes whose tops are within 1 mm carry together
constexpr double kMinContactMm2 = 100.0;    // a contact patch smaller than 1 cm2 is an edge graze, not support
constexpr double kStabilityMarginMm = 3.0;  // the centre of mass must be this far inside the support polygon

double polygon_area(const std::vector<cv::Point2f>& polygon) {
  return polygon.size() < 3 ? 0.0 : std::abs(cv::contourArea(polygon));
}

std::vector<cv::Point2f> intersection(const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b) {
  std::vector<cv::Point2f> out;
  if (a.size() < 3 || b.size() < 3) return out;
  cv::intersectConvexConvex(a, b, out, true);
  return out;
}

std::vector<cv::Point2f> convex_outline(const Box& box) {
  std::vector<cv::Point2f> points;
  for (const Eigen::Vector3d& c : corners(box)) {
    points.emplace_back(static_cast<float>(c.x() * 1000.0), static_cast<float>(c.y() * 1000.0));
  }
  std::vector<cv::Point2f> hull;
  cv::convexHull(points, hull, false, true);
  return hull;
}

}  // namespace

std::array<Eigen::Vector3d, 8> corners(const Box& box) {
  std::array<Eigen::Vector3d, 8> out;
  const Eigen::Vector3d half = box.size / 2.0;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d local((i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(),
                                (i & 4) ? half.z() : -half.z());
    out[static_cast<std::size_t>(i)] = box.T_bin_box * local;
  }
  return out;
}

double penetration(const Box& a, const Box& b) {
  // Separating axis theorem for two oriented boxes: 3 + 3 face axes and 9 edge cross products.
  const Eigen::Matrix3d ra = a.T_bin_box.linear();
  const Eigen::Matrix3d rb = b.T_bin_box.linear();
  const Eigen::Vector3d ha = a.size / 2.0;
  const Eigen::Vector3d hb = b.size / 2.0;
  const Eigen::Vector3d t = b.T_bin_box.translation() - a.T_bin_box.translation();
  double least = std::numeric_limits<double>::infinity();
  auto test = [&](const Eigen::Vector3d& axis_in) {
    const double norm = axis_in.norm();
    if (norm < 1e-9) return;  // parallel edges: covered by the face axes
    const Eigen::Vector3d axis = axis_in / norm;
    double radius_a = 0.0;
    double radius_b = 0.0;
    for (int i = 0; i < 3; ++i) {
      radius_a += ha[i] * std::abs(ra.col(i).dot(axis));
      radius_b += hb[i] * std::abs(rb.col(i).dot(axis));
    }
    least = std::min(least, radius_a + radius_b - std::abs(t.dot(axis)));
  };
  for (int i = 0; i < 3; ++i) test(ra.col(i));
  for (int i = 0; i < 3; ++i) test(rb.col(i));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) test(ra.col(i).cross(rb.col(j)));
  return least;
}

bool is_upright(const Box& box) { return std::abs(box.T_bin_box.linear()(2, 2)) > 1.0 - 1e-9; }

double top_z(const Box& box) {
  double top = -std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& c : corners(box)) top = std::max(top, c.z());
  return top;
}

double bottom_z(const Box& box) {
  double bottom = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& c : corners(box)) bottom = std::min(bottom, c.z());
  return bottom;
}

std::vector<cv::Point2f> footprint_mm(const Box& box) { return convex_outline(box); }

bool inside_bin(const Box& box, const BinWalls& walls, double clearance) {
  for (const Eigen::Vector3d& c : corners(box)) {
    if (std::abs(c.x()) > walls.half_length - clearance || std::abs(c.y()) > walls.half_width - clearance) return false;
    if (c.z() < -kContactTolerance) return false;
  }
  return true;
}

double yaw_of(const Box& box) {
  const Eigen::Vector3d x = box.T_bin_box.linear().col(0);
  return std::atan2(x.y(), x.x());
}

Transform upright_pose(double yaw, const Eigen::Vector2d& xy, double centre_z) {
  Transform pose = Transform::Identity();
  pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(xy.x(), xy.y(), centre_z);
  return pose;
}

Rest rest_upright(const std::vector<Box>& others, const Eigen::Vector3d& size, double yaw, const Eigen::Vector2d& xy,
                  int ignore, double below_z) {
  Box probe;
  probe.size = size;
  probe.T_bin_box = upright_pose(yaw, xy, size.z() / 2.0);
  const std::vector<cv::Point2f> outline = footprint_mm(probe);

  struct Contact {
    const Box* box;
    double top;
    std::vector<cv::Point2f> patch;
  };
  std::vector<Contact> contacts;
  Rest rest;
  for (const Box& other : others) {
    if (other.id == ignore) continue;
    const double top = top_z(other);
    if (top > below_z + kRestTolerance) continue;
    std::vector<cv::Point2f> patch = intersection(outline, footprint_mm(other));
    if (polygon_area(patch) < 1.0) continue;
    rest.bottom_z = std::max(rest.bottom_z, top);
    contacts.push_back({&other, top, std::move(patch)});
  }
  if (rest.bottom_z <= kRestTolerance) {
    rest.bottom_z = 0.0;
    rest.stable = true;
    return rest;
  }
  std::vector<cv::Point2f> support_points;
  for (const Contact& contact : contacts) {
    if (contact.top < rest.bottom_z - kRestTolerance) continue;
    if (!is_upright(*contact.box)) rest.on_tilted = true;
    if (polygon_area(contact.patch) < kMinContactMm2) continue;
    rest.supports.push_back(contact.box->id);
    support_points.insert(support_points.end(), contact.patch.begin(), contact.patch.end());
  }
  const cv::Point2f centre(static_cast<float>(xy.x() * 1000.0), static_cast<float>(xy.y() * 1000.0));
  if (support_points.size() >= 3) {
    std::vector<cv::Point2f> hull;
    cv::convexHull(support_points, hull);
    const double inside = cv::pointPolygonTest(hull, centre, true);
    rest.stable = inside >= kStabilityMarginMm;
    const cv::Moments m = cv::moments(hull);
    if (m.m00 > 0.0) {
      const Eigen::Vector2d hull_centre(m.m10 / m.m00, m.m01 / m.m00);
      const Eigen::Vector2d away = Eigen::Vector2d(centre.x, centre.y) - hull_centre;
      if (away.norm() > 1e-6) rest.tip_direction = away.normalized();
    }
  }
  if (rest.tip_direction.isZero()) rest.tip_direction = Eigen::Vector2d(1.0, 0.0);
  return rest;
}

double lean_friction_needed(const Box& box, const Eigen::Vector3d& contact, const Eigen::Vector3d& contact_normal) {
  // The box pivots on its lowest edge (floor contact P) and is held at `contact`
  // by a frictionless push along `contact_normal` (the conservative case).
  // Moments about P in the vertical plane of the lean give the prop's force;
  // its horizontal share must be carried by floor friction.
  // The pivot is the middle of the floor edge (the two lowest corners), so that it lies on the lean plane.
  std::array<Eigen::Vector3d, 8> sorted = corners(box);
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.z() < b.z(); });
  const Eigen::Vector3d pivot = (sorted[0] + sorted[1]) / 2.0;
  const Eigen::Vector3d centre = box.T_bin_box.translation();
  Eigen::Vector2d horizontal(contact.x() - pivot.x(), contact.y() - pivot.y());
  if (horizontal.norm() < 1e-9) return std::numeric_limits<double>::infinity();
  horizontal.normalize();
  const double com_arm = Eigen::Vector2d(centre.x() - pivot.x(), centre.y() - pivot.y()).dot(horizontal);
  if (com_arm <= 0.0) return std::numeric_limits<double>::infinity();  // it falls back, away from the prop
  const Eigen::Vector2d r(Eigen::Vector2d(contact.x() - pivot.x(), contact.y() - pivot.y()).dot(horizontal),
                          contact.z() - pivot.z());
  const Eigen::Vector2d n(Eigen::Vector2d(contact_normal.x(), contact_normal.y()).dot(horizontal), contact_normal.z());
  // Moment of the prop's force F * n about P balances the weight W at com_arm: F * (r x n) = W * com_arm.
  const double lever = r.x() * n.y() - r.y() * n.x();
  if (lever <= 1e-9) return std::numeric_limits<double>::infinity();
  const double force = com_arm / lever;  // in units of the weight
  const double floor_normal = 1.0 - force * n.y();
  if (floor_normal <= 0.0) return std::numeric_limits<double>::infinity();
  return std::abs(force * n.x()) / floor_normal;
}

void update_supports(std::vector<Box>& boxes) {
  for (Box& box : boxes) {
    if (box.leaning || box.kind == BoxKind::plate) continue;
    const Rest rest =
        rest_upright(boxes, box.size, yaw_of(box), {box.T_bin_box.translation().x(), box.T_bin_box.translation().y()},
                     box.id, bottom_z(box));
    box.rests_on = std::abs(rest.bottom_z - bottom_z(box)) < kRestTolerance ? rest.supports : std::vector<int>{};
  }
}

bool collides(const Box& box, const std::vector<Box>& boxes) {
  for (const Box& other : boxes) {
    if (other.id != box.id && penetration(box, other) > kContactTolerance) return true;
  }
  return false;
}

namespace {

// Lowers an upright box at xy; nullopt when it would land on a leaning box,
// leave the bin or hit something.
std::optional<Rest> try_drop(const Box& box, const Eigen::Vector2d& xy, const std::vector<Box>& boxes,
                             const BinWalls& walls, double below_z, Box& placed) {
  const Rest rest = rest_upright(boxes, box.size, yaw_of(box), xy, box.id, below_z);
  if (rest.on_tilted) return std::nullopt;
  placed = box;
  placed.T_bin_box = upright_pose(yaw_of(box), xy, rest.bottom_z + box.size.z() / 2.0);
  placed.leaning = false;
  placed.rests_on = rest.supports;
  if (!inside_bin(placed, walls) || collides(placed, boxes)) return std::nullopt;
  return rest;
}

}  // namespace

SettleReport settle(std::vector<Box>& boxes, const BinWalls& walls) {
  // Leaning boxes are only ever laid down here: their friction was checked when they were placed.
  SettleReport report;
  auto exists = [&](int id) {
    return std::any_of(boxes.begin(), boxes.end(), [id](const Box& b) { return b.id == id; });
  };
  auto mark_moved = [&](int id) {
    if (std::find(report.moved.begin(), report.moved.end(), id) == report.moved.end()) report.moved.push_back(id);
  };
  // Each pass settles the lowest box that needs it; the number of passes is
  // bounded because every move lowers a box or lays one down.
  for (int pass = 0; pass < 200; ++pass) {
    std::vector<std::size_t> order(boxes.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return bottom_z(boxes[a]) < bottom_z(boxes[b]); });
    bool changed = false;
    for (std::size_t index : order) {
      Box& box = boxes[index];
      if (box.kind == BoxKind::fixture || box.kind == BoxKind::plate) continue;
      if (box.leaning) {
        const bool propped = std::all_of(box.rests_on.begin(), box.rests_on.end(), exists);
        if (propped) continue;
        // The prop is gone: the box falls flat on its low end, turned to lie on its largest face.
        const auto points = corners(box);
        Eigen::Vector3d low = points[0];
        for (const Eigen::Vector3d& c : points)
          if (c.z() < low.z()) low = c;
        Box flat = box;
        Eigen::Vector3d dims = box.size;
        std::sort(dims.data(), dims.data() + 3, std::greater<double>());
        flat.size = dims;
        const Eigen::Vector2d old_centre(box.T_bin_box.translation().x(), box.T_bin_box.translation().y());
        const Eigen::Vector2d toward(old_centre - Eigen::Vector2d(low.x(), low.y()));
        const double yaw = toward.norm() > 1e-9 ? std::atan2(toward.y(), toward.x()) : yaw_of(box);
        Eigen::Vector2d centre = Eigen::Vector2d(low.x(), low.y()) + toward.normalized() * (dims.x() / 2.0);
        centre.x() = std::clamp(centre.x(), -walls.half_length + dims.x() / 2.0, walls.half_length - dims.x() / 2.0);
        centre.y() = std::clamp(centre.y(), -walls.half_width + dims.y() / 2.0, walls.half_width - dims.y() / 2.0);
        // Lifted out of the way, then dropped like any other box.
        flat.T_bin_box = upright_pose(yaw, centre, 10.0);
        flat.leaning = false;
        flat.rests_on.clear();
        box = flat;
        changed = true;
        mark_moved(box.id);
      }
      const Eigen::Vector2d xy(box.T_bin_box.translation().x(), box.T_bin_box.translation().y());
      const double current_bottom = bottom_z(box);
      const Rest rest = rest_upright(boxes, box.size, yaw_of(box), xy, box.id, current_bottom);
      const bool floating = current_bottom - rest.bottom_z > kRestTolerance;
      if (!floating && rest.stable && !rest.on_tilted) {
        box.rests_on = rest.supports;
        continue;
      }
      // Drop straight down if that is stable; otherwise slide toward where it
      // would topple, in 1 cm steps, until it finds a stable place.
      Box placed;
      bool settled = false;
      if (rest.stable && !rest.on_tilted && try_drop(box, xy, boxes, walls, current_bottom, placed)) {
        settled = true;
      }
      for (int step = 1; !settled && step <= 60; ++step) {
        for (double turn : {0.0, 0.5, -0.5, 1.0, -1.0}) {
          const Eigen::Vector2d direction = Eigen::Rotation2Dd(turn) * rest.tip_direction;
          const Eigen::Vector2d candidate = xy + direction * (0.01 * step);
          const auto landed = try_drop(box, candidate, boxes, walls, current_bottom, placed);
          if (landed && landed->stable) {
            settled = true;
            break;
          }
        }
      }
      if (settled) {
        box = placed;
      } else {
        report.lost.push_back(box.id);
        boxes.erase(boxes.begin() + static_cast<std::ptrdiff_t>(index));
      }
      changed = true;
      if (settled) mark_moved(box.id);
      break;  // the order changed: start over from the lowest box
    }
    if (!changed) break;
  }
  return report;
}

}  // namespace binpick::sim::physics
