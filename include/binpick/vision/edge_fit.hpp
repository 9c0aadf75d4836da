#pragma once
// The face rectangle snapped to the box's edges in the RGB image, then the
// plane refitted on the depth pixels inside it.
//
// A ToF pixel is ~6.5 mm wide at 1.2 m and its border pixels mix the top face
// with the box side or the floor, so a rectangle from depth alone is off by
// several millimetres; the RGB pixel is ~0.5 mm. Each side of the depth
// rectangle is moved, on the face's plane, to the straight line of strongest
// colour change within `search_m` of it; the plane is then refitted on the
// depth points well inside the new rectangle (no mixed pixels), and the four
// corners are back-projected onto that plane.

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "binpick/core/schema.hpp"
#include "binpick/core/types.hpp"
#include "binpick/vision/face.hpp"
#include "binpick/vision/fusion.hpp"

namespace binpick::vision {

struct EdgeFitOptions {
  bool enabled = true;
  double search_m = 0.015;          ///< each side is searched this far in and out of the depth rectangle
  double step_m = 0.0005;           ///< sampling step across a side (about one RGB pixel)
  double sample_spacing_m = 0.003;  ///< spacing of the sample lines along a side
  double max_slope_deg = 4.0;       ///< a side may turn this much against the depth rectangle
  double strength_cap = 60.0;       ///< colour change per sample capped here, so one strong print mark cannot win
  double min_edge_share = 0.35;     ///< share of a side's sample lines that must see a clear edge, else it stays
  double inset_m = 0.010;           ///< depth points this far inside the new rectangle refit the plane
  double outlier_sigma = 2.5;       ///< plane residuals beyond this many RMS are dropped in the refit
  double distance_weight = 0.3;     ///< score lost per mm away from the depth rectangle, as a share of a clear edge
  double min_side_band_m = 0.002;   ///< a box side seen wider than this outside an edge may hide the top edge
  double inner_edge_ratio = 0.5;    ///< an inner line this strong (share of the best) within that band is the top edge
  double foot_edge_ratio = 0.8;     ///< unless a line this strong lies a band's width outside the best (its foot)
  double border_offset_m = 0.010;   ///< the outline's surroundings are read this far outside it
  double border_height_m = 0.015;   ///< a surrounding point this far above the face's plane is higher
  double border_reach_m = 0.020;    ///< and counts where the higher surface reaches this near above the sample
  double higher_side_share = 0.5;   ///< a side with this share of its surroundings higher may hide the face under them
  double floor_parallel_chi2 = 25.0;  ///< a plane this consistent with the bin floor's normal takes it (0 = never)
  double fold_chi2 = 300.0;           ///< two parts of a face whose planes differ this surely are folded (0 = never)
  double inward_check_m = 0.007;      ///< a side moved further inside the depth rectangle must leave depth off the face
  double inward_tolerance_m = 0.006;  ///< depth behind such a side this near the face's plane is still the face
  double raised_height_m = 0.030;     ///< depth this far above / below the face inside it is not the face
  double raised_noise_sigmas = 2.25;  ///< ... nor this many times the frame's depth noise, if that is farther
  double reorient_min_deg = 6.0;      ///< with < 3 sides snapped, image edges this far off turn the rectangle
  double reorient_max_length_m = 0.2;  ///< longer faces are not turned: their depth outline sets the axis well
  bool refit_partial = true;           ///< with 1-2 sides snapped, search again from the rectangle they moved
  double refit_min_move_m = 0.004;     ///< ... when they moved it this much (centre + length + width change)
  double wall_foot_band_m = 0.0015;    ///< side lines this near the bin wall's foot as seen are not taken (0: off)
  int sunken_end_bands = 2;            ///< a side whose outer bands this many deep lie well below the face moves in
  double end_band_m = 0.0065;          ///< depth of one such band (about a ToF pixel)
  double max_end_trim_share = 0.4;     ///< a side moves in by at most this share of the face's extent
  int hole_end_bands = 2;              ///< a side whose outer bands this many deep show no depth moves out over them
  double hole_share = 0.5;             ///< a band is a hole where this share of its samples has no depth
  double max_hole_extension_m = 0.08;  ///< a side moves out over a hole by at most this much
  double min_own_hole_share = 0.05;    ///< ... and only when this share of the face's own depth is holes too

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("enabled", enabled, "Snap each face rectangle to the box edges in the RGB image and refit its plane.");
    v.field("search_m", search_m, "Each side is searched this far in and out of the depth rectangle (m).",
            schema::range(0.001, 0.1));
    v.field("step_m", step_m, "Sampling step across a side (m, about one RGB pixel).", schema::range(0.0001, 0.005));
    v.field("sample_spacing_m", sample_spacing_m, "Spacing of the sample lines along a side (m).",
            schema::range(0.0005, 0.05));
    v.field("max_slope_deg", max_slope_deg, "Largest turn of a side against the depth rectangle (deg).",
            schema::range(0.0, 20.0));
    v.field("strength_cap", strength_cap,
            "Colour change (sum over B, G, R across one step pair) counted at most this much per sample line, so a "
            "short strong print mark does not beat a long edge.",
            schema::range(1.0, 765.0));
    v.field("min_edge_share", min_edge_share,
            "Share of a side's sample lines that must see a clear edge; else that side keeps its depth position.",
            schema::range(0.0, 1.0));
    v.field("inset_m", inset_m, "Depth points this far inside the snapped rectangle refit the plane (m).",
            schema::range(0.0, 0.05));
    v.field("outlier_sigma", outlier_sigma, "Plane refit: residuals beyond this many RMS are dropped.",
            schema::range(1.0, 10.0));
    v.field("distance_weight", distance_weight,
            "Score lost per millimetre away from the depth rectangle, as a share of one clear edge sample "
            "(prefers the nearer of two parallel edges).",
            schema::range(0.0, 10.0));
    v.field("min_side_band_m", min_side_band_m,
            "Seen from the camera, a box side shows as a band outside its top face; when the band predicted from the "
            "face's height is wider than this, the strongest line may be its foot on the floor (m).",
            schema::range(0.0, 0.1));
    v.field("inner_edge_ratio", inner_edge_ratio,
            "A parallel line inside that band, at least this strong compared with the strongest, is taken as the top "
            "edge.",
            schema::range(0.0, 2.0));
    v.field("foot_edge_ratio", foot_edge_ratio,
            "The strongest line is the top edge itself, and no inner line is taken for it, when a parallel line at "
            "least this strong (share of the strongest) lies 0.6 to 1.1 times the band's width outside it: the "
            "band's foot. Without it a label edge a few millimetres inside a tall box's top edge was taken, and "
            "narrow boxes came out 6 mm narrow. 0 = never checked.",
            schema::range(0.0, 2.0));
    v.field("border_offset_m", border_offset_m,
            "The face's surroundings are read this far outside its outline, to find higher surfaces against it (m).",
            schema::range(0.0, 0.1));
    v.field("border_height_m", border_height_m,
            "A surrounding point this far above the face's plane is a higher surface (m).", schema::range(0.001, 0.5));
    v.field("border_reach_m", border_reach_m,
            "A higher surface counts against the outline where it reaches to within this distance of the point "
            "above the surrounding sample (m); farther away it only hides the sample in perspective, as a tall box "
            "beside the face does along the ray (rise x the ray's slope, 40 mm for a box 20 cm higher near the "
            "bin wall). 0.5 = every higher point counts.",
            schema::range(0.0, 0.5));
    v.field("higher_side_share", higher_side_share,
            "A side of the outline with at least this share of its surroundings higher than the face is one a "
            "higher surface may hide the face under; where the face's own level goes on past such a side (within "
            "border_height_m), the face likely does (ranking.max_continued_m).",
            schema::range(0.0, 1.0));
    v.field("floor_parallel_chi2", floor_parallel_chi2,
            "A box lies flat unless its points say otherwise: when the tilt between the refitted plane and the bin "
            "floor is within this chi-square (2 dof, from the fit's own residuals), the face takes the floor's normal. "
            "Most boxes lie flat, a small face's plane is uncertain by several degrees, and mixed and multipath "
            "returns make the residuals understate it: 25 (a 5-sigma tilt) rather than the 99.9 % point 13.8. "
            "0 = always keep the measured normal.",
            schema::range(0.0, 100.0));
    v.field("fold_chi2", fold_chi2,
            "The refit's points are cut in two along each side's direction (at a third, half and two thirds) and "
            "a plane fitted to each part: where the two tilts differ by this chi-square (2 dof, from the parts' "
            "own residuals), the angle between them is the face's fold (ranking.max_fold_deg). A region grown "
            "over a box's ridge (its top and its end face, each 45 deg) fits one level plane whose residuals the "
            "single-frame noise (~13 mm) hides; its halves do not. 0 = never measured.",
            schema::range(0.0, 1000.0));
    v.field("inward_check_m", inward_check_m,
            "A side moved further than this inside the depth rectangle must leave depth off the face's plane "
            "behind it; where the depth there is still the face, the line was a tape or print edge and the side is "
            "searched again within this of the depth rectangle (m, about a depth pixel). 0 = never checked.",
            schema::range(0.0, 0.1));
    v.field("inward_tolerance_m", inward_tolerance_m,
            "The median height of the depth between such a side and the depth rectangle within this of the face's "
            "plane counts as the face going on (m).",
            schema::range(0.0005, 0.1));
    v.field("raised_height_m", raised_height_m,
            "A depth point inside the snapped rectangle this far above the face's plane belongs to something lying "
            "on the face (a box whose own top the depth or the image lost, e.g. glossy), one this far below shows "
            "through a hole in it: both are left out of the refit and counted in the face's raised and sunken "
            "shares (m). About 2.25 times the ToF noise of a single frame (13 mm at the bin at 1 % of range).",
            schema::range(0.015, 0.5));
    v.field("raised_noise_sigmas", raised_noise_sigmas,
            "The raised height is at least this many times the frame's depth noise (read on the frame itself), "
            "so that a noisier sensor's single frames do not make free faces look covered: at 2 % of range "
            "(22 mm at the bin) 30 mm is 1.3 sigma, and a tenth of a free face's pixels lay beyond it, more "
            "than ranking.max_raised_share. 2.25 keeps 30 mm at 1 %; 0 = raised_height_m alone.",
            schema::range(0.0, 10.0));
    v.field("reorient_min_deg", reorient_min_deg,
            "When fewer than 3 sides snap, the dominant edge direction in the image around the face (gradients "
            "modulo 90 deg) is compared with the rectangle's: this far off or more, the fit is tried again with "
            "the rectangle turned to it, and kept when 3 or more sides snap. The depth outline of a small, nearly "
            "square face (13 x 9 ToF pixels) can lie 20-30 deg off the box, beyond the sides' own turn "
            "(max_slope_deg) (deg; 0 = never).",
            schema::range(0.0, 45.0));
    v.field("refit_partial", refit_partial,
            "When 1 or 2 sides snap, search all four again from the rectangle they moved, and keep that fit when "
            "3 or more snap: a depth outline a centimetre or two too large (a low box in a noisy frame) runs the "
            "other sides' sample lines partly off the box.");
    v.field("refit_min_move_m", refit_min_move_m,
            "The partial refit is tried only when the snapped sides moved the rectangle this much: its centre's "
            "shift plus the changes of its length and width (m). A rectangle that hardly moved is searched as "
            "before, at the cost of a second fit.",
            schema::range(0.0, 0.1));
    v.field("wall_foot_band_m", wall_foot_band_m,
            "Side lines within this of where the camera sees the bin wall's foot on the face's plane are not taken "
            "(m): floor against dark wall is a stronger edge than a box's end against the floor, and lies on the "
            "side search of a box 10-20 mm from the wall. A box nearer the wall hides the foot. 0 = taken.",
            schema::range(0.0, 0.02));
    v.field("sunken_end_bands", sunken_end_bands,
            "Before the fit, a side moves in over the bands of depth inside it that lie well below the face "
            "(raised_height_m, or its noise-scaled value), when at least this many of them do: a rectangle cut from "
            "a region that took in a neighbour's corner can run 40 mm past its box's end, over the floor, beyond "
            "the side search (search_m). One band is the mixed pixels of a true edge. 0 = never.",
            schema::range(0, 16));
    v.field("end_band_m", end_band_m, "Depth of one band for sunken_end_bands (m, about a ToF pixel).",
            schema::range(0.001, 0.05));
    v.field("max_end_trim_share", max_end_trim_share,
            "A side moves in by at most this share of the face's extent across it (sunken_end_bands).",
            schema::range(0.0, 0.5));
    v.field("hole_end_bands", hole_end_bands,
            "Before the fit, a side moves out over the bands of end_band_m outside it where the sensor has no "
            "depth, when at least this many of them are such holes and the depth beyond them is not the face's "
            "level: glossy film saturates the ToF over part of a top, and the region grown from depth ends at "
            "the hole, up to 60 mm short of the box's end and beyond the side search (search_m). The fit keeps "
            "the moved side only when it snaps at least three sides there. 0 = never.",
            schema::range(0, 32));
    v.field("hole_share", hole_share,
            "A band outside a side is a hole where at least this share of its samples has no depth "
            "(hole_end_bands).",
            schema::range(0.05, 1.0));
    v.field("max_hole_extension_m", max_hole_extension_m,
            "A side moves out over holes by at most this much (m, hole_end_bands).", schema::range(0.0, 0.2));
    v.field("min_own_hole_share", min_own_hole_share,
            "Sides move out over holes only when at least this share of the depth inside the face is holes too: "
            "the ToF loses a glossy top in specks as well as over its specular patch, and beside a matte face a "
            "hole is another box's (hole_end_bands).",
            schema::range(0.0, 1.0));
    v.field("reorient_max_length_m", reorient_max_length_m,
            "Only faces up to this long are turned: a longer face's depth outline spans enough pixels to set its "
            "axis, and reading the image around a large face (the bin floor) costs milliseconds (m).",
            schema::range(0.0, 2.0));
  }
};

/// What the fit did to one face.
struct EdgeFitReport {
  int sides_snapped = 0;         ///< of 4
  double edge_share = 0.0;       ///< mean share of sample lines with a clear edge on the snapped sides
  int plane_points = 0;          ///< depth points of the refit
  bool floor_parallel = false;   ///< the face took the bin floor's normal
  int side_bands_skipped = 0;    ///< sides moved inwards from the foot of a visible box side to the top edge
  int inward_lines_refused = 0;  ///< inner lines not taken: the depth behind them was still the face
  int raised_points = 0;         ///< depth points inside the rectangle well above the face, left out of the refit
  double turned_deg = 0.0;       ///< the rectangle was turned this much to the image's edge direction first
  int ends_trimmed = 0;          ///< sides moved in first, off depth well below the face (trim_sunken_ends)
  int sides_over_holes = 0;      ///< sides moved out first over depth holes, and kept (extend_over_holes)
};

class EdgeFitter {
 public:
  EdgeFitter(const EdgeFitOptions& options, const CellCalibration& calibration);
  /// Refines `face` in place (frame, size, plane support, RGB polygon). `cloud` is the fused cloud of the
  /// unsmoothed depth (smoothing pulls pixels near an edge towards the floor); `amplitude` (CV_16UC1, may be
  /// empty) weights each point by its signal, since ToF noise grows as 1/sqrt(amplitude).
  /// `depth_noise_m` is the frame's depth noise (estimate_depth_noise_m; 0 when not known).
  EdgeFitReport fit(Face& face, const OrganizedCloud& cloud, const cv::Mat& amplitude, const cv::Mat& bgr,
                    double depth_noise_m) const;
  /// The angle (rad, in [-pi/4, pi/4)) from the face's x axis to the dominant direction of the image's
  /// edges over the face and search_m around it, on the face's plane; nullopt without a clear one.
  std::optional<double> image_edge_direction(const Face& face, const cv::Mat& bgr) const;
  /// What lies just outside the face's outline in `cloud`: sets `face.higher_border` and `face.hidden_share`.
  void read_border(Face& face, const OrganizedCloud& cloud) const;

 private:
  /// The fit from the rectangle as it stands: once, again from a partial fit, or turned to the image's edges.
  EdgeFitReport fit_rectangle(Face& face, const OrganizedCloud& cloud, const cv::Mat& amplitude, const cv::Mat& bgr,
                              double depth_noise_m) const;
  /// How far above or below the face's plane a depth point is not the face (raised_height_m, or
  /// raised_noise_sigmas times the frame's noise when that is farther).
  double off_face_height_m(double depth_noise_m) const;
  /// Moves in, before the fit, each side whose outer bands of depth lie well below the face (a rectangle
  /// that took in the floor beyond a box's end); returns how many sides moved.
  int trim_sunken_ends(Face& face, const OrganizedCloud& cloud, double depth_noise_m) const;
  /// Sets `extended` to `face` with each side moved out over the hole_end_bands or more bands without
  /// depth beyond it, when depth off the face's level follows (a glossy top the ToF lost); returns how
  /// many sides moved (0: `extended` untouched).
  int extend_over_holes(const Face& face, const OrganizedCloud& cloud, Face& extended) const;
  /// The last sample index (0 .. 2 reach) along a side's search line, from `side_point` out along `outward`
  /// by `step`, that the camera sees over the bin floor; -1 when none is.
  int last_inside_bin(const Eigen::Vector3d& side_point, const Eigen::Vector3d& outward, int reach, double step) const;
  /// The depth grid window under a rectangle (centre, axes, half sides), with a margin of 2 pixels.
  cv::Rect depth_window(const OrganizedCloud& cloud, const Eigen::Vector3d& centre, const Eigen::Matrix3d& axes,
                        double half_u, double half_v) const;
  /// One fit of the rectangle as it stands.
  EdgeFitReport fit_once(Face& face, const OrganizedCloud& cloud, const cv::Mat& amplitude, const cv::Mat& bgr,
                         double depth_noise_m) const;
  /// How far outside the edge through `edge_point` the box's side shows, on the face's plane, when the
  /// box stands on the bin floor (m; <= 0 when the side faces away from the camera). 0 without a bin.
  double visible_side_band(const Eigen::Vector3d& edge_point, const Eigen::Vector3d& normal,
                           const Eigen::Vector3d& outward) const;
  /// Whether the depth between a side's depth position (u = `half_m` along `outward`) and `shift_m`
  /// inside it still lies on the face's plane (median height within inward_tolerance_m).
  bool face_goes_on(const OrganizedCloud& cloud, const Eigen::Vector3d& centre, const Eigen::Vector3d& normal,
                    const Eigen::Vector3d& outward, const Eigen::Vector3d& along, double half_m, double half_along_m,
                    double shift_m) const;
  /// The depth grid pixel a base-frame point falls on, when it is in the grid and measured.
  std::optional<std::size_t> depth_pixel(const OrganizedCloud& cloud, const Eigen::Vector3d& p) const;
  /// The depth grid pixel a base-frame point falls on, when it is in the grid, measured or not.
  std::optional<std::size_t> depth_grid_pixel(const OrganizedCloud& cloud, const Eigen::Vector3d& p) const;
  /// Pixel of a base-frame point, false when behind the camera.
  bool to_pixel(const Eigen::Vector3d& p, cv::Point2d& uv) const;

  EdgeFitOptions options_;
  CellCalibration calibration_;
  Transform T_rgb_base_;
  Transform T_base_rgb_;
  Transform T_depth_base_;
};

}  // namespace binpick::vision
