#include "renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <tuple>

#include "physics.hpp"
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

namespace binpick::sim {

namespace {

constexpr int kStripes = 16;

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a * 0x9E3779B97F4A7C15ULL + b + 0x632BE59BD9B4E019ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// A face as seen from one view, in camera coordinates (floats for the hot loops).
struct FaceGeom {
  int object = 0;
  int face = 0;
  cv::Vec3f n;       // outward normal
  float d = 0.0f;    // plane: n . p + d = 0
  cv::Vec3f centre;  // face centre
  cv::Vec3f u, v;    // in-plane axes
  float hu = 0.0f, hv = 0.0f;
  float up = 0.0f;                 // normal's z in the bin frame (sky light)
  float u_up = 0.0f, v_up = 0.0f;  // the in-plane axes' z in the bin frame
  bool rounded = false;            // a carton's face, whose edges fold round
  bool plus = true;                // + side of its axis
  // raster
  cv::Point2f q[4];
  float inv_a = 0.0f, inv_b = 0.0f, inv_c = 0.0f;  // 1/z = a u + b v + c over the raster
  int x0 = 0, x1 = -1, y0 = 0, y1 = -1;
};

std::vector<FaceGeom> face_geometry(const std::vector<RenderObject>& objects, const View& view) {
  std::vector<FaceGeom> faces;
  const Eigen::Matrix3d r_cb = view.T_cam_bin.linear();
  const Eigen::Vector3d t_cb = view.T_cam_bin.translation();
  const Eigen::Vector3d camera_in_bin = view.T_cam_bin.inverse().translation();
  for (std::size_t o = 0; o < objects.size(); ++o) {
    const Box& box = objects[o].box;
    const Eigen::Matrix3d r = box.T_bin_box.linear();
    const Eigen::Vector3d c = box.T_bin_box.translation();
    for (int face = 0; face < 6; ++face) {
      const int axis = face / 2;
      const double sign = face % 2 == 0 ? 1.0 : -1.0;
      const Eigen::Vector3d normal = sign * r.col(axis);
      const Eigen::Vector3d centre = c + normal * (box.size[axis] / 2.0);
      if ((camera_in_bin - centre).dot(normal) <= 1e-9) continue;  // faces away
      const Eigen::Vector3d u = r.col(face_u_axis(face));
      const Eigen::Vector3d v = r.col(face_v_axis(face));
      const double hu = box.size[face_u_axis(face)] / 2.0;
      const double hv = box.size[face_v_axis(face)] / 2.0;
      FaceGeom g;
      g.object = static_cast<int>(o);
      g.face = face;
      g.plus = sign > 0.0;
      const Eigen::Vector3d n_c = r_cb * normal;
      const Eigen::Vector3d centre_c = r_cb * centre + t_cb;
      const Eigen::Vector3d u_c = r_cb * u;
      const Eigen::Vector3d v_c = r_cb * v;
      g.n = cv::Vec3f(static_cast<float>(n_c.x()), static_cast<float>(n_c.y()), static_cast<float>(n_c.z()));
      const double d = -n_c.dot(centre_c);
      g.d = static_cast<float>(d);
      g.centre = cv::Vec3f(static_cast<float>(centre_c.x()), static_cast<float>(centre_c.y()),
                           static_cast<float>(centre_c.z()));
      g.u = cv::Vec3f(static_cast<float>(u_c.x()), static_cast<float>(u_c.y()), static_cast<float>(u_c.z()));
      g.v = cv::Vec3f(static_cast<float>(v_c.x()), static_cast<float>(v_c.y()), static_cast<float>(v_c.z()));
      g.hu = static_cast<float>(hu);
      g.hv = static_cast<float>(hv);
      g.up = static_cast<float>(normal.z());
      g.u_up = static_cast<float>(u.z());
      g.v_up = static_cast<float>(v.z());
      g.rounded = box.kind == BoxKind::box;
      const Eigen::Vector3d corner[4] = {centre_c - u_c * hu - v_c * hv, centre_c + u_c * hu - v_c * hv,
                                         centre_c + u_c * hu + v_c * hv, centre_c - u_c * hu + v_c * hv};
      bool in_front = true;
      double min_x = 1e30, max_x = -1e30, min_y = 1e30, max_y = -1e30;
      for (int k = 0; k < 4; ++k) {
        if (corner[k].z() < 0.02) in_front = false;
        const double x = view.fx * corner[k].x() / corner[k].z() + view.cx;
        const double y = view.fy * corner[k].y() / corner[k].z() + view.cy;
        g.q[k] = cv::Point2f(static_cast<float>(x), static_cast<float>(y));
        min_x = std::min(min_x, x);
        max_x = std::max(max_x, x);
        min_y = std::min(min_y, y);
        max_y = std::max(max_y, y);
      }
      if (!in_front || std::abs(d) < 1e-9) continue;  // behind the camera, or seen edge-on through its centre
      g.x0 = std::max(0, static_cast<int>(std::floor(min_x)));
      g.x1 = std::min(view.raster_width - 1, static_cast<int>(std::ceil(max_x)));
      g.y0 = std::max(0, static_cast<int>(std::floor(min_y)));
      g.y1 = std::min(view.raster_height - 1, static_cast<int>(std::ceil(max_y)));
      if (g.x0 > g.x1 || g.y0 > g.y1) continue;
      // 1/z = -(n . ray) / d with ray = ((u - cx) / fx, (v - cy) / fy, 1).
      g.inv_a = static_cast<float>(-n_c.x() / (view.fx * d));
      g.inv_b = static_cast<float>(-n_c.y() / (view.fy * d));
      g.inv_c = static_cast<float>(-(n_c.z() - n_c.x() * view.cx / view.fx - n_c.y() * view.cy / view.fy) / d);
      faces.push_back(g);
    }
  }
  return faces;
}

IdRaster rasterize_faces(const std::vector<FaceGeom>& faces, const View& view) {
  IdRaster raster;
  raster.ids.create(view.raster_height, view.raster_width, CV_32SC1);
  raster.ids.setTo(-1);
  cv::Mat inverse_depth(view.raster_height, view.raster_width, CV_32FC1, cv::Scalar(0.0f));
  const int rows = view.raster_height;
  cv::parallel_for_(cv::Range(0, kStripes), [&](const cv::Range& range) {
    for (int stripe = range.start; stripe < range.end; ++stripe) {
      const int row0 = rows * stripe / kStripes;
      const int row1 = rows * (stripe + 1) / kStripes;
      for (std::size_t f = 0; f < faces.size(); ++f) {
        const FaceGeom& g = faces[f];
        const int y_start = std::max(g.y0, row0);
        const int y_end = std::min(g.y1 + 1, row1);
        if (y_start >= y_end) continue;
        float area = 0.0f;
        for (int k = 0; k < 4; ++k) {
          const cv::Point2f& a = g.q[k];
          const cv::Point2f& b = g.q[(k + 1) % 4];
          area += a.x * b.y - a.y * b.x;
        }
        const float orient = area >= 0.0f ? 1.0f : -1.0f;
        float ex[4], ey[4];
        for (int k = 0; k < 4; ++k) {
          ex[k] = (g.q[(k + 1) % 4].x - g.q[k].x) * orient;
          ey[k] = (g.q[(k + 1) % 4].y - g.q[k].y) * orient;
        }
        const int id = g.object * 6 + g.face;
        for (int y = y_start; y < y_end; ++y) {
          int* ids = raster.ids.ptr<int>(y);
          float* inv = inverse_depth.ptr<float>(y);
          const float py = static_cast<float>(y);
          float e[4];
          const float px0 = static_cast<float>(g.x0);
          for (int k = 0; k < 4; ++k) e[k] = ex[k] * (py - g.q[k].y) - ey[k] * (px0 - g.q[k].x);
          float z_inv = g.inv_a * px0 + g.inv_b * py + g.inv_c;
          for (int x = g.x0; x <= g.x1; ++x) {
            if (e[0] >= 0.0f && e[1] >= 0.0f && e[2] >= 0.0f && e[3] >= 0.0f && z_inv > inv[x]) {
              inv[x] = z_inv;
              ids[x] = id;
            }
            for (int k = 0; k < 4; ++k) e[k] -= ey[k];
            z_inv += g.inv_a;
          }
        }
      }
    }
  });
  return raster;
}

// Where a sample's ray hits its face, and what is there.
struct Hit {
  const FaceGeom* face = nullptr;
  cv::Vec3f point;  // camera frame
  float u = 0.0f, v = 0.0f;
};

inline bool hit(const std::vector<FaceGeom>& faces, const std::vector<int>& face_of_id, const IdRaster& raster,
                const View& view, const cv::Vec2f& ray, Hit& out) {
  const int px = static_cast<int>(std::lround(view.fx * static_cast<double>(ray[0]) + view.cx));
  const int py = static_cast<int>(std::lround(view.fy * static_cast<double>(ray[1]) + view.cy));
  if (px < 0 || py < 0 || px >= view.raster_width || py >= view.raster_height) return false;
  const int id = raster.ids.at<int>(py, px);
  if (id < 0) return false;
  const FaceGeom& g = faces[static_cast<std::size_t>(face_of_id[static_cast<std::size_t>(id)])];
  const float denominator = g.n[0] * ray[0] + g.n[1] * ray[1] + g.n[2];
  if (std::abs(denominator) < 1e-6f) return false;
  const float z = -g.d / denominator;
  out.face = &g;
  out.point = cv::Vec3f(ray[0] * z, ray[1] * z, z);
  const cv::Vec3f offset = out.point - g.centre;
  out.u = std::clamp(offset.dot(g.u), -g.hu, g.hu);
  out.v = std::clamp(offset.dot(g.v), -g.hv, g.hv);
  return true;
}

inline cv::Vec3f bilinear(const cv::Mat& texture, float x, float y) {
  x = std::clamp(x, 0.0f, static_cast<float>(texture.cols - 1));
  y = std::clamp(y, 0.0f, static_cast<float>(texture.rows - 1));
  const int x0 = static_cast<int>(x);
  const int y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, texture.cols - 1);
  const int y1 = std::min(y0 + 1, texture.rows - 1);
  const float fx = x - static_cast<float>(x0);
  const float fy = y - static_cast<float>(y0);
  const cv::Vec3f* r0 = texture.ptr<cv::Vec3f>(y0);
  const cv::Vec3f* r1 = texture.ptr<cv::Vec3f>(y1);
  return (r0[x0] * (1.0f - fx) + r0[x1] * fx) * (1.0f - fy) + (r1[x0] * (1.0f - fx) + r1[x1] * fx) * fy;
}

inline float bilinear_grey(const cv::Mat& image, float x, float y) {
  x = std::clamp(x, 0.0f, static_cast<float>(image.cols - 1));
  y = std::clamp(y, 0.0f, static_cast<float>(image.rows - 1));
  const int x0 = static_cast<int>(x);
  const int y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, image.cols - 1);
  const int y1 = std::min(y0 + 1, image.rows - 1);
  const float fx = x - static_cast<float>(x0);
  const float fy = y - static_cast<float>(y0);
  const std::uint8_t* r0 = image.ptr<std::uint8_t>(y0);
  const std::uint8_t* r1 = image.ptr<std::uint8_t>(y1);
  return ((r0[x0] * (1.0f - fx) + r0[x1] * fx) * (1.0f - fy) + (r1[x0] * (1.0f - fx) + r1[x1] * fx) * fy) / 255.0f;
}

// The albedo (BGR, 0..1) at a hit: the face's texture, or the label printed over it.
cv::Vec3f albedo_at(const Hit& h, const Appearance& look) {
  const FaceGeom& g = *h.face;
  const FaceLook& face = look.faces[static_cast<std::size_t>(g.face)];
  // Texture columns along u, rows along -v for a + face (seen from outside), +v for a - face.
  const float a = (h.u + g.hu) / (2.0f * g.hu);
  const float b = (h.v + g.hv) / (2.0f * g.hv);
  cv::Vec3f colour = bilinear(face.albedo, a * static_cast<float>(face.albedo.cols) - 0.5f,
                              (g.plus ? 1.0f - b : b) * static_cast<float>(face.albedo.rows) - 0.5f);
  if (face.label) {
    const Label& label = *face.label;
    const float la = (h.u - static_cast<float>(label.u0)) / static_cast<float>(label.width);
    const float lb = (h.v - static_cast<float>(label.v0)) / static_cast<float>(label.height);
    if (la >= 0.0f && la < 1.0f && lb >= 0.0f && lb < 1.0f) {
      const float cols = static_cast<float>(label.grey.cols);
      const float rows = static_cast<float>(label.grey.rows);
      const float grey = label.turned
                             ? bilinear_grey(label.grey, (g.plus ? lb : 1.0f - lb) * cols - 0.5f, la * rows - 0.5f)
                             : bilinear_grey(label.grey, la * cols - 0.5f, (g.plus ? 1.0f - lb : lb) * rows - 0.5f);
      colour = label.on_paper ? cv::Vec3f(0.93f, 0.95f, 0.96f) * grey : colour * std::min(1.0f, grey * 1.02f);
    }
  }
  return colour;
}

std::vector<int> face_index(const std::vector<FaceGeom>& faces, std::size_t objects) {
  std::vector<int> index(objects * 6, -1);
  for (std::size_t i = 0; i < faces.size(); ++i) {
    index[static_cast<std::size_t>(faces[i].object * 6 + faces[i].face)] = static_cast<int>(i);
  }
  return index;
}

Box slab(const Eigen::Vector3d& size, const Eigen::Vector3d& centre) {
  Box box;
  box.size = size;
  box.T_bin_box.translation() = centre;
  return box;
}

}  // namespace

namespace {

// Ray tables by lens, for the life of the process: every World of a test run
// or a sequence uses the same two lenses.
std::shared_ptr<const std::vector<cv::Vec2f>> ray_table(const CameraIntrinsics& camera, int s) {
  using Key = std::tuple<int, int, double, double, double, double, std::array<double, 5>, int>;
  static std::mutex mutex;
  static std::map<Key, std::shared_ptr<const std::vector<cv::Vec2f>>> tables;
  const Key key{camera.width, camera.height, camera.fx, camera.fy, camera.cx, camera.cy, camera.dist, s};
  {
    std::lock_guard<std::mutex> lock(mutex);
    const auto found = tables.find(key);
    if (found != tables.end()) return found->second;
  }
  const int width = camera.width;
  const int height = camera.height;
  const std::size_t pixels = static_cast<std::size_t>(width) * height;
  auto table = std::make_shared<std::vector<cv::Vec2f>>(pixels * s * s + (s > 1 ? pixels : 0));
  std::vector<cv::Vec2f>& rays = *table;
  const bool distorted = camera.has_distortion();
  // Undistorting every sample iteratively is slow; the map is smooth, so it is
  // undistorted on a grid every kStep pixels and interpolated bilinearly (the
  // error is below 0.001 px for machine-vision lenses).
  constexpr int kStep = 8;
  const int grid_w = (width + kStep - 1) / kStep + 3;
  const int grid_h = (height + kStep - 1) / kStep + 3;
  std::vector<cv::Vec2d> grid;
  if (distorted) {
    grid.resize(static_cast<std::size_t>(grid_w) * grid_h);
    cv::parallel_for_(cv::Range(0, grid_h), [&](const cv::Range& range) {
      for (int gy = range.start; gy < range.end; ++gy)
        for (int gx = 0; gx < grid_w; ++gx) {
          const Eigen::Vector3d r = camera.unproject(Eigen::Vector2d((gx - 1) * kStep, (gy - 1) * kStep));
          grid[static_cast<std::size_t>(gy) * grid_w + gx] = cv::Vec2d(r.x(), r.y());
        }
    });
  }
  auto ray = [&](double u, double v) {
    if (!distorted) {
      return cv::Vec2f(static_cast<float>((u - camera.cx) / camera.fx),
                       static_cast<float>((v - camera.cy) / camera.fy));
    }
    const double gu = u / kStep + 1.0;
    const double gv = v / kStep + 1.0;
    const int x0 = std::clamp(static_cast<int>(std::floor(gu)), 0, grid_w - 2);
    const int y0 = std::clamp(static_cast<int>(std::floor(gv)), 0, grid_h - 2);
    const double fx = gu - x0;
    const double fy = gv - y0;
    const cv::Vec2d* r0 = &grid[static_cast<std::size_t>(y0) * grid_w + x0];
    const cv::Vec2d* r1 = r0 + grid_w;
    const cv::Vec2d r = (r0[0] * (1.0 - fx) + r0[1] * fx) * (1.0 - fy) + (r1[0] * (1.0 - fx) + r1[1] * fx) * fy;
    return cv::Vec2f(static_cast<float>(r[0]), static_cast<float>(r[1]));
  };
  cv::parallel_for_(cv::Range(0, height), [&](const cv::Range& range) {
    for (int y = range.start; y < range.end; ++y) {
      for (int x = 0; x < width; ++x) {
        const std::size_t pixel = static_cast<std::size_t>(y) * width + x;
        for (int sy = 0; sy < s; ++sy)
          for (int sx = 0; sx < s; ++sx) {
            rays[pixel * s * s + static_cast<std::size_t>(sy * s + sx)] =
                ray(x + (sx + 0.5) / s - 0.5, y + (sy + 0.5) / s - 0.5);
          }
        if (s > 1) rays[pixels * s * s + pixel] = ray(x, y);
      }
    }
  });
  std::lock_guard<std::mutex> lock(mutex);
  tables[key] = table;
  return table;
}

}  // namespace

CameraIntrinsics pinhole(int width, int height, double hfov_deg, double vfov_deg, const std::vector<double>& dist) {
  CameraIntrinsics camera;
  camera.width = width;
  camera.height = height;
  camera.fx = (width / 2.0) / std::tan(deg_to_rad(hfov_deg) / 2.0);
  camera.fy = vfov_deg > 0.0 ? (height / 2.0) / std::tan(deg_to_rad(vfov_deg) / 2.0) : camera.fx;
  camera.cx = (width - 1) / 2.0;
  camera.cy = (height - 1) / 2.0;
  for (std::size_t i = 0; i < 5 && i < dist.size(); ++i) camera.dist[i] = dist[i];
  return camera;
}

View make_view(const CameraIntrinsics& camera, const Transform& T_cam_bin, int samples) {
  View view;
  view.camera = camera;
  view.T_cam_bin = T_cam_bin;
  view.samples = samples;
  const int s = samples;
  view.ray_table = ray_table(camera, s);
  const std::size_t count = static_cast<std::size_t>(camera.width) * camera.height * s * s;
  view.rays = view.ray_table->data();
  view.pixel_rays = s > 1 ? view.rays + count : nullptr;
  float min_x = 1e9f, max_x = -1e9f, min_y = 1e9f, max_y = -1e9f;
  for (std::size_t i = 0; i < count; ++i) {
    min_x = std::min(min_x, view.rays[i][0]);
    max_x = std::max(max_x, view.rays[i][0]);
    min_y = std::min(min_y, view.rays[i][1]);
    max_y = std::max(max_y, view.rays[i][1]);
  }
  // A pinhole raster as fine as the samples, covering every ray, with a border.
  view.fx = camera.fx * s;
  view.fy = camera.fy * s;
  view.cx = -static_cast<double>(min_x) * view.fx + 2.0;
  view.cy = -static_cast<double>(min_y) * view.fy + 2.0;
  view.raster_width = static_cast<int>(std::ceil(static_cast<double>(max_x - min_x) * view.fx)) + 5;
  view.raster_height = static_cast<int>(std::ceil(static_cast<double>(max_y - min_y) * view.fy)) + 5;
  return view;
}

IdRaster rasterize(const std::vector<RenderObject>& objects, const View& view) {
  return rasterize_faces(face_geometry(objects, view), view);
}

SceneRenderer::SceneRenderer(const SimOptions& options, const BinGeometry& bin, const CellCalibration& calibration)
    : options_(options), bin_(bin) {
  const Transform T_bin_base = bin.T_base_bin.inverse();
  const Transform T_base_tof = calibration.T_base_depth;
  const Transform T_base_rgb = calibration.T_base_depth * calibration.T_rgb_depth.inverse();
  rgb_view_ = make_view(calibration.rgb, (T_bin_base * T_base_rgb).inverse(), 1);
  tof_view_ = make_view(calibration.depth, (T_bin_base * T_base_tof).inverse(), options.tof.supersampling);

  // The bin (walls 12 mm, floor 15 mm), standing on a concrete floor.
  const double l = bin.size.x();
  const double w = bin.size.y();
  const double h = bin.size.z();
  const double t = 0.012;
  const cv::Vec3f plastic(0.42f, 0.36f, 0.30f);
  const std::vector<std::pair<Box, cv::Vec3f>> parts = {
      {slab({4.0, 4.0, 0.1}, {0.0, 0.0, -0.015 - 0.05}), cv::Vec3f(0.38f, 0.40f, 0.41f)},
      {slab({l + 2 * t, w + 2 * t, 0.015}, {0.0, 0.0, -0.0075}), plastic},
      {slab({t, w + 2 * t, h}, {l / 2 + t / 2, 0.0, h / 2}), plastic},
      {slab({t, w + 2 * t, h}, {-l / 2 - t / 2, 0.0, h / 2}), plastic},
      {slab({l, t, h}, {0.0, w / 2 + t / 2, h / 2}), plastic},
      {slab({l, t, h}, {0.0, -w / 2 - t / 2, h / 2}), plastic},
  };
  int id = -1;
  for (const auto& [box, colour] : parts) {
    RenderObject object;
    object.box = box;
    object.box.id = id;
    object.look = make_plain_appearance(colour, static_cast<std::uint32_t>(100 - id), 0.15f);
    scenery_.push_back(object);
    --id;
  }
}

std::shared_ptr<const Appearance> SceneRenderer::look_of(const Box& box) {
  const auto key = std::make_pair(box.id, box.appearance_seed);
  auto found = looks_.find(key);
  if (found != looks_.end()) return found->second;
  auto look = make_appearance(box, options_.scene);
  looks_[key] = look;
  return look;
}

std::vector<RenderObject> SceneRenderer::objects(const std::vector<Box>& boxes) {
  std::vector<RenderObject> all = scenery_;
  for (const Box& box : boxes) all.push_back({box, look_of(box)});
  return all;
}

cv::Mat SceneRenderer::shade_rgb(const std::vector<RenderObject>& objects, const View& view,
                                 std::uint64_t noise_seed) const {
  const std::vector<FaceGeom> faces = face_geometry(objects, view);
  const IdRaster raster = rasterize_faces(faces, view);
  const std::vector<int> face_of_id = face_index(faces, objects.size());
  const RgbOptions& o = options_.rgb;
  const int width = view.camera.width;
  const int height = view.camera.height;
  cv::Mat image(height, width, CV_8UC3);
  const float half_diagonal2 = static_cast<float>((width * width + height * height) / 4.0);
  const auto edge_round = static_cast<float>(o.edge_round_mm * 0.001);
  cv::parallel_for_(cv::Range(0, height), [&](const cv::Range& range) {
    for (int y = range.start; y < range.end; ++y) {
      cv::Vec3b* out = image.ptr<cv::Vec3b>(y);
      for (int x = 0; x < width; ++x) {
        const cv::Vec2f& ray = view.rays[static_cast<std::size_t>(y) * width + x];
        Hit h;
        cv::Vec3f colour(0.05f, 0.05f, 0.05f);
        if (hit(faces, face_of_id, raster, view, ray, h)) {
          const RenderObject& object = objects[static_cast<std::size_t>(h.face->object)];
          const Material& material = object.look->material;
          const cv::Vec3f albedo = albedo_at(h, *object.look);
          const float distance = static_cast<float>(cv::norm(h.point));
          const FaceGeom& g = *h.face;
          cv::Vec3f normal = g.n;
          float up = g.up;
          if (g.rounded && edge_round > 0.0f) {
            // Within the radius of an edge the surface turns towards the outside of the face: a quarter
            // circle, sin(turn) = (radius - distance to the edge) / radius, as far as 80 deg.
            const auto turn = [&](float offset, float half) {
              const float rest = half - std::abs(offset);
              if (rest >= edge_round) return 0.0f;
              const float s = std::min(0.985f, (edge_round - rest) / edge_round);
              return std::copysign(s / std::sqrt(1.0f - s * s), offset);  // tan(turn), outwards
            };
            const float tu = turn(h.u, g.hu);
            const float tv = turn(h.v, g.hv);
            if (tu != 0.0f || tv != 0.0f) {
              normal = g.n + g.u * tu + g.v * tv;
              const float length = static_cast<float>(cv::norm(normal));
              normal /= length;
              up = (g.up + g.u_up * tu + g.v_up * tv) / length;
            }
          }
          const float cos_light = std::max(0.0f, -normal.dot(h.point) / distance);
          const float sky = static_cast<float>(o.ambient) * (0.55f + 0.45f * std::max(0.0f, up));
          const float diffuse = sky + static_cast<float>(o.ring_light) * cos_light;
          const float specular = material.specular * std::pow(cos_light, material.shininess);
          colour = albedo * diffuse + cv::Vec3f(specular, specular, specular);
        }
        const float dx = static_cast<float>(x) - static_cast<float>(width) / 2.0f;
        const float dy = static_cast<float>(y) - static_cast<float>(height) / 2.0f;
        const float gain = static_cast<float>(o.exposure) *
                           (1.0f - static_cast<float>(o.vignetting) * (dx * dx + dy * dy) / half_diagonal2);
        for (int c = 0; c < 3; ++c) out[x][c] = cv::saturate_cast<std::uint8_t>(colour[c] * gain * 255.0f);
      }
    }
  });
  if (o.blur_sigma_px > 0.0) cv::GaussianBlur(image, image, cv::Size(0, 0), o.blur_sigma_px);
  // Read and shot noise, seeded per row band so that the parallel result is reproducible.
  float sigma_of[256];
  for (int level = 0; level < 256; ++level) {
    sigma_of[level] = static_cast<float>(std::sqrt(o.read_noise * o.read_noise + o.shot_noise * level));
  }
  cv::parallel_for_(cv::Range(0, kStripes), [&](const cv::Range& range) {
    cv::Mat gaussian(1, width * 3, CV_32FC1);
    for (int stripe = range.start; stripe < range.end; ++stripe) {
      cv::RNG rng(mix(noise_seed, static_cast<std::uint64_t>(stripe)));
      for (int y = height * stripe / kStripes; y < height * (stripe + 1) / kStripes; ++y) {
        rng.fill(gaussian, cv::RNG::NORMAL, 0.0, 1.0);
        const float* n = gaussian.ptr<float>(0);
        std::uint8_t* row = image.ptr<std::uint8_t>(y);
        for (int i = 0; i < width * 3; ++i) row[i] = cv::saturate_cast<std::uint8_t>(row[i] + sigma_of[row[i]] * n[i]);
      }
    }
  });
  if (o.bayer) {
    // The camera sends one colour per pixel (BG pattern); the receiver demosaics.
    cv::Mat mosaic(height, width, CV_8UC1);
    for (int y = 0; y < height; ++y) {
      const cv::Vec3b* in = image.ptr<cv::Vec3b>(y);
      std::uint8_t* m = mosaic.ptr<std::uint8_t>(y);
      for (int x = 0; x < width; ++x) {
        const int channel = (y % 2 == 0) ? (x % 2 == 0 ? 0 : 1) : (x % 2 == 0 ? 1 : 2);
        m[x] = in[x][channel];
      }
    }
    cv::cvtColor(mosaic, image, cv::COLOR_BayerRG2BGR);
  }
  return image;
}

void SceneRenderer::measure_tof(const std::vector<RenderObject>& objects, const View& view, std::uint64_t noise_seed,
                                cv::Mat& depth, cv::Mat& amplitude) const {
  const std::vector<FaceGeom> faces = face_geometry(objects, view);
  const IdRaster raster = rasterize_faces(faces, view);
  const std::vector<int> face_of_id = face_index(faces, objects.size());
  const TofOptions& o = options_.tof;
  const int width = view.camera.width;
  const int height = view.camera.height;
  const int s2 = view.samples * view.samples;
  depth.create(height, width, CV_16UC1);
  amplitude.create(height, width, CV_16UC1);
  const Transform T_bin_cam = view.T_cam_bin.inverse();
  const Eigen::Matrix3f r_bc = T_bin_cam.linear().cast<float>();
  const Eigen::Vector3f t_bc = T_bin_cam.translation().cast<float>();
  const float half_l = static_cast<float>(bin_.size.x() / 2.0);
  const float half_w = static_cast<float>(bin_.size.y() / 2.0);
  const float wall_h = static_cast<float>(bin_.size.z());
  const double unit = options_.tof.amplitude_counts;
  const double depth_unit = 0.001;
  cv::parallel_for_(cv::Range(0, kStripes), [&](const cv::Range& range) {
    for (int stripe = range.start; stripe < range.end; ++stripe) {
      cv::RNG rng(mix(noise_seed, 1000 + static_cast<std::uint64_t>(stripe)));
      for (int y = height * stripe / kStripes; y < height * (stripe + 1) / kStripes; ++y) {
        std::uint16_t* d_row = depth.ptr<std::uint16_t>(y);
        std::uint16_t* a_row = amplitude.ptr<std::uint16_t>(y);
        for (int x = 0; x < width; ++x) {
          const std::size_t pixel = static_cast<std::size_t>(y) * width + x;
          double sum_a = 0.0;
          double sum_ar = 0.0;
          double glossy_a = 0.0;
          bool saturated = false;
          for (int k = 0; k < s2; ++k) {
            Hit h;
            if (!hit(faces, face_of_id, raster, view, view.rays[pixel * s2 + static_cast<std::size_t>(k)], h)) continue;
            const RenderObject& object = objects[static_cast<std::size_t>(h.face->object)];
            const Material& material = object.look->material;
            const cv::Vec3f albedo = albedo_at(h, *object.look);
            const float r = static_cast<float>(cv::norm(h.point));
            const float cos_incidence = std::max(0.0f, -h.face->n.dot(h.point) / r);
            // Near-infrared reflectance follows the visible albedo loosely; inks are brighter in NIR.
            const float ir = 0.1f + 0.9f * (0.114f * albedo[0] + 0.587f * albedo[1] + 0.299f * albedo[2]);
            float a = ir * cos_incidence / (r * r);
            if (material.ir_specular > 0.0f) {
              const float spec = material.ir_specular * std::pow(cos_incidence, material.ir_shininess) / (r * r);
              if (spec > static_cast<float>(o.saturation_amplitude)) saturated = true;
              a += spec;
            }
            double range_m = r;
            if (o.multipath_mm > 0.0) {
              // Light bounced off a nearby wall arrives late: a longer apparent range.
              const Eigen::Vector3f p = r_bc * Eigen::Vector3f(h.point[0], h.point[1], h.point[2]) + t_bc;
              if (std::abs(p.x()) < half_l && std::abs(p.y()) < half_w && p.z() < wall_h) {
                const float to_wall = std::min(half_l - std::abs(p.x()), half_w - std::abs(p.y()));
                range_m += o.multipath_mm * 0.001 * std::exp(-static_cast<double>(to_wall) / o.multipath_range_m);
              }
            }
            sum_a += static_cast<double>(a);
            sum_ar += static_cast<double>(a) * range_m;
            if (material.glossy) glossy_a += static_cast<double>(a);
          }
          const double mean_a = sum_a / s2;
          a_row[x] = cv::saturate_cast<std::uint16_t>(mean_a * unit * (1.0 + 0.02 * rng.gaussian(1.0)));
          d_row[x] = 0;
          if (mean_a < o.min_amplitude || mean_a > o.saturation_amplitude || saturated) continue;
          if (rng.uniform(0.0, 1.0) < o.random_dropout) continue;
          if (glossy_a > 0.5 * sum_a && rng.uniform(0.0, 1.0) < o.glossy_dropout) continue;
          // Mixed returns: the phase of the sum is the amplitude-weighted range (flying pixels at edges).
          const double range_m = sum_ar / sum_a;
          const double sigma =
              std::max(o.noise_floor_mm * 0.001, o.noise_percent_at_1m * 0.01 * std::sqrt(0.5 / mean_a));
          const double measured = range_m + o.bias_mm * 0.001 + sigma * rng.gaussian(1.0);
          const cv::Vec2f& centre = view.pixel_rays == nullptr ? view.rays[pixel] : view.pixel_rays[pixel];
          const double z =
              measured / std::sqrt(1.0 + static_cast<double>(centre[0] * centre[0] + centre[1] * centre[1]));
          d_row[x] = cv::saturate_cast<std::uint16_t>(std::lround(z / depth_unit));
        }
      }
    }
  });
}

FrameSet SceneRenderer::render(const std::vector<Box>& boxes, int frame_index, std::uint64_t stamp_ns) {
  const std::vector<RenderObject> all = objects(boxes);
  const std::uint64_t seed =
      mix(static_cast<std::uint64_t>(options_.scene.seed), static_cast<std::uint64_t>(frame_index));
  FrameSet frames;
  frames.rgb.bgr = shade_rgb(all, rgb_view_, seed);
  frames.rgb.stamp_ns = stamp_ns;
  measure_tof(all, tof_view_, seed ^ 0x5A5A5A5AULL, frames.depth.depth, frames.depth.amplitude);
  // The ToF exposure ends a few milliseconds after the colour frame's.
  frames.depth.stamp_ns = stamp_ns == 0 ? 0 : stamp_ns + 4'000'000;
  frames.depth.depth_unit_m = 0.001;
  return frames;
}

DepthFrame SceneRenderer::measure_depth(const std::vector<Box>& boxes, int frame_index, int repeat,
                                        std::uint64_t stamp_ns) {
  const std::uint64_t seed =
      mix(static_cast<std::uint64_t>(options_.scene.seed), static_cast<std::uint64_t>(frame_index));
  DepthFrame frame;
  measure_tof(objects(boxes), tof_view_, mix(seed ^ 0x5A5A5A5AULL, static_cast<std::uint64_t>(repeat)), frame.depth,
              frame.amplitude);
  frame.stamp_ns = stamp_ns;
  frame.depth_unit_m = 0.001;
  return frame;
}

std::map<int, double> SceneRenderer::visible_top_fractions(const std::vector<Box>& boxes) {
  const std::vector<RenderObject> all = objects(boxes);
  const View& view = tof_view_;
  const IdRaster raster = rasterize(all, view);
  std::map<int, double> fractions;
  for (std::size_t o = scenery_.size(); o < all.size(); ++o) {
    const Box& box = all[o].box;
    if (box.kind != BoxKind::box && box.kind != BoxKind::plate) continue;
    const Eigen::Matrix3d r = box.T_bin_box.linear();
    int axis = 0;
    for (int i = 1; i < 3; ++i)
      if (std::abs(r(2, i)) > std::abs(r(2, axis))) axis = i;
    const int face = 2 * axis + (r(2, axis) >= 0.0 ? 0 : 1);
    const double sign = face % 2 == 0 ? 1.0 : -1.0;
    const Eigen::Vector3d normal = sign * r.col(axis);
    const Eigen::Vector3d centre = box.T_bin_box.translation() + normal * (box.size[axis] / 2.0);
    const Eigen::Vector3d u = r.col(face_u_axis(face));
    const Eigen::Vector3d v = r.col(face_v_axis(face));
    const double hu = box.size[face_u_axis(face)] / 2.0;
    const double hv = box.size[face_v_axis(face)] / 2.0;
    const int nu = std::max(5, static_cast<int>(2.0 * hu / 0.004));
    const int nv = std::max(5, static_cast<int>(2.0 * hv / 0.004));
    int seen = 0;
    for (int i = 0; i < nu; ++i) {
      for (int j = 0; j < nv; ++j) {
        const Eigen::Vector3d p =
            centre + u * (hu * (2.0 * (i + 0.5) / nu - 1.0)) + v * (hv * (2.0 * (j + 0.5) / nv - 1.0));
        const Eigen::Vector3d pc = view.T_cam_bin * p;
        if (pc.z() <= 0.0) continue;
        const Eigen::Vector2d pixel = view.camera.project(pc);
        if (pixel.x() < -0.5 || pixel.y() < -0.5 || pixel.x() > view.camera.width - 0.5 ||
            pixel.y() > view.camera.height - 0.5) {
          continue;
        }
        const int px = static_cast<int>(std::lround(view.fx * pc.x() / pc.z() + view.cx));
        const int py = static_cast<int>(std::lround(view.fy * pc.y() / pc.z() + view.cy));
        if (px < 0 || py < 0 || px >= view.raster_width || py >= view.raster_height) continue;
        if (raster.ids.at<int>(py, px) == static_cast<int>(o) * 6 + face) ++seen;
      }
    }
    fractions[box.id] = static_cast<double>(seen) / (nu * nv);
  }
  return fractions;
}

cv::Mat SceneRenderer::render_barcode_view(const Box& box, int frame_index) {
  const auto look = look_of(box);
  int labelled = -1;
  for (int face : {0, 1, 2, 3, 4}) {
    if (look->faces[static_cast<std::size_t>(face)].label && (labelled < 0 || labelled == 4)) labelled = face;
  }
  if (labelled < 0) return {};
  // The box alone at the origin; the scanner 0.3 m in front of the labelled face, box z up in the image.
  RenderObject object{box, look};
  object.box.T_bin_box = Transform::Identity();
  const int axis = labelled / 2;
  const Eigen::Vector3d normal = (labelled % 2 == 0 ? 1.0 : -1.0) * Eigen::Vector3d::Unit(axis);
  constexpr double kDistanceM = 0.30;
  const Eigen::Vector3d eye = normal * (box.size[axis] / 2.0 + kDistanceM);
  const Eigen::Vector3d up = axis == 2 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
  Eigen::Matrix3d r_bin_cam;
  r_bin_cam.col(2) = -normal;
  r_bin_cam.col(1) = -up;
  r_bin_cam.col(0) = r_bin_cam.col(1).cross(r_bin_cam.col(2));
  Transform T_bin_cam = Transform::Identity();
  T_bin_cam.linear() = r_bin_cam;
  T_bin_cam.translation() = eye;
  // A 1280 x 960 camera with a 40 deg field, widened (the same lens, more pixels) where the labelled
  // face with a 15 mm margin is larger than its field at the face: a scanner is chosen to see the
  // largest face whole, and a label near the end of a long box lies outside a narrower view.
  constexpr int kLeastWidth = 1280, kLeastHeight = 960;
  constexpr double kLeastHfovDeg = 40.0, kMarginM = 0.015;
  const double fx = (kLeastWidth / 2.0) / std::tan(deg_to_rad(kLeastHfovDeg) / 2.0);
  const auto pixels_for = [&](const Eigen::Vector3d& direction, int least) {
    const double half = std::abs(direction.dot(box.size)) / 2.0 + kMarginM;
    return std::max(least, 2 * static_cast<int>(std::ceil(fx * half / kDistanceM)));
  };
  const int width = pixels_for(r_bin_cam.col(0), kLeastWidth);
  const int height = pixels_for(r_bin_cam.col(1), kLeastHeight);
  const double hfov_deg = rad_to_deg(2.0 * std::atan((width / 2.0) / fx));
  const View view = make_view(pinhole(width, height, hfov_deg, 0.0, {}), T_bin_cam.inverse(), 1);
  const cv::Mat colour =
      shade_rgb({object}, view, mix(static_cast<std::uint64_t>(options_.scene.seed), 777 + frame_index));
  cv::Mat grey;
  cv::cvtColor(colour, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

}  // namespace binpick::sim
