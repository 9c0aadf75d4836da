#pragma once
// Pick ranking, shared by both profiles: free boxes first (nothing rests on
// them: the paper's child-first rule, generalised from the RGB hierarchy to
// 3D), then the highest, then the most confident. A face is offered only when
// the suction cup fits on it with margin, stays clear of the bin walls and
// the face is tilted no more than allowed.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "binpick/core/schema.hpp"
#include "binpick/core/types.hpp"
#include "binpick/vision/face.hpp"

namespace binpick::vision {

struct RankingOptions {
  double cup_diameter_m = 0.040;       ///< suction cup lip diameter
  double cup_margin_m = 0.003;         ///< the cup must sit this far inside the face's edges
  double wall_clearance_m = 0.010;     ///< the cup must stay this far from the bin's inner walls
  double max_tilt_deg = 35.0;          ///< steepest face the tool is sent to
  double level_first_deg = 15.0;       ///< free faces tilted less than this go before steeper ones (0 = off)
  double min_box_height_m = 0.010;     ///< faces lower above the bin floor are the floor
  double max_face_size_m = 0.700;      ///< larger planes are the floor or the cell, not a box
  double stack_threshold_m = 0.015;    ///< a face this far above another one's plane rests on it
  int min_cover_points = 6;            ///< points of a higher face over this one that make it covered
  double height_tolerance_m = 0.010;   ///< faces within this height count as equally high
  bool include_covered = false;        ///< also list faces that something rests on (after the free ones)
  double outside_tolerance_m = 0.015;  ///< a face reaching farther beyond the bin's inner walls is not in the bin
  double min_cup_support = 0.5;        ///< share of the face's point density that must lie under the cup
  int min_box_points = 30;             ///< fewer depth points make noise or a wall edge, not a box
  double max_higher_border = 0.25;     ///< a face with more of its outline against higher surfaces may be hidden
  double max_hidden_share = 0.22;      ///< a face higher neighbours may hide more of is likely a part of a box
  double max_continued_m = 0.008;      ///< a face whose level goes on this far past a side against higher ones
  double continued_border = 0.18;      ///< and with more of its outline against them may go on under them
  double continued_alone_m = 0.016;    ///< going on this far past such a side is enough on its own
  double lean_reach_m = 0.025;         ///< a leaning face rising to within this of a face's outline leans on it
  double max_fold_deg = 20.0;          ///< a face whose parts' planes differ more is two faces (a box's ridge)
  double max_raised_share = 0.08;      ///< a face with more of its points well above it carries something
  double max_sunken_share = 0.03;      ///< an image-outlined face with fewer points below it lost its depth, no hole
  double max_overlap = 0.3;            ///< two level faces sharing more of the smaller one are not both boxes
  double seen_height_m = 0.030;        ///< depth this high above the floor, clear of the walls, is something
  int min_seen_px = 40;                ///< ... when this many pixels show it and no face counts (0 = faces only)

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("cup_diameter_m", cup_diameter_m, "Suction cup lip diameter (m).", schema::range(0.005, 0.3));
    v.field("cup_margin_m", cup_margin_m,
            "The cup sits at least this far inside the face's edges (m): faces narrower than the cup and twice "
            "this are not offered. The pick's centre is off by ~1.5 mm; a measured width is off by about 1 mm, "
            "so at 5 mm half the boxes exactly 50 mm wide (the simulator's narrowest) were refused by chance, and "
            "at 4 mm a 54 mm box whose side the edge fit put on a tape line 7 mm inside it (47 mm).",
            schema::range(0.0, 0.1));
    v.field("wall_clearance_m", wall_clearance_m, "The cup stays at least this far from the bin walls (m).",
            schema::range(0.0, 0.2));
    v.field("max_tilt_deg", max_tilt_deg, "Steepest face normal, from vertical, that is offered (deg).",
            schema::range(0.0, 90.0));
    v.field("level_first_deg", level_first_deg,
            "Free faces tilted less than this from level are offered before steeper ones, whatever their height: "
            "a leaning box's face is often a part of its top (the rest lost at its lower edge) and its normal "
            "is the least certain; 0 = height alone decides (deg).",
            schema::range(0.0, 90.0));
    v.field("min_box_height_m", min_box_height_m, "Faces lower than this above the bin floor are the floor (m).",
            schema::range(0.0, 0.5));
    v.field("max_face_size_m", max_face_size_m, "Planes longer than this are not a box face (m).",
            schema::range(0.05, 5.0));
    v.field("stack_threshold_m", stack_threshold_m,
            "A face this far above another face's plane and over it rests on it (m).", schema::range(0.002, 0.5));
    v.field("min_cover_points", min_cover_points, "Points of a higher face over a face that make it covered.",
            schema::range(1, 10000));
    v.field("height_tolerance_m", height_tolerance_m,
            "Faces within this height are equally high and confidence decides (m).", schema::range(0.0, 0.5));
    v.field("include_covered", include_covered,
            "Also list faces that something rests on, after the free ones (never offered first).");
    v.field("outside_tolerance_m", outside_tolerance_m,
            "A face reaching farther than this beyond the bin's inner walls is not a box in the bin (m).",
            schema::range(0.0, 0.5));
    v.field("min_cup_support", min_cup_support,
            "Share of the face's point density that must be measured under the cup (rings, L-shapes fail).",
            schema::range(0.0, 1.0));
    v.field("min_box_points", min_box_points,
            "A face with fewer depth points is noise or a piece of wall, not a box: it is not counted in boxes_seen "
            "(so an emptied bin answers EMPTY).",
            schema::range(0, 100000));
    v.field("max_fold_deg", max_fold_deg,
            "A face whose two parts lie on planes this far apart (deg; measured by the edge fit, "
            "perception.fast.edge_fit.fold_chi2) spans two faces of one box, such as the top and end face of a box "
            "standing on an edge, and its one plane is neither: it is not offered. 90 = never refused.",
            schema::range(0.0, 90.0));
    v.field("max_higher_border", max_higher_border,
            "A face with more than this share of its outline against a higher surface may be partly hidden or have "
            "a box on it: offered only when no other face is (1 = off).",
            schema::range(0.0, 1.0));
    v.field("max_hidden_share", max_hidden_share,
            "A face whose top may go on under higher surfaces on the sensor's side of it (as far as their height "
            "times the ray's slope: the band they hide if the face reaches to them) by more than this share of "
            "itself is likely less than the 90 % of a top that counts as visible: offered only when no other "
            "face is (1 = off). Free tops beside taller boxes measured up to 0.18 (a gap between them is "
            "counted as hidden); visible parts of boxes beside or under taller ones 0.25-0.34.",
            schema::range(0.0, 1.0));
    v.field("max_continued_m", max_continued_m,
            "A face whose own level goes on past its outline for more than this length (m) on a side mostly "
            "against higher surfaces (edge_fit.higher_side_share), with more than continued_border of its outline "
            "against them, likely goes on under them: the visible part of a box under another one, cut by the "
            "upper box's side across its top. Offered only when no other face is, like a partly hidden one "
            "(1 = off). Free tops measured at most one 5 mm sample there.",
            schema::range(0.0, 1.0));
    v.field("continued_border", continued_border,
            "The share of the outline against higher surfaces above which max_continued_m applies. Visible parts "
            "of boxes under others measured 0.18-0.24; free tops reaching past a side against a leaning box's face "
            "(tilted scenes) 0.19-0.24 too.",
            schema::range(0.0, 1.0));
    v.field("continued_alone_m", continued_alone_m,
            "A face whose own level goes on past a side mostly against higher surfaces for more than this length "
            "(m), whatever share of its outline is against them, likely goes on under them too (verdict "
            "continues_under; 1 = off). Free tops measured up to 15 mm there, parts of boxes under others up to "
            "34 mm.",
            schema::range(0.0, 1.0));
    v.field("lean_reach_m", lean_reach_m,
            "A face tilted at least level_first_deg that rises towards a lower face and has points above that "
            "face's plane within this distance of its outline leans on its box: the lower face is covered. The "
            "lower face's outline stops where the leaning box hides it, short of the box's edge it rests on "
            "(m; 0 = off).",
            schema::range(0.0, 0.2));
    v.field("max_raised_share", max_raised_share,
            "A face with more than this share of the depth points inside it well above its plane "
            "(perception.fast.edge_fit.raised_height_m) carries something, even where no face was found for it: "
            "covered (1 = off). ToF noise alone puts well under 1 % there.",
            schema::range(0.0, 1.0));
    v.field("max_sunken_share", max_sunken_share,
            "A face whose outline was found in the image and with at most this share of its depth points well below "
            "its plane is not refused as hollow where depth is missing under the cup: nothing deeper shows "
            "through, the depth was lost (a glossy face saturates the ToF at its centre). 0 = always refuse.",
            schema::range(0.0, 1.0));
    v.field("max_overlap", max_overlap,
            "Two faces offered at one level (within stack_threshold_m of each other's plane) whose rectangles share "
            "more than this share of the smaller one cannot both be boxes: boxes of one height do not overlap. One "
            "outline took in part of a neighbour, or two regions of one top were outlined apart; which is right is "
            "not known, so both are offered only when no other face is (verdict overlapping; 1 = off).",
            schema::range(0.0, 1.0));
    v.field("seen_height_m", seen_height_m,
            "With no face counted in boxes_seen, depth points this high above the bin floor and 20 mm or more "
            "inside its walls still show something in the bin (m): a box leaning on a wall can break into "
            "fragments and strips that read as noise or wall in one capture and as faces in the next, and the "
            "captures' vote answered EMPTY with two such boxes in the bin (tilted seed 10). 30 mm is 2.3 times a "
            "single frame's noise at 1 % of range, before smoothing.",
            schema::range(0.005, 0.5));
    v.field("min_seen_px", min_seen_px,
            "How many such depth points make boxes_seen 1 when no face counts (0 = faces only). A 30 x 30 mm "
            "top is about 20 pixels at the bin.",
            schema::range(0, 100000));
  }
};

/// Why faces were not offered, by reason, plus what was offered.
struct RankingSummary {
  std::vector<BoxCandidate> candidates;
  std::map<std::string, int> rejected;  ///< "noise", "floor", "bin_wall", "too_large", "too_small", "tilted",
                                        ///< "near_wall", "outside_bin", "hollow", "covered"
  std::vector<std::string> verdicts;    ///< per input face: "offered", or the reason it is not
};

class PickRanker {
 public:
  PickRanker(const RankingOptions& options, std::optional<BinGeometry> bin);
  RankingSummary rank(const std::vector<Face>& faces) const;
  /// True when the face is centred nearer a bin wall than half the narrowest face offered, or beyond
  /// it: a strip of the wall's face or its top, the bin itself ("bin_wall", not a box seen).
  bool on_bin_wall(const Face& face) const;

 private:
  /// True when min_cover_points of `points` lie above `face`'s plane (by stack_threshold_m) within
  /// its outline grown by `grow_m`.
  bool over(const std::vector<Eigen::Vector3f>& points, const Face& face, double grow_m) const;
  /// True when `other` has enough points above `face`'s plane inside its outline.
  bool covers(const Face& other, const Face& face) const;
  /// True when `other` is a leaning face that rises towards `face` and reaches over its plane to
  /// within lean_reach_m of its outline: a box leaning on the box of `face`.
  bool leans_on(const Face& other, const Face& face) const;
  /// True when the face was measured under the cup (not a ring or an L with a hole at its centre).
  bool cup_lands_on_surface(const Face& face) const;
  /// The share of the smaller face's rectangle inside the other's, when both lie within stack_threshold_m of
  /// each other's plane (0 otherwise).
  double overlap(const Face& a, const Face& b) const;

  RankingOptions options_;
  std::optional<BinGeometry> bin_;
};

}  // namespace binpick::vision
