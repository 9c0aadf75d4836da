#include "synthetic_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <opencv2/imgproc.hpp>

namespace binpick::vision::testing {

namespace {

constexpr double kWallThickness = 0.015;

Transform bin_pose() {
  Transform T = Transform::Identity();
  T.translation() = Eigen::Vector3d(0.55, -0.05, 0.10);
  return T;
}

/// Ray / oriented box intersection (slab test in the box frame); the entry distance or +inf.
double intersect(const Transform& T_box_base, const Eigen::Vector3d& half, const Eigen::Vector3d& origin,
                 const Eigen::Vector3d& direction) {
  const Eigen::Vector3d o = T_box_base * origin;
  const Eigen::Vector3d d = T_box_base.linear() * direction;
  double t_near = -std::numeric_limits<double>::infinity();
  double t_far = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis) {
    if (std::abs(d[axis]) < 1e-12) {
      if (std::abs(o[axis]) > half[axis]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double t1 = (-half[axis] - o[axis]) / d[axis];
    double t2 = (half[axis] - o[axis]) / d[axis];
    if (t1 > t2) std::swap(t1, t2);
    t_near = std::max(t_near, t1);
    t_far = std::min(t_far, t2);
  }
  if (t_near > t_far || t_far < 0.0) return std::numeric_limits<double>::infinity();
  return t_near > 0.0 ? t_near : std::numeric_limits<double>::infinity();
}

struct TopFace {
  Eigen::Vector3d centre;
  Eigen::Vector3d axis_u;  ///< half extent included
  Eigen::Vector3d axis_v;
  Eigen::Vector3d normal;
};

/// The face of `box` whose outward normal points most nearly along base +z.
TopFace top_face_of(const SceneBox& box) {
  const Eigen::Matrix3d& R = box.T_base_box.linear();
  int best = 2;
  double best_z = -2.0;
  double sign = 1.0;
  for (int axis = 0; axis < 3; ++axis) {
    for (const double s : {1.0, -1.0}) {
      if (s * R(2, axis) > best_z) {
        best_z = s * R(2, axis);
        best = axis;
        sign = s;
      }
    }
  }
  const int a = (best + 1) % 3;
  const int b = (best + 2) % 3;
  TopFace face;
  face.normal = sign * R.col(best);
  face.centre = box.T_base_box.translation() + face.normal * (box.size[best] / 2.0);
  face.axis_u = R.col(a) * (box.size[a] / 2.0);
  face.axis_v = R.col(b) * (box.size[b] / 2.0);
  return face;
}

class RgbProjector {
 public:
  explicit RgbProjector(const CellCalibration& calibration)
      : intrinsics_(calibration.rgb), T_rgb_base_(calibration.T_rgb_depth * calibration.T_base_depth.inverse()) {}
  cv::Point2f operator()(const Eigen::Vector3d& base) const {
    const Eigen::Vector2d uv = intrinsics_.project(T_rgb_base_ * base);
    return {static_cast<float>(uv.x()), static_cast<float>(uv.y())};
  }
  /// A 3D quad (centre +- u +- v) as an image polygon, edges subdivided so distortion bends them.
  std::vector<cv::Point> quad(const Eigen::Vector3d& c, const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                              int shift) const {
    const Eigen::Vector3d corners[4] = {c + u + v, c - u + v, c - u - v, c + u - v};
    std::vector<cv::Point> polygon;
    const double scale = static_cast<double>(1 << shift);
    for (int k = 0; k < 4; ++k) {
      for (int step = 0; step < 16; ++step) {
        const Eigen::Vector3d p = corners[k] + (corners[(k + 1) % 4] - corners[k]) * (step / 16.0);
        const cv::Point2f q = (*this)(p);
        polygon.emplace_back(static_cast<int>(std::lround(static_cast<double>(q.x) * scale)),
                             static_cast<int>(std::lround(static_cast<double>(q.y) * scale)));
      }
    }
    return polygon;
  }
  std::vector<cv::Point2f> quad_f(const TopFace& f) const {
    const Eigen::Vector3d corners[4] = {f.centre + f.axis_u + f.axis_v, f.centre - f.axis_u + f.axis_v,
                                        f.centre - f.axis_u - f.axis_v, f.centre + f.axis_u - f.axis_v};
    std::vector<cv::Point2f> polygon;
    for (int k = 0; k < 4; ++k) {
      for (int step = 0; step < 4; ++step) {
        polygon.push_back((*this)(corners[k] + (corners[(k + 1) % 4] - corners[k]) * (step / 4.0)));
      }
    }
    return polygon;
  }

 private:
  CameraIntrinsics intrinsics_;
  Transform T_rgb_base_;
};

std::vector<SceneBox> bin_walls(const BinGeometry& bin) {
  const Transform& T_base_bin = bin.T_base_bin;
  const double L = bin.size.x(), W = bin.size.y(), H = bin.size.z(), t = kWallThickness;
  std::vector<SceneBox> walls;
  const Eigen::Vector3d centres[4] = {
      {(L + t) / 2, 0, H / 2}, {-(L + t) / 2, 0, H / 2}, {0, (W + t) / 2, H / 2}, {0, -(W + t) / 2, H / 2}};
  const Eigen::Vector3d sizes[4] = {{t, W + 2 * t, H}, {t, W + 2 * t, H}, {L, t, H}, {L, t, H}};
  for (int k = 0; k < 4; ++k) {
    SceneBox wall;
    wall.id = -1;
    wall.size = sizes[k];
    wall.T_base_box = T_base_bin;
    wall.T_base_box.translation() += T_base_bin.linear() * centres[k];
    wall.color = cv::Vec3b(40, 40, 40);
    walls.push_back(wall);
  }
  return walls;
}

}  // namespace

CellCalibration test_calibration() {
  CellCalibration c;
  c.depth.width = 224;
  c.depth.height = 172;
  c.depth.fx = c.depth.fy = 185.0;
  c.depth.cx = 111.5;
  c.depth.cy = 85.5;
  c.rgb.width = 2048;
  c.rgb.height = 1536;
  c.rgb.fx = 2400.0;
  c.rgb.fy = 2398.0;
  c.rgb.cx = 1021.7;
  c.rgb.cy = 770.2;
  c.depth_unit_m = 0.001;
  const Transform T_base_bin = bin_pose();
  c.T_base_depth = Transform::Identity();
  c.T_base_depth.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  c.T_base_depth.translation() = T_base_bin.translation() + Eigen::Vector3d(0.0, 0.0, 1.2);
  c.T_rgb_depth = Transform::Identity();
  c.T_rgb_depth.linear() = Eigen::AngleAxisd(0.004, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                           Eigen::AngleAxisd(-0.003, Eigen::Vector3d::UnitX()).toRotationMatrix();
  c.T_rgb_depth.translation() = Eigen::Vector3d(-0.045, 0.002, 0.001);
  BinGeometry bin;
  bin.T_base_bin = T_base_bin;
  bin.size = Eigen::Vector3d(0.600, 0.400, 0.250);
  c.bin = bin;
  return c;
}

SceneBox flat_box(int id, double x, double y, double yaw_deg, Eigen::Vector3d size, double floor_z) {
  SceneBox box;
  box.id = id;
  box.size = size;
  Transform T_bin_box = Transform::Identity();
  T_bin_box.linear() = Eigen::AngleAxisd(deg_to_rad(yaw_deg), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T_bin_box.translation() = Eigen::Vector3d(x, y, floor_z + size.z() / 2.0);
  box.T_base_box = bin_pose() * T_bin_box;
  return box;
}

Scene render_scene(std::string name, std::vector<SceneBox> boxes, const SceneOptions& options) {
  Scene scene;
  scene.name = std::move(name);
  scene.boxes = boxes;
  scene.calibration = test_calibration();
  const CellCalibration& cal = scene.calibration;
  std::mt19937 rng(options.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);

  std::vector<SceneBox> solids = boxes;
  for (const SceneBox& wall : bin_walls(*cal.bin)) solids.push_back(wall);
  std::vector<Transform> inverse;
  for (const SceneBox& b : solids) inverse.push_back(b.T_base_box.inverse());

  // ToF: ray cast each pixel against the boxes, the walls and the floor.
  cv::Mat depth(cal.depth.height, cal.depth.width, CV_16UC1, cv::Scalar(0));
  const Eigen::Vector3d origin = cal.T_base_depth.translation();
  const double floor_z = cal.bin->T_base_bin.translation().z();
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      const Eigen::Vector3d ray = cal.depth.unproject({u, v});
      const Eigen::Vector3d direction = cal.T_base_depth.linear() * ray;
      double t = (floor_z - origin.z()) / direction.z();
      int hit = -1;
      for (std::size_t k = 0; k < solids.size(); ++k) {
        const double tk = intersect(inverse[k], solids[k].size / 2.0, origin, direction);
        if (tk < t) {
          t = tk;
          hit = static_cast<int>(k);
        }
      }
      const bool glossy = hit >= 0 && solids[static_cast<std::size_t>(hit)].surface == "glossy";
      const double dropout = glossy ? 0.05 : options.dropout_share;
      if (uniform(rng) < dropout) continue;
      const double sigma = options.depth_noise_m * (glossy ? 1.5 : 1.0);
      const double z = t + sigma * gauss(rng);  // the ray has z = 1 in the depth frame
      depth.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::lround(z / cal.depth_unit_m));
    }
  }

  // RGB: painter's order, lowest top face first; sides shaded, seams dark.
  const RgbProjector project(cal);
  constexpr int kShift = 4;
  cv::Mat bgr(cal.rgb.height, cal.rgb.width, CV_8UC3, cv::Scalar(95, 100, 105));
  cv::Mat labels(cal.rgb.height, cal.rgb.width, CV_32SC1, cv::Scalar(-1));
  std::vector<std::size_t> order(solids.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return top_face_of(solids[a]).centre.z() < top_face_of(solids[b]).centre.z();
  });
  const Eigen::Vector3d eye = (cal.T_base_depth * cal.T_rgb_depth.inverse()).translation();
  for (const std::size_t k : order) {
    const SceneBox& box = solids[k];
    const Eigen::Matrix3d& R = box.T_base_box.linear();
    const TopFace top = top_face_of(box);
    // Sides facing the camera.
    for (int axis = 0; axis < 3; ++axis) {
      for (const double s : {1.0, -1.0}) {
        const Eigen::Vector3d n = s * R.col(axis);
        if (n.dot(top.normal) > 0.99) continue;
        const Eigen::Vector3d c = box.T_base_box.translation() + n * (box.size[axis] / 2.0);
        if (n.dot(eye - c) <= 0.0) continue;
        const int a = (axis + 1) % 3;
        const int b = (axis + 2) % 3;
        const auto polygon = project.quad(c, R.col(a) * (box.size[a] / 2.0), R.col(b) * (box.size[b] / 2.0), kShift);
        const cv::Vec3b side = box.color * 0.6;
        cv::fillPoly(bgr, std::vector<std::vector<cv::Point>>{polygon}, cv::Scalar(side[0], side[1], side[2]),
                     cv::LINE_AA, kShift);
        cv::fillPoly(labels, std::vector<std::vector<cv::Point>>{polygon}, cv::Scalar(-1), cv::LINE_8, kShift);
      }
    }
    const auto polygon = project.quad(top.centre, top.axis_u, top.axis_v, kShift);
    cv::fillPoly(bgr, std::vector<std::vector<cv::Point>>{polygon},
                 cv::Scalar(box.color[0], box.color[1], box.color[2]), cv::LINE_AA, kShift);
    if (box.id >= 0) {
      // Print: a tape strip (minimal), many marks (high), a highlight (glossy).
      std::mt19937 print(static_cast<std::uint32_t>(box.id) * 7919u + options.seed);
      const auto mark = [&](double cu, double cv_, double su, double sv, cv::Scalar colour) {
        const auto p =
            project.quad(top.centre + top.axis_u * cu + top.axis_v * cv_, top.axis_u * su, top.axis_v * sv, kShift);
        cv::fillPoly(bgr, std::vector<std::vector<cv::Point>>{p}, colour, cv::LINE_AA, kShift);
      };
      if (box.surface == "minimal" || box.surface == "high") mark(0.0, 0.0, 0.98, 0.18, cv::Scalar(150, 170, 180));
      if (box.surface == "high") {
        std::uniform_real_distribution<double> pos(-0.8, 0.8);
        std::uniform_real_distribution<double> ext(0.03, 0.15);
        std::uniform_int_distribution<int> grey(0, 255);
        for (int m = 0; m < 25; ++m) {
          mark(pos(print), pos(print), ext(print), ext(print), cv::Scalar(grey(print), grey(print), grey(print)));
        }
      }
      if (box.surface == "glossy") mark(0.2, -0.1, 0.25, 0.2, cv::Scalar(245, 245, 245));
      const int label = static_cast<int>(k);
      cv::fillPoly(labels, std::vector<std::vector<cv::Point>>{polygon}, cv::Scalar(label), cv::LINE_8, kShift);
    }
    cv::polylines(bgr, std::vector<std::vector<cv::Point>>{polygon}, true, cv::Scalar(25, 25, 25), 3, cv::LINE_AA,
                  kShift);
  }
  cv::Mat noise(bgr.size(), CV_8UC3);
  cv::RNG(options.seed).fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(options.rgb_noise));
  cv::add(bgr, noise, bgr, cv::noArray(), CV_8UC3);

  scene.frames.name = "000000";
  scene.frames.rgb.bgr = bgr;
  scene.frames.depth.depth = depth;
  scene.frames.depth.depth_unit_m = cal.depth_unit_m;

  // Truth and the true segments (one per box with a visible top face).
  std::vector<int> segment_of(boxes.size(), -1);
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    const SceneBox& box = boxes[k];
    const TopFace top = top_face_of(box);
    std::vector<cv::Point2f> outline = project.quad_f(top);
    cv::Mat mask(labels.size(), CV_8UC1, cv::Scalar(0));
    std::vector<cv::Point> rounded;
    for (const auto& p : outline) rounded.emplace_back(cvRound(p.x), cvRound(p.y));
    cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{rounded}, cv::Scalar(255));
    const double total = cv::countNonZero(mask);
    const double visible = cv::countNonZero((labels == static_cast<int>(k)) & mask);
    recording::TruthBox truth;
    truth.id = box.id;
    truth.size = box.size;
    truth.T_base_box = box.T_base_box;
    truth.surface = box.surface;
    truth.rests_on = box.rests_on;
    truth.visible_top_fraction = total > 0.0 ? visible / total : 0.0;
    scene.truth.boxes.push_back(truth);
    if (visible > 0.0) {
      Segment segment;
      segment.polygon = outline;
      segment.area_px = cv::contourArea(outline);
      segment.score = 1.0;
      segment_of[k] = static_cast<int>(scene.true_segments.segments.size());
      scene.true_segments.segments.push_back(segment);
    }
  }
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    if (segment_of[k] < 0 || boxes[k].rests_on.empty()) continue;
    for (std::size_t j = 0; j < boxes.size(); ++j) {
      if (boxes[j].id == boxes[k].rests_on.front() && segment_of[j] >= 0) {
        scene.true_segments.segments[static_cast<std::size_t>(segment_of[k])].parent = segment_of[j];
      }
    }
  }
  cv::Mat segment_labels(labels.size(), CV_32SC1, cv::Scalar(-1));
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    if (segment_of[k] >= 0) segment_labels.setTo(segment_of[k], labels == static_cast<int>(k));
  }
  scene.true_segments.labels = segment_labels;
  return scene;
}

std::vector<std::string> scene_names() { return {"single", "adjacent", "stacked", "tilted", "cluttered"}; }

Scene make_scene(const std::string& name, std::uint32_t seed) {
  SceneOptions options;
  options.seed = seed;
  std::vector<SceneBox> boxes;
  const cv::Vec3b palette[6] = {{60, 120, 200}, {70, 150, 90},  {180, 110, 60},
                                {90, 90, 170},  {40, 170, 190}, {150, 80, 140}};
  if (name == "single") {
    boxes.push_back(flat_box(1, 0.02, -0.01, 17.0, {0.30, 0.20, 0.12}));
  } else if (name == "adjacent") {
    for (int k = 0; k < 3; ++k) {
      boxes.push_back(flat_box(k + 1, -0.181 + 0.181 * k, 0.01, 0.0, {0.18, 0.14, 0.10}));
      boxes.back().color = palette[k];
    }
  } else if (name == "stacked") {
    boxes.push_back(flat_box(1, -0.02, 0.0, 10.0, {0.32, 0.24, 0.12}));
    boxes.push_back(flat_box(2, 0.01, 0.02, 35.0, {0.16, 0.12, 0.08}, 0.12));
    boxes.back().rests_on = {1};
    boxes.back().color = palette[2];
  } else if (name == "tilted") {
    SceneBox tilted = flat_box(1, -0.1, 0.0, 25.0, {0.25, 0.18, 0.10});
    const double tilt = deg_to_rad(12.0);
    tilted.T_base_box.linear() = tilted.T_base_box.linear() * Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX());
    tilted.T_base_box.translation().z() += 0.09 * std::sin(tilt);
    boxes.push_back(tilted);
    boxes.push_back(flat_box(2, 0.17, 0.05, -8.0, {0.16, 0.16, 0.14}));
    boxes.back().color = palette[1];
    boxes.back().surface = "glossy";
  } else if (name == "cluttered") {
    std::mt19937 rng(seed * 31u + 5u);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const char* surfaces[4] = {"none", "minimal", "high", "glossy"};
    // A 3 x 2 grid of cells keeps the boxes apart; each gets a random size, yaw and jitter.
    int id = 1;
    for (int row = 0; row < 2; ++row) {
      for (int col = 0; col < 3; ++col) {
        const double l = 0.11 + 0.05 * unit(rng);
        const double w = 0.08 + 0.05 * unit(rng);
        const double h = 0.05 + 0.10 * unit(rng);
        const double yaw = -30.0 + 60.0 * unit(rng);
        const double x = -0.19 + 0.19 * col + 0.015 * (unit(rng) - 0.5);
        const double y = -0.095 + 0.19 * row + 0.015 * (unit(rng) - 0.5);
        boxes.push_back(flat_box(id, x, y, yaw, {l, w, h}));
        boxes.back().color = palette[(id - 1) % 6];
        boxes.back().surface = surfaces[(id - 1) % 4];
        ++id;
      }
    }
    // Two small boxes stacked on the first and the fifth.
    for (const int base : {0, 4}) {
      const SceneBox& under = boxes[static_cast<std::size_t>(base)];
      const double top_z = under.T_base_box.translation().z() - bin_pose().translation().z() + under.size.z() / 2.0;
      const Eigen::Vector3d at = bin_pose().inverse() * under.T_base_box.translation();
      boxes.push_back(flat_box(id, at.x() + 0.01, at.y() - 0.005, 40.0 + 10.0 * base, {0.075, 0.06, 0.05}, top_z));
      boxes.back().rests_on = {under.id};
      boxes.back().color = palette[(id + 2) % 6];
      boxes.back().surface = surfaces[(id + 1) % 4];
      ++id;
    }
  }
  return render_scene(name, boxes, options);
}

}  // namespace binpick::vision::testing
