#pragma once
#include <string>

#include "binpick/core/schema.hpp"
#include "binpick/vision/edge_fit.hpp"
#include "binpick/vision/fusion.hpp"
#include "binpick/vision/multipath.hpp"
#include "binpick/vision/organized.hpp"
#include "binpick/vision/overlap_trim.hpp"
#include "binpick/vision/paper_localizer.hpp"
#include "binpick/vision/ranking.hpp"
#include "binpick/vision/segmentation_options.hpp"

namespace binpick::vision {

/// The `fast` profile's 3D stages, on the organized depth grid.
struct FastLocalizerOptions {
  bool use_segmenter = false;  ///< run the RGB segmenter (segmentation.fast) and respect its segments
  BinCropOptions bin_crop;
  DepthSmoothingOptions smoothing;
  SaturationFillOptions saturation_fill;
  HoleFillingOptions hole_filling;
  OrganizedNormalsOptions normals;
  RegionGrowingOptions region_growing;
  SegmentMergeOptions segment_merge;
  ConcaveSplitOptions concave_split;
  StepSplitOptions step_split;
  FoldSplitOptions fold_split;
  PlaneFitOptions plane_fit;
  OutlineOptions outline;
  SeamSplitOptions seam_split;
  EdgeFitOptions edge_fit;
  OverlapTrimOptions overlap_trim;

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("use_segmenter", use_segmenter,
            "Run the fast RGB segmenter and keep faces within its segments. Off: faces come from depth, are cut "
            "along RGB seams and outlined from depth (much faster; the segmenter is tuned for packed pallets).");
    v.section("bin_crop", bin_crop, "The depth image cut to the bin.");
    v.section("saturation_fill", saturation_fill, "Saturated patches of glossy faces rebuilt from their rim.");
    v.section("smoothing", smoothing, "Edge-preserving depth smoothing.");
    v.section("hole_filling", hole_filling, "Filling of depth dropouts.");
    v.section("normals", normals, "Normals from pixel neighbourhoods.");
    v.section("region_growing", region_growing, "Faces grown over the grid.");
    v.section("segment_merge", segment_merge, "Fragments of one face joined by their RGB segment.");
    v.section("concave_split", concave_split, "Regions that are not rectangles cut through their concave corners.");
    v.section("step_split", step_split, "Regions of two levels (a thin box on a box) cut by height.");
    v.section("fold_split", fold_split, "Regions on two planes (the top and a side of a leaning box) cut by normal.");
    v.section("plane_fit", plane_fit, "Robust plane per face.");
    v.section("outline", outline, "Face centre and long side from the RGB outline.");
    v.section("seam_split", seam_split, "Faces cut along RGB seams (boxes of equal height side by side).");
    v.section("edge_fit", edge_fit,
              "Face rectangles snapped to the box edges in the RGB image, plane refitted inside.");
    v.section("overlap_trim", overlap_trim,
              "Faces of one level overlapping at an end strip: the larger cut back to the smaller one's side.");
  }
};

/// The detection pipeline: which profile, and each stage's settings.
struct PerceptionOptions {
  std::string profile = "fast";      ///< fast (ours) or paper (the reference method)
  SegmentationOptions segmentation;  ///< RGB segmenters of both profiles
  DepthRangeOptions depth_range;
  WallMultipathOptions multipath;
  FastLocalizerOptions fast;
  PaperLocalizerOptions paper;
  RankingOptions ranking;

  template <class Visitor>
  void describe(Visitor& v) {
    v.field("profile", profile,
            "Pipeline profile: fast (organized-grid pipeline, the default) or paper "
            "(the published method, step by step).",
            schema::one_of({"fast", "paper"}));
    v.section("segmentation", segmentation, "RGB segmentation of box faces, per profile.");
    v.section("depth_range", depth_range, "Usable range of the ToF readings.");
    v.section("multipath", multipath,
              "The bin walls' multipath bias, removed from the depth before both profiles' stages.");
    v.section("fast", fast, "3D localization of the fast profile (organized grid, RGB outline).");
    v.section("paper", paper, "3D localization of the paper profile (PCL chain, HDBSCAN, RANSAC, Mean Shift).");
    v.section("ranking", ranking, "Pick filters and ranking, shared by both profiles.");
  }
};

}  // namespace binpick::vision
