#pragma once
// The `fast` profile's stages: they work on the organized 224x172 depth grid
// with pixel neighbourhoods (no kd-tree, nothing quadratic), then take each
// face's centre and long side from the RGB outline back-projected onto the
// fitted plane (an RGB pixel is ~0.5 mm, a ToF pixel ~6.5 mm at 1.2 m).

#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "binpick/core/schema.hpp"
#include "binpick/core/types.hpp"
#include "binpick/vision/face.hpp"
#include "binpick/vision/fusion.hpp"
#include "binpick/vision/segmentation.hpp"

namespace binpick::vision {

/// The depth image cut to the bin: the ToF sees about three times the bin's area (the cell floor
/// around it), and every pixel stage after this one skips pixels without a reading.
struct BinCropOptions {
  bool enabled = true;
  double margin_m = 0.04;          ///< kept beyond the bin's inner walls, on the floor and at the rim
  bool no_growth_on_walls = true;  ///< points beyond the inner walls, below the rim, join no region

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("enabled", enabled,
            "Drop depth readings outside the bin's rectangle (in the depth image) before any other stage. "
            "Needs the bin in the calibration; without one the whole frame is used.");
    v.field("margin_m", margin_m,
            "Kept beyond the bin's inner walls, at floor and at rim height (m): the wall tops and a little of "
            "what lies around them.",
            schema::range(0.0, 0.5));
    v.field("no_growth_on_walls", no_growth_on_walls,
            "Points measured beyond the bin's inner walls and more than 10 mm below its rim (the walls' inner "
            "faces, the floor around the bin) join no region: a box pressed against a wall meets the wall's "
            "face at its own height, and its region grew over that strip and out of the bin. Needs the bin "
            "in the calibration.");
  }
};

class BinCrop {
 public:
  /// The rectangle is computed once from the bin and the depth camera; no bin: the whole frame.
  BinCrop(const BinCropOptions& options, const CellCalibration& calibration);
  /// The depth pixels kept (the whole frame when disabled or without a bin).
  const cv::Rect& roi() const { return roi_; }
  /// Zeroes CV_32FC1 metres outside roi(); returns how many readings were dropped.
  int apply(cv::Mat& depth_m) const;
  /// Sets the normal of every point of `cloud` beyond the bin's inner walls and below its rim to NaN,
  /// so that no region grows over it (no_growth_on_walls); returns how many were set.
  int exclude_walls(const OrganizedCloud& cloud, std::vector<Eigen::Vector3f>& normals) const;

 private:
  cv::Rect roi_;
  bool whole_frame_ = true;
  bool exclude_walls_ = false;
  Eigen::Matrix3f bin_rotation_ = Eigen::Matrix3f::Identity();  ///< base -> bin
  Eigen::Vector3f bin_translation_ = Eigen::Vector3f::Zero();
  Eigen::Vector3f bin_size_ = Eigen::Vector3f::Zero();
};

/// Edge-preserving smoothing of the depth image (bilateral), against ToF noise.
struct DepthSmoothingOptions {
  bool enabled = true;
  int diameter_px = 7;
  double sigma_depth_m = 0.03;  ///< depth differences well beyond this are edges and are kept (ToF noise ~1 %)
  double noise_factor = 1.8;    ///< sigma_depth = this times the frame's depth noise, at most sigma_depth_m (0 = fixed)
  double sigma_space_px = 2.5;

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("enabled", enabled, "Smooth the depth image before normals and planes.");
    v.field("diameter_px", diameter_px, "Filter window (pixels).", schema::range(3, 15));
    v.field("sigma_depth_m", sigma_depth_m,
            "Depth differences well beyond this are edges and are kept (m); with noise_factor, the most it is.",
            schema::range(0.0005, 0.1));
    v.field("noise_factor", noise_factor,
            "The depth sigma follows the frame's own noise (estimated from second differences along the rows): "
            "this many times it, at most sigma_depth_m, at least 3 mm. A single ToF frame (~13 mm at the bin) "
            "gets about 24 mm; a capture averaging 4 frames (~7 mm) gets 13 mm, which keeps the 20 mm step of a "
            "thin box lying on another (at 2.25, 16 mm, some still merged). 0: sigma_depth_m always.",
            schema::range(0.0, 10.0));
    v.field("sigma_space_px", sigma_space_px, "Spatial sigma (pixels).", schema::range(0.3, 10.0));
  }
};

/// The depth noise (1 sigma, m) of a CV_32FC1 metres image: the robust spread of the second
/// difference along the rows over pixels with readings, steps of 5 cm and more left out
/// (edges). 0 when too few pixels have readings.
double estimate_depth_noise_m(const cv::Mat& depth_m);

class DepthSmoother {
 public:
  explicit DepthSmoother(const DepthSmoothingOptions& options) : options_(options) {}
  /// Smooths CV_32FC1 metres; pixels without a reading stay 0.
  cv::Mat smooth(const cv::Mat& depth_m) const { return smooth(depth_m, sigma_depth_for(depth_m)); }
  /// The same with the depth sigma given, for a part of a frame whose sigma the whole frame gave.
  cv::Mat smooth(const cv::Mat& depth_m, double sigma_depth_m) const;
  /// The depth sigma smooth() uses on this frame.
  double sigma_depth_for(const cv::Mat& depth_m) const {
    return sigma_depth_for_noise(estimate_depth_noise_m(depth_m));
  }
  /// The same for a frame whose noise (estimate_depth_noise_m) is known.
  double sigma_depth_for_noise(double noise_m) const;

 private:
  DepthSmoothingOptions options_;
};

/// Rebuilds a glossy face's saturated patch from the face around it.
///
/// Where a glossy top faces the sensor its specular return saturates the ToF
/// pixels, which then read no depth (but a saturated amplitude), often over
/// most of a small box's top: the box is not found and the box it lies on
/// looks covered. Off the specular direction the same face still reads well,
/// as a rim around the patch. The face is taken level with the bin floor, or
/// square to the ray through the patch's centre (a flat face's highlight is
/// centred where its normal points at the sensor), whichever its rim fits
/// closer, at the distance of its nearest rim pixels; a patch whose rim shows
/// that plane around it is filled from it.
struct SaturationFillOptions {
  bool enabled = true;
  double saturated_amplitude = 1500.0;  ///< amplitude counts at which a pixel without depth counts as saturated
  int min_patch_px = 6;                 ///< smaller saturated patches are left to the hole filler
  int rim_px = 2;                       ///< the rim: this many pixels around the patch
  double rim_tolerance_m = 0.012;       ///< rim pixels this near the face's plane (or 2.5 RMS) belong to it
  double min_rim_share = 0.25;          ///< share of the rim that must lie on the face
  int min_sectors = 5;                  ///< of 8 directions around the patch, how many the face's rim must cover
  double max_rms_m = 0.015;   ///< the face's rim must lie this near its plane (a single frame's noise is ~1 cm)
  bool nearest_level = true;  ///< fill at the rim's nearest level, not its median (a small face on a box)
  int margin_probe_px = 3;    ///< a nearest level on fewer sides is the face's margin if the depth drops this far out
  double min_margin_share = 0.8;       ///< share of that level's rim pixels beyond which the depth must drop
  int min_margin_sectors = 2;          ///< of 8 directions, how many the margin must cover
  double enclosed_margin_share = 0.5;  ///< the same share for a margin outside a patch round a box lying on it
  bool margin_alone = true;      ///< a patch whose rim holds no plane all round is filled from the face's own margin
  int min_higher_margin_px = 6;  ///< this many rim pixels well above the fill level are a glossy box's edge (0 = off)

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("enabled", enabled,
            "Fill saturated patches (no depth, saturated amplitude: glossy faces facing the sensor) from the plane "
            "of the face's rim around them. Needs the amplitude image (sensors.tof.amplitude).");
    v.field("saturated_amplitude", saturated_amplitude,
            "Amplitude (counts) at or above which a pixel without depth is saturated.", schema::range(1.0, 65535.0));
    v.field("min_patch_px", min_patch_px, "Saturated patches of fewer pixels are left to the hole filler.",
            schema::range(1, 10000));
    v.field("rim_px", rim_px, "Width of the rim read around a patch (pixels).", schema::range(1, 5));
    v.field("rim_tolerance_m", rim_tolerance_m,
            "Rim pixels this near the face's plane (square to the ray through the patch's centre, at the rim's "
            "median distance), or within 2.5 times their RMS if that is more, lie on the face (m).",
            schema::range(0.001, 0.1));
    v.field("min_rim_share", min_rim_share, "Share of the rim that must lie on the face.", schema::range(0.0, 1.0));
    v.field("min_sectors", min_sectors,
            "Of 8 directions around the patch, how many the face's rim must cover (a neighbour's face touches "
            "one side only).",
            schema::range(1, 8));
    v.field("max_rms_m", max_rms_m,
            "The face's rim must lie within this RMS of its plane (m); a face turned away from the sensor does "
            "not saturate, and its rim does not lie square to the ray.",
            schema::range(0.0005, 0.05));
    v.field("nearest_level", nearest_level,
            "Fill at the nearest level the rim holds in min_sectors directions and min_rim_share of its pixels "
            "(within rim_tolerance_m, or twice the frame's noise), not at the rim's median: around a small glossy "
            "face lying on a larger box the rim also sees the box below, and the median lies between the two.");
    v.field("margin_probe_px", margin_probe_px,
            "A nearest level held on fewer sides than min_sectors is still the face's when it is the face's own "
            "unsaturated margin: for min_margin_share of its rim pixels, the depth this many pixels further out "
            "from the patch lies beyond the level (or is missing). A thin glossy box lying on another, "
            "overhanging it, shows its margin where it overhangs and the box below elsewhere; a neighbour's "
            "edge goes on at its level. 0 = never.",
            schema::range(0, 20));
    v.field("min_margin_share", min_margin_share,
            "Share of the nearest level's rim pixels beyond which the depth must drop (margin_probe_px).",
            schema::range(0.0, 1.0));
    v.field("min_margin_sectors", min_margin_sectors,
            "Of 8 directions around the patch, how many the face's margin must cover (margin_probe_px).",
            schema::range(1, 8));
    v.field("enclosed_margin_share", enclosed_margin_share,
            "A level the patch runs round (most of its rim pixels on it inside the patch's convex hull) is a box "
            "lying on the glossy face, or a matte label on it: the face is filled at the lower level of the rim "
            "outside the patch instead where, for this share of that level's pixels, the depth drops "
            "margin_probe_px further out (the face's own margin). A label on a face saturated to its edges has "
            "the floor or a lower box outside, which goes on.",
            schema::range(0.0, 1.0));
    v.field("margin_alone", margin_alone,
            "A patch whose rim holds no plane all round (min_rim_share, min_sectors, max_rms_m) is still filled "
            "where the rim's nearest level is the face's own margin (min_margin_sectors, min_margin_share): a "
            "glossy box lying across another has the box below on some sides of its patch and the floor on the "
            "others. Unfilled, the patch left the box below looking free, and it was offered and failed (cell "
            "seed 136). The margin's pixels mix the top with what lies beyond it: a single frame's level can "
            "be 10 mm low (held-out seed 303), an averaged one's was 2 mm. Needs nearest_level.");
    v.field("min_higher_margin_px", min_higher_margin_px,
            "A glossy box lying on a glossy face can saturate to its edges: the rim holds the face below all round, "
            "and the box's own edge shows only as a few pixels mixing its top with the face, well above it (more "
            "than twice the level window). At least this many of them, on min_margin_sectors sides, with the "
            "depth dropping margin_probe_px beyond them (min_margin_share), make the patch that box's top, filled "
            "at the nearest of those pixels but one; otherwise the face below is filled in and offered though "
            "something lies on it (cell seed 99: 9 such pixels, the level 2 mm off). A taller neighbour's edge "
            "goes on beyond its pixels. 0 = never. Needs nearest_level.",
            schema::range(0, 1000));
  }
};

class SaturationFiller {
 public:
  /// `level_normal`: the bin floor's normal in the depth sensor's frame, when the bin is known.
  SaturationFiller(const SaturationFillOptions& options, const CameraIntrinsics& depth_intrinsics,
                   std::optional<Eigen::Vector3d> level_normal = std::nullopt)
      : options_(options), intrinsics_(depth_intrinsics), level_(std::move(level_normal)) {}
  /// Fills CV_32FC1 metres (depth along the optical axis) in place from CV_16UC1 amplitude;
  /// returns how many pixels were filled (0 without an amplitude image of the same size).
  int fill(cv::Mat& depth_m, const cv::Mat& amplitude) const;

 private:
  SaturationFillOptions options_;
  CameraIntrinsics intrinsics_;
  std::optional<Eigen::Vector3d> level_;
};

/// Fills dropouts (glossy spots, multipath) from agreeing neighbours, never across a depth edge.
struct HoleFillingOptions {
  bool enabled = true;
  int passes = 2;              ///< each pass grows the filled border by one pixel
  int min_neighbours = 4;      ///< of the 8 neighbours, how many must have a reading
  double max_spread_m = 0.01;  ///< the neighbours must agree within this (else it is an edge)

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("enabled", enabled, "Fill missing depth pixels from their neighbours.");
    v.field("passes", passes, "Fill passes; each reaches one pixel further into a hole.", schema::range(0, 10));
    v.field("min_neighbours", min_neighbours, "Of the 8 neighbours, how many must have a reading.",
            schema::range(1, 8));
    v.field("max_spread_m", max_spread_m, "Neighbours must agree within this, else the hole is on an edge (m).",
            schema::range(0.0005, 0.2));
  }
};

class HoleFiller {
 public:
  explicit HoleFiller(const HoleFillingOptions& options) : options_(options) {}
  /// Fills CV_32FC1 metres in place; returns how many pixels were filled.
  int fill(cv::Mat& depth_m) const;

 private:
  HoleFillingOptions options_;
};

/// Normals from pixel neighbourhoods (central differences on the grid, one-sided at edges).
struct OrganizedNormalsOptions {
  int step_px = 3;                 ///< half-width of the difference stencil
  double max_depth_jump_m = 0.02;  ///< a neighbour farther than this is across an edge
  bool smooth = true;              ///< average each normal with its continuous 3x3 neighbours

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("step_px", step_px, "Half-width of the central-difference stencil (pixels).", schema::range(1, 8));
    v.field("max_depth_jump_m", max_depth_jump_m, "A neighbour farther than this lies across a depth edge (m).",
            schema::range(0.001, 0.5));
    v.field("smooth", smooth, "Average each normal with its continuous 3x3 neighbours.");
  }
};

class OrganizedNormals {
 public:
  explicit OrganizedNormals(const OrganizedNormalsOptions& options) : options_(options) {}
  /// Unit normals in the base frame turned towards `viewpoint`; NaN where undefined. `noise_scale`
  /// (>= 1, growth_noise_scale) widens the depth jump for frames noisier than the options were set for.
  std::vector<Eigen::Vector3f> compute(const OrganizedCloud& cloud, const Eigen::Vector3d& viewpoint,
                                       double noise_scale = 1.0) const;

 private:
  OrganizedNormalsOptions options_;
};

/// Region growing over 4-neighbours: same normal, same plane, same RGB segment.
struct RegionGrowingOptions {
  double max_angle_deg = 20.0;           ///< normals of neighbours differ by less
  double max_plane_distance_m = 0.012;   ///< a neighbour lies this close to the pixel's tangent plane
  double max_region_distance_m = 0.008;  ///< and this close to the region's mean plane (0: off)
  int min_region_px = 12;                ///< smaller regions are dropped
  bool respect_segments = true;          ///< never join pixels of two different RGB segments
  double noise_reference_m = 0.014;      ///< noisier frames widen the limits above by sqrt(noise / this) (0: fixed)

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("max_angle_deg", max_angle_deg, "Largest normal angle between joined neighbours (deg).",
            schema::range(0.5, 60.0));
    v.field("max_plane_distance_m", max_plane_distance_m,
            "Largest distance of a neighbour from the pixel's tangent plane (m).", schema::range(0.0005, 0.1));
    v.field("max_region_distance_m", max_region_distance_m,
            "Largest distance of a joined pixel from the region's mean plane; stops growth over ramps of mixed "
            "pixels (m, 0 = off).",
            schema::range(0.0, 0.5));
    v.field("min_region_px", min_region_px, "Regions with fewer depth pixels are dropped.", schema::range(3, 100000));
    v.field("respect_segments", respect_segments,
            "Never join pixels that the RGB segmentation puts on different faces (splits adjacent boxes).");
    v.field("noise_reference_m", noise_reference_m,
            "The limits above (and normals.max_depth_jump_m) are set for frames of this depth noise (m, as the "
            "smoothing measures it: ~13.7 mm for single frames at 1 % at 1 m); a noisier frame widens them by the "
            "square root of the ratio, at most 2x (a 1.5 % sensor: 1.16x). Without it, small tops of a noisier "
            "sensor break up into fragments. 0 = fixed.",
            schema::range(0.0, 0.1));
  }
};

/// How much a frame of depth noise `noise_m` widens the region growing's limits (1 up to 2).
double growth_noise_scale(const RegionGrowingOptions& options, double noise_m);

/// Regions on the grid: pixel lists, largest first, and the region of each pixel.
struct Regions {
  std::vector<std::vector<int>> pixels;
  std::vector<int> id;  ///< per grid pixel: index into `pixels`, or -1
};

class RegionGrower {
 public:
  explicit RegionGrower(const RegionGrowingOptions& options) : options_(options) {}
  /// `noise_scale` (>= 1, growth_noise_scale) widens the limits for frames noisier than they were set for.
  Regions grow(const OrganizedCloud& cloud, const std::vector<Eigen::Vector3f>& normals,
               double noise_scale = 1.0) const;

 private:
  RegionGrowingOptions options_;
};

/// Fragments of one face (a parent split by the box lying on it, or by the
/// ToF shadow of it) are joined: regions that the RGB segmentation puts on the
/// same segment and whose planes agree become one region.
struct SegmentMergeOptions {
  bool enabled = true;
  int max_gap_px = 4;  ///< without RGB segments: fragments whose grid boxes are this close (nothing lower between)
  double min_occluder_height_m = 0.005;  ///< or whose gap is filled by something at least this much higher
  double min_label_share = 0.5;          ///< a region belongs to the segment most of its labelled pixels carry
  double max_angle_deg = 5.0;            ///< the fragments' planes are parallel within this
  double max_offset_m = 0.008;           ///< and one's centroid lies this close to the other's plane
  double level_tilt_deg = 10.0;          ///< or both lie this near the floor's plane and their heights agree
  double min_level_fill = 0.7;           ///< ...and together fill their minimum-area rectangle this well

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("enabled", enabled, "Join regions that lie on the same RGB segment and the same plane.");
    v.field("max_gap_px", max_gap_px,
            "Regions outside any RGB segment are joined when on one plane, their grid boxes are this close and "
            "nothing lower lies between their centres (else two boxes of one height would join).",
            schema::range(0, 50));
    v.field("min_label_share", min_label_share,
            "A region belongs to the segment that this share of its labelled pixels carries.", schema::range(0.0, 1.0));
    v.field("max_angle_deg", max_angle_deg, "Largest angle between the planes of joined regions (deg).",
            schema::range(0.0, 45.0));
    v.field("max_offset_m", max_offset_m, "Largest distance of one region's centroid from the other's plane (m).",
            schema::range(0.0, 0.1));
    v.field("level_tilt_deg", level_tilt_deg,
            "Two regions whose planes both lie within this of the bin floor's plane are joined when their centroids' "
            "heights above the floor agree within max_offset_m, whatever the angle between their planes: over dark "
            "print the ToF's weaker return doubles its noise, and a box's top broke into two regions whose planes "
            "stood 9 deg apart, the smaller one's tilt uncertain by that much (deg; 0 = planes compared only by "
            "max_angle_deg and max_offset_m).",
            schema::range(0.0, 45.0));
    v.field("min_level_fill", min_level_fill,
            "Two regions joined by their heights (level_tilt_deg) together fill their minimum-area rectangle on the "
            "grid at least this well: the two parts of one box's top make one rectangle (0.81 measured), two boxes "
            "of one height side by side, offset along their common side, do not (0.67: joined at 0.6, the seam "
            "split then cut them 11 mm off); equal boxes pressed together make a rectangle too, and the seam "
            "split cuts them.",
            schema::range(0.0, 1.0));
  }
};

/// Boxes of the same height standing side by side make one depth region; the
/// seam between them is a dark valley in the RGB image that runs straight
/// across the face. Print and tape are short, or step edges, not valleys
/// across the whole face. A face is cut where such a valley is found.
struct SeamSplitOptions {
  bool enabled = true;
  double min_valley = 18.0;           ///< grey levels the seam is darker than both sides
  double min_colour_valley = 50.0;    ///< or levels of one of B, G, R it is darker or brighter than both sides
  double valley_offset_m = 0.003;     ///< the sides are sampled this far from the seam
  double min_span_share = 0.65;       ///< share of the lines across the face on which the valley is seen
  double min_part_m = 0.05;           ///< each part must be at least this long
  int max_cuts = 6;                   ///< most cuts on the way from the face to any one part
  double max_slope_deg = 3.0;         ///< the seam may cross the face's axes this obliquely
  double pattern_window_m = 0.015;    ///< strong grey changes this near a seam candidate are counted
  int max_pattern_changes = 8;        ///< more than this (median line): a barcode or print pattern, not a seam
  double full_span_share = 0.9;       ///< a candidate seen on this share of the lines may have more changes:
  int full_span_changes = 12;         ///< up to this many (two printed boxes' seam runs across the whole face)
  double support_offset_m = 0.008;    ///< a colour line needs the face's depth points this far on both sides
  double max_light_rise = 25.0;       ///< a colour line more grey levels lighter than both sides is print
  double recheck_share = 0.6;         ///< a cut seen on fewer of the lines across its final side
  double recheck_dark_ratio = 0.6;    ///< and lighter than this share of its darker side's grey is print
  double recheck_light_share = 0.85;  ///< a cut seen on fewer of those lines
  double recheck_light_ratio = 0.9;   ///< and nearly as light as its darker side (this share of its grey) is print too

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("enabled", enabled, "Cut depth faces along RGB seams (boxes of equal height side by side).");
    v.field("min_valley", min_valley, "Grey levels a seam is darker than both its sides.", schema::range(1.0, 255.0));
    v.field("min_colour_valley", min_colour_valley,
            "Or levels of one colour channel (B, G or R) a seam is darker or brighter than both its sides: "
            "between two boxes pressed together the gap can show the floor, as bright as the boxes but of "
            "another hue. A tape's or a print's edge differs from one side only.",
            schema::range(1.0, 255.0));
    v.field("valley_offset_m", valley_offset_m, "The seam's sides are sampled this far from it (m).",
            schema::range(0.0005, 0.05));
    v.field("min_span_share", min_span_share,
            "Share of the lines across the face on which the seam must be seen: print running over the gap "
            "between two boxes (a dark patch, a label's edge) hides it from some lines. 0.6 cuts the L left of a "
            "box's top around a box lying on its corner, along that box's edge; 0.5 cuts single printed boxes.",
            schema::range(0.1, 1.0));
    v.field("min_part_m", min_part_m, "Each part of a cut face is at least this long (m).", schema::range(0.005, 1.0));
    v.field("max_cuts", max_cuts,
            "Most cuts on the way from a face to any one of its parts (each part of a cut is searched again): "
            "the strongest seam is cut first, so a face over a grid of pressed boxes (four by three in the "
            "adjacent sets) may need more cuts down to one box than the grid's halvings; 4 left 14 double "
            "faces over the adjacent sets that 6 cuts.",
            schema::range(0, 20));
    v.field("max_slope_deg", max_slope_deg,
            "A seam may cross the face's axes this obliquely: the axes of a face of several boxes come from its "
            "depth outline and are a degree or two off (deg).",
            schema::range(0.0, 10.0));
    v.field("pattern_window_m", pattern_window_m,
            "Along each sample line, the strong grey changes (min_valley or more from one millimetre to the "
            "next) within this distance either side of a seam candidate are counted (m).",
            schema::range(0.0, 0.1));
    v.field("max_pattern_changes", max_pattern_changes,
            "A seam candidate whose median line has more such changes than this lies in the bars of a barcode "
            "or a print pattern, not in the gap between two boxes (which has a few: into the gap and out of "
            "it), and is not cut.",
            schema::range(0, 1000));
    v.field("full_span_share", full_span_share,
            "A seam candidate seen on at least this share of the lines across the face may have up to "
            "full_span_changes strong changes near it: the seam between two printed boxes runs across the whole "
            "face with the print of both boxes beside it, where a print line on one box stops short of some lines.",
            schema::range(0.1, 1.0));
    v.field("full_span_changes", full_span_changes,
            "Most strong grey changes (median line) near a seam candidate seen on full_span_share of the lines "
            "with changes on both sides of it beyond its own (the print of two boxes; the last bar of a barcode "
            "or a print pattern has them on one side). The bars of a barcode have twenty and more.",
            schema::range(0, 1000));
    v.field("support_offset_m", support_offset_m,
            "A colour line (min_colour_valley) is a seam on a sample line only where the face's depth points lie "
            "this far on both sides of it (m, about a ToF pixel; 0 = not checked): the edge of a higher box lying "
            "over the face, its side seen as a band, has the face on one side only.",
            schema::range(0.0, 0.1));
    v.field("max_light_rise", max_light_rise,
            "A colour line (min_colour_valley) whose grey is more than this many levels lighter than both its "
            "sides is print (a white line, a light band's edge), not a seam: the gap between two boxes is lit "
            "less than the tops beside it; seams between pressed boxes measured up to 12-18 lighter (the floor "
            "through the gap). 255 = not checked.",
            schema::range(0.0, 255.0));
    v.field("recheck_share", recheck_share,
            "Once a face is cut, each cut between two parts is read again over their common side, end to end "
            "(31 lines across it, the line's slope searched within max_slope_deg): seen (min_valley or "
            "min_colour_valley within 2 mm) on fewer than this share of the lines and no darker than "
            "recheck_dark_ratio, the cut was print and the parts are joined again. The gap between two boxes "
            "runs along their whole common side (0.94-1.00 of the lines on most seams of the simulated adjacent "
            "sets, down to 0.68 where print runs along it), print inside one box rarely does (0.32-0.77): 0.8 "
            "stopped more print cuts on the sets it was measured on and lost seams on unseen ones, 0.6 none. "
            "A joined cut is searched no more, and the face is cut again without it: the seam it was taken for "
            "may run beside it. 0 = this rule off (with recheck_light_share 0 as well, never joined).",
            schema::range(0.0, 1.0));
    v.field("recheck_dark_ratio", recheck_dark_ratio,
            "Each line's grey over the grey 4-10 mm to that line's darker side, the lines' median of it at each "
            "distance, and its darkest within 1.5 mm of the cut: a gap between boxes is dark (0.15-0.52 there), "
            "a print edge is not (0.79-1.2; both measured on the lines' median grey, before each line was read "
            "over its own side). Black print running up to a seam on most of its lines made that median grey "
            "as dark as the gap; over their own sides, the lines with a light side still show the gap dark "
            "(0.98 before, 0.71 now, on fresh12 adjacent seed 1610). A cut read above this ratio and on fewer "
            "than recheck_share of the lines is joined again.",
            schema::range(0.0, 10.0));
    v.field("recheck_light_share", recheck_light_share,
            "A cut read again on fewer than this share of the lines is print too where it is lighter than "
            "recheck_light_ratio of its darker side: a line of another hue over most of one box (0.48-0.94 of "
            "the lines on the simulated cluttered sets' print cuts); the seams that light showed on 0.87 and "
            "more, except two cut at a print line 20 mm and more beside the seam (cut again without it, both "
            "are found). 0 = not checked.",
            schema::range(0.0, 1.0));
    v.field("recheck_light_ratio", recheck_light_ratio,
            "The darkness ratio (as for recheck_dark_ratio) above which a cut read on fewer than "
            "recheck_light_share of the lines is print: the gap between pressed boxes darkens the line "
            "between their rounded edges (0.1-0.7 on most seams, up to 0.82 below recheck_light_share), a hue "
            "line hardly does (0.82-1.12 on the print cuts; 0.95 stopped one print cut fewer there).",
            schema::range(0.0, 10.0));
  }
};

class SeamSplitter {
 public:
  SeamSplitter(const SeamSplitOptions& options, const CellCalibration& calibration);
  /// The face itself, or its parts when seams cross it; each part keeps the plane and the support inside it.
  std::vector<Face> split(const Face& face, const cv::Mat& bgr) const;

 private:
  /// A cut that was read again as print and joined: a line across the face in the base frame.
  struct PrintLine {
    Eigen::Vector3d middle;  ///< the middle of the parts' common side
    Eigen::Vector3d across;  ///< the unit direction across the cut, in the face's plane
    Eigen::Vector3d along;   ///< the unit direction along it
    double half_length = 0;  ///< half the common side's length (m)
  };

  /// The face cut at its seams, no seam within reach of `print_lines`, before the cuts are read again.
  std::vector<Face> cut(const Face& face, const cv::Mat& bgr, const std::vector<PrintLine>& print_lines) const;

  /// The position along x (face frame) of the strongest seam across the face, if any, away from `print_lines`.
  bool find_seam(const Face& face, const cv::Mat& bgr, int axis, const std::vector<PrintLine>& print_lines,
                 double& position, double& strength) const;

  /// A cut across `face` at `position` along its axis `axis`, read over [from, to] of the other axis:
  /// the share of lines across it that see it, and its darkness against its darker side.
  struct CutReading {
    double share = 1.0;
    double dark_ratio = 0.0;
  };
  CutReading read_cut(const Face& face, const cv::Mat& bgr, int axis, double position, double from, double to) const;

  /// Joins again the parts of `face` whose common side does not read as a seam; appends the joined cuts.
  void join_print_cuts(const Face& face, const cv::Mat& bgr, std::vector<Face>& parts,
                       std::vector<PrintLine>& print_lines) const;

  SeamSplitOptions options_;
  CellCalibration calibration_;
  Transform T_rgb_base_;
};

/// The RGB segment most of a region's labelled pixels carry, or -1 below `min_share`.
int dominant_segment(const OrganizedCloud& cloud, const std::vector<int>& region, int segment_count, double min_share);

class SegmentMerger {
 public:
  /// `up` is the bin floor's normal: heights are measured along it.
  SegmentMerger(const SegmentMergeOptions& options, const Eigen::Vector3d& up) : options_(options), up_(up) {}
  /// Joins fragments in place; `planes` are the regions' planes; returns how many joins were made.
  int merge(const OrganizedCloud& cloud, int segment_count, const std::vector<Plane>& planes, Regions& regions) const;

 private:
  /// Whether regions a and b lie at one height, both level, and make one rectangle together (level_tilt_deg).
  bool on_one_level(const OrganizedCloud& cloud, const Regions& regions, const std::vector<Plane>& planes,
                    std::size_t a, std::size_t b) const;
  /// Pixels on the line between two regions' centres, by height against the first one's plane.
  struct GapCrossing {
    int higher = 0;  ///< at least min_occluder_height_m above
    int level = 0;   ///< within max_offset_m below to min_occluder_height_m above
    int lower = 0;   ///< more than max_offset_m below
  };
  GapCrossing cross_gap(const OrganizedCloud& cloud, const Regions& regions, const std::vector<Plane>& planes, int a,
                        int b) const;
  SegmentMergeOptions options_;
  Eigen::Vector3d up_;
};

/// Two touching boxes whose tops differ by less than the depth noise grow into
/// one region shaped like a T, an L or a paddle: no box top, and its rectangle
/// is larger than either box (the README demo's last two boxes). A region that
/// fills its minimum-area rectangle poorly is cut through its concave corners
/// when the parts are rectangles. A concavity made by a higher box lying on
/// the region (a covered face) or by depth lost on a glossy face is left
/// alone: at least half of what the region misses of its convex hull must be
/// measured, and at most a quarter of the measured part higher than the region.
struct ConcaveSplitOptions {
  bool enabled = true;
  int min_region_pixels = 150;       ///< smaller regions are left as they are
  int max_region_pixels = 6000;      ///< larger ones are the floor or a wall, never one box top
  double max_fill = 0.85;            ///< regions filling more of their rectangle than this are left as they are
  double min_defect_px = 2.5;        ///< a concave corner must reach this far into the convex hull (grid pixels)
  int min_part_pixels = 40;          ///< each part must hold this many pixels
  double min_gain = 0.05;            ///< the parts' fill must beat the region's by this much
  double occluder_height_m = 0.015;  ///< hull pixels this far above the region's plane mean a box lies on it
  int max_cuts = 2;                  ///< most cuts per region
  double min_axis_step_m = 0.002;    ///< a cut along the region's rectangle needs parts this much apart in height
  double side_axis_deg = 6.0;        ///< or a side at the corner within this of the axis, and a seam along it
  double min_seam_share = 0.4;       ///< share of the cut's samples on which the colour image shows the seam
  double min_seam_valley = 18.0;     ///< grey levels such a seam is darker than both its sides

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("enabled", enabled,
            "Cut regions that are not rectangles (touching boxes of nearly one height) through "
            "their concave corners.");
    v.field("min_region_pixels", min_region_pixels, "Regions with fewer grid pixels are not cut.",
            schema::range(10, 100000));
    v.field("max_region_pixels", max_region_pixels,
            "Regions with more grid pixels are the floor or a wall and are not cut.", schema::range(10, 1000000));
    v.field("max_fill", max_fill, "A region filling more than this share of its minimum-area rectangle is one face.",
            schema::range(0.1, 1.0));
    v.field("min_defect_px", min_defect_px, "A concave corner reaches at least this far into the hull (grid pixels).",
            schema::range(0.5, 50.0));
    v.field("min_part_pixels", min_part_pixels, "Each part of a cut holds at least this many grid pixels.",
            schema::range(1, 100000));
    v.field("min_gain", min_gain,
            "A cut is made when the parts fill their rectangles this much better than the region fills its own.",
            schema::range(0.0, 1.0));
    v.field("occluder_height_m", occluder_height_m,
            "Depth in the region's convex hull this far above its plane is a box lying on it; a quarter of the hull "
            "outside the region that high, or half of it without depth, and it is not cut (m).",
            schema::range(0.001, 0.5));
    v.field("max_cuts", max_cuts, "Most cuts made in one region.", schema::range(0, 10));
    v.field("min_axis_step_m", min_axis_step_m,
            "Besides along the sides meeting at the deepest concave corner, a region is cut through that corner "
            "along the axes of its rectangle (ragged borders turn the sides), when the two parts' mean heights "
            "differ by this much: a line along the rectangle can also run through one box with a notch (m).",
            schema::range(0.0, 0.1));
    v.field("side_axis_deg", side_axis_deg,
            "A cut along an axis of the region's rectangle is also taken without that height step when a side read "
            "at the corner runs within this angle of the axis (deg; a box's edge that a ragged border turned a "
            "little), the part it cuts off has min_part_pixels and the colour image shows a seam along it "
            "(min_seam_share): of the cuts that part an L of touching boxes into rectangles, the shape alone cannot "
            "tell the one between them. 0 = never.",
            schema::range(0.0, 45.0));
    v.field("min_seam_share", min_seam_share,
            "Share of the samples along such a cut (every half grid pixel over the region) on which the colour image "
            "shows a seam: a line darker than both its sides within 3.5 mm of the cut.",
            schema::range(0.0, 1.0));
    v.field("min_seam_valley", min_seam_valley,
            "Grey levels a seam along a cut is darker than both its sides, read 4.5 to 6 mm from the cut.",
            schema::range(1.0, 255.0));
  }
};

class ConcaveSplitter {
 public:
  ConcaveSplitter(const ConcaveSplitOptions& options, const CellCalibration& calibration);
  /// Cuts regions in place (new parts are appended); `planes` are the regions' planes, `measured`
  /// the same grid from the unsmoothed depth (the parts' heights), `bgr` the colour image the seams
  /// are read in through the calibration (empty: none); returns the cuts made.
  int split(const OrganizedCloud& cloud, const OrganizedCloud& measured, const std::vector<Plane>& planes,
            Regions& regions, const cv::Mat& bgr = cv::Mat()) const;

 private:
  ConcaveSplitOptions options_;
  CellCalibration calibration_;
  Transform T_rgb_base_ = Transform::Identity();
};

/// A thin box lying on a larger one, in a single noisy ToF frame: the smoothing blurs the step
/// between the two tops into a ramp, the region grows over it and its one plane is tilted by
/// 10-15 degrees. Where the region's heights fall in two levels well apart, the upper level's
/// largest connected part becomes a region of its own.
struct StepSplitOptions {
  bool enabled = true;
  double min_step_m = 0.012;    ///< the two levels are at least this far apart
  double min_separation = 4.5;  ///< and this many times the heights' RMS about them
  int min_part_px = 24;         ///< each level holds at least this many pixels

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("enabled", enabled,
            "Cut a region in two by height where two levels fit it much better than one plane (a thin box lying "
            "on a larger one, merged in a single noisy frame).");
    v.field("min_step_m", min_step_m, "The two levels are at least this far apart (m).", schema::range(0.001, 0.5));
    v.field("min_separation", min_separation,
            "And at least this many times the heights' RMS about their two levels: one level's noise split in two "
            "gives 2.7, a leaning face's even slope 3.5, a 20 mm box on a box in a single frame 4-6.",
            schema::range(0.0, 100.0));
    v.field("min_part_px", min_part_px, "Each level holds at least this many depth pixels.", schema::range(1, 100000));
  }
};

class StepSplitter {
 public:
  StepSplitter(const StepSplitOptions& options, const Eigen::Vector3d& up) : options_(options), up_(up) {}
  /// Cuts regions in place (the upper parts are appended); returns the cuts made.
  int split(const OrganizedCloud& cloud, Regions& regions) const;

 private:
  StepSplitOptions options_;
  Eigen::Vector3d up_;  ///< the bin floor's normal: heights are measured along it
};

/// A leaning box shows its top and a side that meet at a convex edge; the depth there is
/// continuous, the smoothed normals turn over a few pixels and the region grows round the edge:
/// one region on two planes, whose one plane is neither face. Where a region's normals fall in two
/// groups well apart, each group's largest connected part becomes a region.
struct FoldSplitOptions {
  bool enabled = true;
  double min_angle_deg = 30.0;  ///< the two groups' mean normals are at least this far apart
  int min_part_px = 24;         ///< each group's part holds at least this many pixels
  int max_region_px = 6000;     ///< larger regions are the floor or a wall and are left alone

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("enabled", enabled,
            "Cut a region in two where its normals fall in two groups well apart (the top and a side of a leaning "
            "box, grown round their common edge).");
    v.field("min_angle_deg", min_angle_deg,
            "The two groups' mean normals, and the planes fitted to their parts' points, are at least this far apart "
            "(deg): a leaning box's top and side are 90 apart; the halves of a small noisy face may have normals that "
            "far apart, but their points lie on one plane.",
            schema::range(5.0, 90.0));
    v.field("min_part_px", min_part_px, "Each group's part holds at least this many depth pixels.",
            schema::range(1, 100000));
    v.field("max_region_px", max_region_px, "Regions with more depth pixels are the floor or a wall: not cut.",
            schema::range(10, 1000000));
  }
};

class FoldSplitter {
 public:
  explicit FoldSplitter(const FoldSplitOptions& options) : options_(options) {}
  /// Cuts regions in place (the second parts are appended; pixels in neither part leave their
  /// region); returns the cuts made. `normals` per grid pixel, as the region grower read them.
  int split(const OrganizedCloud& cloud, const std::vector<Eigen::Vector3f>& normals, Regions& regions) const;

 private:
  FoldSplitOptions options_;
};

/// Robust plane of a region: least squares, then refits without the outliers.
struct PlaneFitOptions {
  int refits = 2;              ///< reweighting rounds
  double outlier_sigma = 2.5;  ///< residuals beyond this many RMS are dropped
  bool skip_border = true;     ///< leave out the region's border pixels (ToF mixed pixels)
  int min_points = 8;
  int max_points = 6000;  ///< larger regions (the bin floor) are fitted on an even subsample of about this many

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("refits", refits, "Refits after dropping outliers.", schema::range(0, 10));
    v.field("outlier_sigma", outlier_sigma, "Residuals beyond this many RMS are outliers.", schema::range(1.0, 10.0));
    v.field("skip_border", skip_border, "Leave the region's border pixels out of the fit (ToF mixed pixels).");
    v.field("min_points", min_points, "Fewest points for a plane.", schema::range(3, 100000));
    v.field("max_points", max_points,
            "Regions with more points than this (the bin floor; a 400 x 300 mm box top holds ~2800 at 1.2 m) are "
            "fitted on an even subsample of about this many, which fixes the plane as well and keeps the floor "
            "from being the slowest fit.",
            schema::range(100, 1000000));
  }
};

class PlaneFitter {
 public:
  explicit PlaneFitter(const PlaneFitOptions& options) : options_(options) {}
  /// The plane of a region; `support` receives the inlier points (of the subsample, for the largest regions).
  Plane fit(const OrganizedCloud& cloud, const Regions& regions, int region, const Eigen::Vector3d& up,
            std::vector<Eigen::Vector3f>& support) const;

 private:
  PlaneFitOptions options_;
};

/// The face outline: the RGB segment back-projected onto the plane when it agrees with the depth region.
struct OutlineOptions {
  bool use_rgb = true;                 ///< take centre and axis from the RGB outline when it matches
  double min_label_share = 0.5;        ///< share of the region's labelled pixels that must carry the segment
  double max_size_mismatch_m = 0.025;  ///< RGB and depth outlines must agree on length and width within this
  double max_residual_rms = 3.0;       ///< region pixels farther from the plane than this many RMS are not outline
  int border_only_above_px = 6000;     ///< larger regions (the bin floor) are outlined from their border pixels

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("use_rgb", use_rgb, "Take the face centre and long side from the RGB outline when it agrees.");
    v.field("min_label_share", min_label_share, "Share of the region's labelled pixels that must carry the segment.",
            schema::range(0.0, 1.0));
    v.field("max_size_mismatch_m", max_size_mismatch_m,
            "The RGB and depth outlines must agree on length and width within this (m).", schema::range(0.0, 0.5));
    v.field("max_residual_rms", max_residual_rms,
            "Region pixels farther from the plane than this many plane RMS (at least 3 mm) are left out of the depth "
            "outline: the ramp of mixed pixels down a box side widens it and shifts its centre (0 = keep all).",
            schema::range(0.0, 20.0));
    v.field("border_only_above_px", border_only_above_px,
            "Regions of more pixels than this (the bin floor; a 400 x 300 mm box top holds ~2800 at 1.2 m) are "
            "outlined from their border pixels only: an inner pixel lies inside them, and the floor's 30k pixels "
            "made it the stage's slowest face.",
            schema::range(100, 1000000));
  }
};

class FaceOutliner {
 public:
  FaceOutliner(const OutlineOptions& options, const CellCalibration& calibration);
  /// The face of `region` on `plane`: frame, size, RGB polygon and which outline was used.
  Face outline(const OrganizedCloud& cloud, const std::vector<int>& region, const Plane& plane,
               const SegmentationResult& segmentation) const;
  /// The face's rectangle as an RGB polygon (4 corners).
  std::vector<cv::Point2f> rectangle_in_rgb(const Face& face) const;

 private:
  std::vector<cv::Point2f> project(const std::vector<Eigen::Vector3d>& base_points) const;

  OutlineOptions options_;
  CellCalibration calibration_;
  Transform T_rgb_base_;
  double depth_pixel_angle_ = 0.0;  ///< radians per depth pixel, for the outline pad
};

}  // namespace binpick::vision
