#include "appearance.hpp"

#include <algorithm>
#include <cmath>

#include "scene.hpp"
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/imgproc.hpp>

#include "binpick/sim/barcode.hpp"

namespace binpick::sim {

namespace {

constexpr double kTexelsPerMetre = 1000.0;  // 1 px/mm: print detail; labels carry their own resolution
constexpr int kLabelPixelsPerModule = 6;
constexpr double kLabelMargin = 0.006;
constexpr double kBarHeightModules = 34.0;

double face_extent(const Box& box, int face, bool along_u) {
  return box.size[along_u ? face_u_axis(face) : face_v_axis(face)];
}

std::vector<bool> modules_of(const Box& box) {
  return box.symbology == Symbology::ean13 ? encode_ean13(box.barcode) : encode_code128(box.barcode);
}

// Label size in metres (along the bars' normal, along the bars).
cv::Size2d label_size(const Box& box, const SceneOptions& options) {
  const cv::Size modules = barcode_label_size(modules_of(box).size(), 1, kBarHeightModules);
  const double module = options.barcode_module_mm / 1000.0;
  return {modules.width * module, modules.height * module};
}

std::optional<bool> label_fit(const Box& box, int face, const cv::Size2d& size) {
  const double u = face_extent(box, face, true);
  const double v = face_extent(box, face, false);
  if (size.width + 2 * kLabelMargin <= u && size.height + 2 * kLabelMargin <= v) return false;
  if (size.width + 2 * kLabelMargin <= v && size.height + 2 * kLabelMargin <= u) return true;
  return std::nullopt;
}

cv::Mat cardboard(cv::RNG& rng, int cols, int rows, const cv::Vec3f& base) {
  // Low-frequency mottling plus fibre noise, on a slightly varied base colour.
  cv::Mat small(4, 4, CV_32FC3);
  rng.fill(small, cv::RNG::NORMAL, 0.0, 0.025);
  cv::Mat mottle;
  cv::resize(small, mottle, cv::Size(cols, rows), 0, 0, cv::INTER_CUBIC);
  cv::Mat fibre(rows, cols, CV_32FC1);
  rng.fill(fibre, cv::RNG::NORMAL, 0.0, 0.02);
  cv::Mat fibre3;
  cv::merge(std::vector<cv::Mat>{fibre, fibre, fibre}, fibre3);
  cv::Mat texture(rows, cols, CV_32FC3, cv::Scalar(base[0], base[1], base[2]));
  texture += mottle + fibre3;
  return texture;
}

cv::Scalar random_ink(cv::RNG& rng) {
  static const cv::Scalar kInks[] = {{0.15, 0.15, 0.75}, {0.7, 0.35, 0.1}, {0.1, 0.55, 0.15}, {0.08, 0.08, 0.08},
                                     {0.1, 0.75, 0.9},   {0.6, 0.1, 0.55}, {0.9, 0.9, 0.92},  {0.2, 0.3, 0.85}};
  return kInks[rng.uniform(0, 8)];
}

void dense_print(cv::Mat& texture, cv::RNG& rng) {
  const int cols = texture.cols;
  const int rows = texture.rows;
  const int blocks = 4 + rng.uniform(0, 6);
  for (int i = 0; i < blocks; ++i) {
    const cv::Point a(rng.uniform(0, cols), rng.uniform(0, rows));
    const cv::Point b(a.x + rng.uniform(cols / 8 + 1, cols / 2 + 2), a.y + rng.uniform(rows / 8 + 1, rows / 2 + 2));
    cv::rectangle(texture, a, b, random_ink(rng), cv::FILLED);
  }
  for (int i = 0; i < 3; ++i) {
    cv::circle(texture, {rng.uniform(0, cols), rng.uniform(0, rows)}, rng.uniform(5, std::max(6, cols / 4)),
               random_ink(rng), cv::FILLED, cv::LINE_AA);
  }
  static const char* kWords[] = {"FRAGILE", "THIS SIDE UP", "EXPRESS", "ORGANIC",  "NEW",
                                 "500 g",   "MADE IN EU",   "Cereal",  "KEEP DRY", "24 x 330 ml"};
  const int lines = 3 + rng.uniform(0, 5);
  for (int i = 0; i < lines; ++i) {
    const double scale = 0.3 + rng.uniform(0.0, 1.0) * std::max(0.3, cols / 250.0);
    cv::putText(texture, kWords[rng.uniform(0, 10)],
                {rng.uniform(0, std::max(1, cols / 2)), rng.uniform(10, rows + 10)}, cv::FONT_HERSHEY_SIMPLEX, scale,
                random_ink(rng), 1 + static_cast<int>(scale), cv::LINE_AA);
  }
}

}  // namespace

std::vector<int> barcode_faces(const Box& box, const SceneOptions& options) {
  std::vector<int> faces;
  if (box.barcode.empty() || box.kind != BoxKind::box) return faces;
  const cv::Size2d size = label_size(box, options);
  if (label_fit(box, 4, size)) faces.push_back(4);
  // The larger of the +x and +y sides; the other if only that one fits.
  const int first = box.size.y() * box.size.z() >= box.size.x() * box.size.z() ? 0 : 2;
  for (int side : {first, 2 - first}) {
    if (label_fit(box, side, size)) {
      faces.push_back(side);
      break;
    }
  }
  return faces;
}

std::shared_ptr<const Appearance> make_appearance(const Box& box, const SceneOptions& options) {
  auto look = std::make_shared<Appearance>();
  cv::RNG rng(box.appearance_seed | 1u);
  if (box.kind == BoxKind::plate) {
    for (int face = 0; face < 6; ++face) {
      look->faces[static_cast<std::size_t>(face)].albedo = cv::Mat(2, 2, CV_32FC3, cv::Scalar(0.78, 0.78, 0.76));
    }
    return look;
  }
  if (box.kind == BoxKind::fixture) {
    return make_plain_appearance({0.25f, 0.25f, 0.27f}, box.appearance_seed, 0.1f);
  }
  if (box.kind == BoxKind::charuco) {
    for (int face = 0; face < 6; ++face) {
      look->faces[static_cast<std::size_t>(face)].albedo = cv::Mat(2, 2, CV_32FC3, cv::Scalar(0.9, 0.9, 0.9));
    }
    const int squares_x = options.charuco_squares_x;
    const int squares_y = options.charuco_squares_y;
    const auto dictionary = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_5X5_100);
    const auto board = cv::aruco::CharucoBoard::create(squares_x, squares_y, options.charuco_square_mm / 1000.0,
                                                       options.charuco_marker_mm / 1000.0, dictionary);
    // Texture at 5 px/mm over the board area; the 10 mm white margin is part of the face.
    const double px_per_m = 5000.0;
    const int margin = static_cast<int>(0.010 * px_per_m);
    cv::Mat drawn;
    board->draw(cv::Size(static_cast<int>(squares_x * options.charuco_square_mm * 5.0),
                         static_cast<int>(squares_y * options.charuco_square_mm * 5.0)),
                drawn, 0, 1);
    cv::Mat padded;
    cv::copyMakeBorder(drawn, padded, margin, margin, margin, margin, cv::BORDER_CONSTANT, cv::Scalar(255));
    // Face 4 is +z: u along box x (columns), v along box y (rows).
    cv::Mat grey;
    padded.convertTo(grey, CV_32F, 0.88 / 255.0, 0.04);
    cv::Mat colour;
    cv::merge(std::vector<cv::Mat>{grey, grey, grey}, colour);
    look->faces[4].albedo = colour;
    return look;
  }

  const cv::Vec3f base(static_cast<float>(0.36 + rng.uniform(-0.04, 0.04)),
                       static_cast<float>(0.52 + rng.uniform(-0.05, 0.05)),
                       static_cast<float>(0.68 + rng.uniform(-0.05, 0.05)));
  for (int face = 0; face < 6; ++face) {
    FaceLook& f = look->faces[static_cast<std::size_t>(face)];
    if (face == 5) {  // the underside is never seen
      f.albedo = cv::Mat(2, 2, CV_32FC3, cv::Scalar(base[0], base[1], base[2]));
      continue;
    }
    const int cols = std::max(2, static_cast<int>(face_extent(box, face, true) * kTexelsPerMetre));
    const int rows = std::max(2, static_cast<int>(face_extent(box, face, false) * kTexelsPerMetre));
    f.albedo = cardboard(rng, cols, rows, base);
    if (box.surface == Surface::high || box.surface == Surface::glossy) dense_print(f.albedo, rng);
    if (box.surface == Surface::minimal && face == 4) {
      // Packing tape along the long side of the top, over the flaps' seam.
      const bool along_u = cols >= rows;
      const int tape = static_cast<int>(0.048 * kTexelsPerMetre);
      const cv::Rect strip =
          along_u ? cv::Rect(0, rows / 2 - tape / 2, cols, tape) : cv::Rect(cols / 2 - tape / 2, 0, tape, rows);
      cv::Mat roi = f.albedo(strip & cv::Rect(0, 0, cols, rows));
      roi = roi * 0.75 + cv::Scalar(0.2, 0.22, 0.24);
    }
  }
  if (box.surface == Surface::glossy) {
    look->material = {0.5f, 90.0f, 2.0f, 300.0f, true};
  } else if (box.surface == Surface::high) {
    look->material = {0.08f, 12.0f, 0.0f, 60.0f, false};
  }

  const std::vector<int> faces = barcode_faces(box, options);
  if (!faces.empty()) {
    const cv::Mat grey = draw_barcode_label(modules_of(box), box.barcode, kLabelPixelsPerModule, kBarHeightModules);
    const double metres_per_pixel = options.barcode_module_mm / 1000.0 / kLabelPixelsPerModule;
    const cv::Size2d size = label_size(box, options);
    for (int face : faces) {
      Label label;
      label.grey = grey;
      label.turned = *label_fit(box, face, size);
      label.width = (label.turned ? grey.rows : grey.cols) * metres_per_pixel;
      label.height = (label.turned ? grey.cols : grey.rows) * metres_per_pixel;
      const double room_u = face_extent(box, face, true) / 2.0 - label.width / 2.0 - kLabelMargin;
      const double room_v = face_extent(box, face, false) / 2.0 - label.height / 2.0 - kLabelMargin;
      label.u0 = rng.uniform(-room_u, room_u) - label.width / 2.0;
      label.v0 = rng.uniform(-room_v, room_v) - label.height / 2.0;
      label.on_paper = box.surface != Surface::none;
      look->faces[static_cast<std::size_t>(face)].label = label;
    }
  }
  return look;
}

std::shared_ptr<const Appearance> make_plain_appearance(const cv::Vec3f& bgr, std::uint32_t seed, float specular) {
  auto look = std::make_shared<Appearance>();
  cv::RNG rng(seed | 1u);
  for (FaceLook& face : look->faces) face.albedo = cardboard(rng, 16, 16, bgr);
  look->material.specular = specular;
  look->material.shininess = 20.0f;
  return look;
}

}  // namespace binpick::sim
