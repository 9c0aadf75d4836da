#pragma once
// Settings of the virtual cell: the scene, the two sensors, the judge and the
// calibration error to inject. Defaults describe the paper's cell: a
// 600x400x250 mm bin, the cameras 1.2 m above its floor.

#include <string>
#include <vector>

#include "binpick/core/schema.hpp"

namespace binpick::sim {

/// What is in the bin.
struct SceneOptions {
  std::string arrangement = "cluttered";  ///< single | adjacent | stacked | tilted | cluttered | plate
  int boxes = 10;                         ///< number of boxes (the arrangement may place fewer when the bin is full)
  int seed = 1;                           ///< the scene and the sensor noise follow from it
  std::string surface = "mixed";          ///< none | minimal | high | glossy | mixed (random per box)
  bool barcodes = true;                   ///< print a barcode on the top and one side of each box that fits one
  double barcode_module_mm = 0.75;        ///< narrow bar width of the printed barcodes
  std::vector<double> min_box_mm = {75.0, 50.0, 20.0};     ///< smallest length, width, height
  std::vector<double> max_box_mm = {400.0, 300.0, 200.0};  ///< largest length, width, height
  int max_layers = 3;                                      ///< cluttered: layers of boxes at most
  double friction = 0.5;            ///< static friction of cardboard on cardboard and on the bin (tilted boxes)
  double plate_tilt_deg = 20.0;     ///< plate: tilt of the verification plate about x and y
  int plate_orientation = -1;       ///< plate: 0..8 picks one of the 3x3 tilt combinations; -1 follows the seed
  bool charuco = false;             ///< lay a ChArUco calibration board on the bin floor
  int charuco_squares_x = 7;        ///< chessboard squares along the board x
  int charuco_squares_y = 5;        ///< chessboard squares along the board y
  double charuco_square_mm = 40.0;  ///< edge of a chessboard square
  double charuco_marker_mm = 30.0;  ///< edge of an ArUco marker (DICT_5X5_100)

  template <class V>
  void describe(V& v) {
    v.field("arrangement", arrangement,
            "Scene: single, adjacent (same size, 0-3 mm gaps), stacked (small on large), "
            "tilted (leaning 10-45 deg on a neighbour or a wall), cluttered (2-3 layers) or plate (the verification "
            "plate).",
            schema::one_of({"single", "adjacent", "stacked", "tilted", "cluttered", "plate"}));
    v.field("boxes", boxes, "Number of boxes; a full bin may take fewer.", schema::range(1, 25));
    v.field("seed", seed, "Seed of the scene and of the sensor noise.", schema::at_least(0));
    v.field("surface", surface,
            "Box surfaces: none (plain cardboard), minimal (label, tape), high (dense print), "
            "glossy (shrink-wrap) or mixed.",
            schema::one_of({"none", "minimal", "high", "glossy", "mixed"}));
    v.field("barcodes", barcodes, "Print an EAN-13 or Code 128 barcode on the top and one side of each box.");
    v.field("barcode_module_mm", barcode_module_mm, "Narrow bar width of printed barcodes (mm).",
            schema::range(0.2, 3.0));
    v.field("min_box_mm", min_box_mm, "Smallest box: length, width, height (mm).", schema::length(3));
    v.field("max_box_mm", max_box_mm, "Largest box: length, width, height (mm).", schema::length(3));
    v.field("max_layers", max_layers, "Cluttered scenes: layers of boxes at most.", schema::range(1, 3));
    v.field("friction", friction, "Static friction coefficient that must hold a leaning box.", schema::range(0.1, 1.5));
    v.field("plate_tilt_deg", plate_tilt_deg, "Tilt of the verification plate about x and y (deg).",
            schema::range(0.0, 45.0));
    v.field("plate_orientation", plate_orientation,
            "Plate orientation 0..8 (3x3 tilts about x and y); -1 follows "
            "the seed.",
            schema::range(-1, 8));
    v.field("charuco", charuco, "Lay a ChArUco calibration board (DICT_5X5_100) on the bin floor.");
    v.field("charuco_squares_x", charuco_squares_x, "ChArUco squares along x.", schema::range(3, 20));
    v.field("charuco_squares_y", charuco_squares_y, "ChArUco squares along y.", schema::range(3, 20));
    v.field("charuco_square_mm", charuco_square_mm, "ChArUco square edge (mm).", schema::range(5.0, 200.0));
    v.field("charuco_marker_mm", charuco_marker_mm, "ChArUco marker edge (mm), smaller than a square.",
            schema::range(3.0, 190.0));
  }
};

/// Where the bin and the sensors are, and the sensors' optics.
struct RigOptions {
  std::vector<double> bin_floor_in_base_m = {0.55, 0.0, -0.15};  ///< inner floor centre of the bin in the base frame
  double bin_yaw_deg = 0.0;                                      ///< bin x axis against base x
  std::vector<double> bin_size_m = {0.600, 0.400, 0.250};        ///< inner length, width, wall height
  double camera_height_m = 1.2;                                  ///< optical centres above the bin floor
  std::vector<double> rgb_offset_m = {0.035, 0.0};   ///< RGB camera from the point above the bin centre (bin x, y)
  std::vector<double> tof_offset_m = {-0.035, 0.0};  ///< ToF sensor from the point above the bin centre (bin x, y)
  int rgb_width = 2048;
  int rgb_height = 1536;
  double rgb_hfov_deg = 42.0;  ///< horizontal field of view of the colour camera
  std::vector<double> rgb_dist = {-0.06, 0.02, 0.0004, -0.0003, 0.0};  ///< OpenCV k1, k2, p1, p2, k3
  int tof_width = 224;
  int tof_height = 172;
  double tof_hfov_deg = 62.0;  ///< pmd pico flexx: 62 x 45 deg
  double tof_vfov_deg = 45.0;
  std::vector<double> tof_dist = {0.04, -0.02, 0.0, 0.0, 0.0};

  template <class V>
  void describe(V& v) {
    v.field("bin_floor_in_base_m", bin_floor_in_base_m, "Centre of the bin's inner floor in the robot base frame (m).",
            schema::length(3));
    v.field("bin_yaw_deg", bin_yaw_deg, "Bin x axis against base x (deg).", schema::range(-180.0, 180.0));
    v.field("bin_size_m", bin_size_m, "Inner length, width and wall height of the bin (m).", schema::length(3));
    v.field("camera_height_m", camera_height_m, "Optical centres above the bin floor (m).", schema::range(0.5, 3.0));
    v.field("rgb_offset_m", rgb_offset_m, "RGB camera offset from the point above the bin centre, along bin x, y (m).",
            schema::length(2));
    v.field("tof_offset_m", tof_offset_m, "ToF sensor offset from the point above the bin centre, along bin x, y (m).",
            schema::length(2));
    v.field("rgb_width", rgb_width, "Colour image width (px).", schema::range(64, 8192));
    v.field("rgb_height", rgb_height, "Colour image height (px).", schema::range(48, 8192));
    v.field("rgb_hfov_deg", rgb_hfov_deg, "Colour camera horizontal field of view (deg).", schema::range(10.0, 120.0));
    v.field("rgb_dist", rgb_dist, "Colour lens distortion k1, k2, p1, p2, k3 (OpenCV).", schema::length(5));
    v.field("tof_width", tof_width, "ToF image width (px).", schema::range(16, 2048));
    v.field("tof_height", tof_height, "ToF image height (px).", schema::range(16, 2048));
    v.field("tof_hfov_deg", tof_hfov_deg, "ToF horizontal field of view (deg).", schema::range(10.0, 120.0));
    v.field("tof_vfov_deg", tof_vfov_deg, "ToF vertical field of view (deg).", schema::range(10.0, 120.0));
    v.field("tof_dist", tof_dist, "ToF lens distortion k1, k2, p1, p2, k3 (OpenCV).", schema::length(5));
  }
};

/// The ToF measurement model (docs/simulator.md). Amplitudes are relative to
/// a white (albedo 1) target at 1 m facing the sensor.
struct TofOptions {
  double noise_percent_at_1m = 1.0;   ///< depth noise (1 sigma) on an albedo-0.5 target at 1 m, % of distance
  double noise_floor_mm = 1.0;        ///< noise that remains on bright close targets (mm)
  double min_amplitude = 0.06;        ///< relative amplitude below which a pixel reads 0 (dark, grazing)
  double saturation_amplitude = 1.6;  ///< relative amplitude above which a pixel saturates and reads 0
  double random_dropout = 0.002;      ///< share of pixels lost at random
  double glossy_dropout = 0.15;       ///< share of pixels lost on glossy surfaces at any angle
  int supersampling = 3;              ///< sub-rays per pixel side; mixed returns make the flying pixels
  double multipath_mm = 4.0;          ///< extra path near the bin walls (mm at the wall); 0 turns it off
  double multipath_range_m = 0.05;    ///< decay length of the multipath bias away from a wall (m)
  double amplitude_counts = 1000.0;   ///< amplitude.png counts of the reference target
  double bias_mm = 0.0;               ///< constant range offset (mm), a mis-calibrated sensor

  template <class V>
  void describe(V& v) {
    v.field("noise_percent_at_1m", noise_percent_at_1m,
            "Depth noise (1 sigma) on an albedo-0.5 target at 1 m, in % "
            "of distance; grows as 1/sqrt(amplitude). pmd pico flexx datasheet: <= 1 %.",
            schema::range(0.0, 10.0));
    v.field("noise_floor_mm", noise_floor_mm, "Depth noise floor (mm).", schema::range(0.0, 50.0));
    v.field("min_amplitude", min_amplitude, "Relative amplitude below which a pixel is invalid (0).",
            schema::range(0.0, 1.0));
    v.field("saturation_amplitude", saturation_amplitude, "Relative amplitude above which a pixel saturates (0).",
            schema::range(0.1, 100.0));
    v.field("random_dropout", random_dropout, "Share of pixels lost at random.", schema::range(0.0, 1.0));
    v.field("glossy_dropout", glossy_dropout, "Share of pixels lost on glossy surfaces.", schema::range(0.0, 1.0));
    v.field("supersampling", supersampling, "Sub-rays per pixel side (mixed returns = flying pixels).",
            schema::range(1, 6));
    v.field("multipath_mm", multipath_mm, "Multipath range bias at a bin wall (mm); 0 disables.",
            schema::range(0.0, 50.0));
    v.field("multipath_range_m", multipath_range_m, "Decay length of the multipath bias (m).",
            schema::range(0.001, 0.5));
    v.field("amplitude_counts", amplitude_counts, "amplitude.png counts of the reference target.",
            schema::range(1.0, 60000.0));
    v.field("bias_mm", bias_mm, "Constant range offset (mm).", schema::range(-50.0, 50.0));
  }
};

/// The colour camera's image formation.
struct RgbOptions {
  double ambient = 0.35;       ///< diffuse room light, share of full exposure
  double ring_light = 0.65;    ///< light at the camera, Lambertian
  double exposure = 1.0;       ///< overall gain
  double read_noise = 1.5;     ///< sensor noise (8-bit counts, 1 sigma)
  double shot_noise = 0.06;    ///< shot noise variance per count of signal
  double blur_sigma_px = 0.6;  ///< optics and demosaicing blur
  bool bayer = false;          ///< deliver through a BG Bayer mosaic and demosaicing, as a GigE camera would
  double vignetting = 0.15;    ///< brightness lost at the image corners
  double edge_round_mm = 2.0;  ///< radius of the cartons' folded edges, shaded as rounded

  template <class V>
  void describe(V& v) {
    v.field("ambient", ambient, "Diffuse room light (share of exposure).", schema::range(0.0, 2.0));
    v.field("ring_light", ring_light, "Light at the camera (Lambertian).", schema::range(0.0, 2.0));
    v.field("exposure", exposure, "Overall gain.", schema::range(0.05, 5.0));
    v.field("read_noise", read_noise, "Read noise (8-bit counts, 1 sigma).", schema::range(0.0, 50.0));
    v.field("shot_noise", shot_noise, "Shot noise variance per count of signal.", schema::range(0.0, 5.0));
    v.field("blur_sigma_px", blur_sigma_px, "Optical blur (px, Gaussian sigma); 0 disables.", schema::range(0.0, 5.0));
    v.field("bayer", bayer, "Mosaic (BG) and demosaic the image as a GigE camera delivers it.");
    v.field("vignetting", vignetting, "Brightness lost at the corners (0..1).", schema::range(0.0, 0.9));
    v.field("edge_round_mm", edge_round_mm,
            "Radius of the boxes' edges: a carton's board folds round, not sharp, so its surface turns away from "
            "the light over the last millimetres to each edge and every edge shades darker; two boxes pressed "
            "together show a dark line between them even without a gap. Only the colour image: the ToF's 6.5 mm "
            "pixels keep sharp edges. 0 = sharp.",
            schema::range(0.0, 10.0));
  }
};

/// What makes a pick succeed, decided from ground truth.
struct JudgeOptions {
  double cup_diameter_mm = 30.0;      ///< the suction cup must lie fully on the top face
  double max_tilt_deg = 10.0;         ///< tool z against the face's inward normal
  double compliance_mm = 5.0;         ///< the gripper's spring travel: allowed height error
  double min_visible_fraction = 0.0;  ///< 0: a partly hidden face may still be picked if nothing rests on it

  template <class V>
  void describe(V& v) {
    v.field("cup_diameter_mm", cup_diameter_mm, "Suction cup diameter (mm); the cup must sit fully on the top face.",
            schema::range(5.0, 200.0));
    v.field("max_tilt_deg", max_tilt_deg, "Largest angle between tool z and the face's inward normal (deg).",
            schema::range(0.0, 45.0));
    v.field("compliance_mm", compliance_mm, "Gripper compliance: allowed height error (mm).", schema::range(0.0, 50.0));
    v.field("min_visible_fraction", min_visible_fraction, "Share of the top face that must be visible from above.",
            schema::range(0.0, 1.0));
  }
};

/// Calibration error to inject: the reported calibration differs from the
/// true one the frames are rendered with.
struct CalibrationErrorOptions {
  double translation_mm = 0.0;      ///< T_base_depth translation error (random direction)
  double rotation_deg = 0.0;        ///< T_base_depth rotation error (random axis)
  double rgb_translation_mm = 0.0;  ///< T_rgb_depth translation error
  double focal_percent = 0.0;       ///< error of both focal lengths (relative)
  int seed = 7;                     ///< the error's directions

  template <class V>
  void describe(V& v) {
    v.field("translation_mm", translation_mm, "Hand-eye translation error (mm).", schema::range(0.0, 100.0));
    v.field("rotation_deg", rotation_deg, "Hand-eye rotation error (deg).", schema::range(0.0, 20.0));
    v.field("rgb_translation_mm", rgb_translation_mm, "Depth-to-RGB translation error (mm).",
            schema::range(0.0, 100.0));
    v.field("focal_percent", focal_percent, "Focal length error of both cameras (%).", schema::range(0.0, 20.0));
    v.field("seed", seed, "Seed of the error's directions.", schema::at_least(0));
  }
};

struct SimOptions {
  SceneOptions scene;
  RigOptions rig;
  TofOptions tof;
  RgbOptions rgb;
  JudgeOptions judge;
  CalibrationErrorOptions calibration_error;

  template <class V>
  void describe(V& v) {
    v.section("scene", scene, "What is in the bin.");
    v.section("rig", rig, "The bin, the sensors' poses and optics.");
    v.section("tof", tof, "ToF depth measurement model.");
    v.section("rgb", rgb, "Colour image formation.");
    v.section("judge", judge, "Pick success criteria, from ground truth.");
    v.section("calibration_error", calibration_error, "Error injected into the reported calibration.");
  }
};

}  // namespace binpick::sim
