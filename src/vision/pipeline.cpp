#include "binpick/vision/pipeline.hpp"

#include <cmath>
#include <unordered_map>

#include "lap_timer.hpp"
#include "parallel.hpp"

#include "binpick/vision/edge_fit.hpp"
#include "binpick/vision/multipath.hpp"
#include "binpick/vision/organized.hpp"
#include "binpick/vision/overlap_trim.hpp"
#include "binpick/vision/paper_localizer.hpp"
#include "binpick/vision/ranking.hpp"
#include "binpick/vision/segmentation_options.hpp"

namespace binpick::vision {

cv::Rect bin_roi_in_rgb(const CellCalibration& calibration) {
  const cv::Rect whole(0, 0, calibration.rgb.width, calibration.rgb.height);
  if (!calibration.bin || calibration.rgb.fx <= 0.0) return whole;
  const std::optional<cv::Rect> bin = bin_rect_in_image(
      calibration.rgb, rgb_from_base(calibration) * calibration.bin->T_base_bin, *calibration.bin, 0.0);
  return bin ? *bin : whole;
}

using detail::for_each_index;

namespace {

/// The bin floor's normal in the depth sensor's frame (the face a box lying flat shows).
std::optional<Eigen::Vector3d> level_in_depth(const CellCalibration& calibration) {
  if (!calibration.bin) return std::nullopt;
  return (calibration.T_base_depth.linear().transpose() * calibration.bin->T_base_bin.linear().col(2)).normalized();
}

/// The bin floor's normal in the base frame; base z without a bin.
Eigen::Vector3d floor_up(const CellCalibration& calibration) {
  return calibration.bin ? calibration.bin->T_base_bin.linear().col(2).normalized() : Eigen::Vector3d::UnitZ();
}

}  // namespace

class Pipeline::Impl {
 public:
  Impl(const PerceptionOptions& opts, const CellCalibration& calib, std::unique_ptr<Segmenter> rgb_segmenter)
      : options(opts),
        calibration(calib),
        segmenter(std::move(rgb_segmenter)),
        fusion(calib),
        multipath(calib, opts.multipath),
        crop(opts.fast.bin_crop, calib),
        viewpoint(calib.T_base_depth.translation()),
        saturation_filler(opts.fast.saturation_fill, calib.depth, level_in_depth(calib)),
        smoother(opts.fast.smoothing),
        hole_filler(opts.fast.hole_filling),
        normals(opts.fast.normals),
        grower(opts.fast.region_growing),
        merger(opts.fast.segment_merge, floor_up(calib)),
        concave(opts.fast.concave_split, calib),
        step_splitter(opts.fast.step_split, floor_up(calib)),
        fold_splitter(opts.fast.fold_split),
        plane_fitter(opts.fast.plane_fit),
        outliner(opts.fast.outline, calib),
        seams(opts.fast.seam_split, calib),
        edges(opts.fast.edge_fit, calib),
        overlap_trimmer(opts.fast.overlap_trim),
        paper(opts.paper),
        ranker(opts.ranking, calib.bin) {}

  void localize_fast(const cv::Mat& depth_m, const cv::Mat& amplitude, const cv::Mat& bgr,
                     const SegmentationResult& segmentation, detail::LapTimer& clock, DetectionResult& result,
                     PipelineTrace& trace) const {
    // Saturated patches are filled in the measured depth: the smoothing and the edge fit's refit read it.
    cv::Mat measured = depth_m.clone();
    result.counts["saturated_filled"] = saturation_filler.fill(measured, amplitude);
    // The frame's noise is read before the crop: the flat floor around the bin shows it best (the
    // bin holds more edges), and the smoothing's noise_factor is set for the whole frame's.
    const double noise_m = estimate_depth_noise_m(measured);
    const double sigma_depth_m = smoother.sigma_depth_for_noise(noise_m);
    // A sensor noisier than the growth was set for breaks small tops into fragments.
    const double noise_scale = growth_noise_scale(options.fast.region_growing, noise_m);
    result.counts["outside_bin"] = crop.apply(measured);
    // Smoothing and hole filling only inside the crop: outside it nothing is left to smooth.
    const cv::Rect& roi = crop.roi();
    cv::Mat depth = cv::Mat::zeros(measured.size(), CV_32FC1);
    smoother.smooth(measured(roi), sigma_depth_m).copyTo(depth(roi));
    cv::Mat depth_in_roi = depth(roi);
    result.counts["holes_filled"] = hole_filler.fill(depth_in_roi);
    clock.lap("depth_filter");
    // Points take the RGB segments' labels when there are segments; their colours no stage reads
    // (the edges are read from the image itself), so without segments nothing is projected.
    trace.cloud = fusion.fuse(depth, segmentation.labels.empty() ? cv::Mat() : bgr, segmentation.labels);
    result.counts["cloud_points"] = trace.cloud.valid_count;
    // The unsmoothed depth, for heights across edges: smoothing pulls pixels near an edge towards
    // what lies beyond it.
    const OrganizedCloud raw = fusion.fuse(measured, cv::Mat(), cv::Mat());
    clock.lap("fusion");
    std::vector<Eigen::Vector3f> normal_grid = normals.compute(trace.cloud, viewpoint, noise_scale);
    result.counts["wall_points"] = crop.exclude_walls(trace.cloud, normal_grid);
    clock.lap("normals");
    Regions regions = grower.grow(trace.cloud, normal_grid, noise_scale);
    result.counts["regions"] = static_cast<int>(regions.pixels.size());
    clock.lap("region_growing");
    std::vector<Plane> planes;
    std::vector<std::vector<Eigen::Vector3f>> supports;
    // The pixels each plane was fitted to. A plane is a function of its region's pixels, and the
    // merge and the splits below change a few regions only: a region whose pixels are those of one
    // fitted before (a pixel lies in one region, so its first pixel names that one) keeps its plane.
    std::vector<std::vector<int>> fitted_pixels;
    const auto fit_changed = [&] {
      std::unordered_map<int, std::size_t> fitted_by_first;
      for (std::size_t r = 0; r < fitted_pixels.size(); ++r) {
        if (!fitted_pixels[r].empty()) fitted_by_first.emplace(fitted_pixels[r].front(), r);
      }
      std::vector<Plane> old_planes = std::move(planes);
      std::vector<std::vector<Eigen::Vector3f>> old_supports = std::move(supports);
      const std::size_t count = regions.pixels.size();
      planes.assign(count, Plane{});
      supports.assign(count, {});
      std::vector<int> refit;
      for (std::size_t r = 0; r < count; ++r) {
        const std::vector<int>& pixels = regions.pixels[r];
        const auto same = pixels.empty() ? fitted_by_first.end() : fitted_by_first.find(pixels.front());
        if (same != fitted_by_first.end() && fitted_pixels[same->second] == pixels) {
          planes[r] = old_planes[same->second];
          supports[r] = std::move(old_supports[same->second]);
        } else {
          refit.push_back(static_cast<int>(r));
        }
      }
      for_each_index(static_cast<int>(refit.size()), [&](int k) {
        const auto r = static_cast<std::size_t>(refit[static_cast<std::size_t>(k)]);
        planes[r] = plane_fitter.fit(trace.cloud, regions, refit[static_cast<std::size_t>(k)], Eigen::Vector3d::UnitZ(),
                                     supports[r]);
      });
      fitted_pixels = regions.pixels;
    };
    fit_changed();
    const int joins = merger.merge(trace.cloud, static_cast<int>(segmentation.segments.size()), planes, regions);
    result.counts["fragments_joined"] = joins;
    if (joins > 0) fit_changed();
    const int cuts = concave.split(trace.cloud, raw, planes, regions, bgr);
    result.counts["regions_cut"] = cuts;
    if (cuts > 0) fit_changed();
    const int steps = step_splitter.split(trace.cloud, regions);
    result.counts["regions_cut_by_height"] = steps;
    const int folds = fold_splitter.split(trace.cloud, normal_grid, regions);
    result.counts["regions_cut_at_folds"] = folds;
    if (steps + folds > 0) fit_changed();
    result.counts["planes"] = static_cast<int>(planes.size());
    clock.lap("plane_fit");
    std::vector<Face> faces(regions.pixels.size());
    for_each_index(static_cast<int>(faces.size()), [&](int r) {
      const auto k = static_cast<std::size_t>(r);
      faces[k] = outliner.outline(trace.cloud, regions.pixels[k], planes[k], segmentation);
      faces[k].support = std::move(supports[k]);
    });
    clock.lap("outline");
    std::vector<std::vector<Face>> parts(faces.size());
    for_each_index(static_cast<int>(faces.size()), [&](int r) {
      const auto k = static_cast<std::size_t>(r);
      if (!is_box_face_candidate(faces[k]) || faces[k].rgb_outline) {
        parts[k].push_back(std::move(faces[k]));
        return;
      }
      parts[k] = seams.split(faces[k], bgr);
      for (Face& part : parts[k]) {
        if (part.mask_rgb_polygon.empty()) part.mask_rgb_polygon = outliner.rectangle_in_rgb(part);
      }
    });
    for (std::vector<Face>& split : parts) {
      for (Face& part : split) trace.faces.push_back(std::move(part));
    }
    result.counts["faces_after_seams"] = static_cast<int>(trace.faces.size());
    clock.lap("seam_split");
    // The refit uses the unsmoothed depth.
    std::vector<EdgeFitReport> fitted(trace.faces.size());
    for_each_index(static_cast<int>(trace.faces.size()), [&](int f) {
      Face& face = trace.faces[static_cast<std::size_t>(f)];
      if (!is_box_face_candidate(face)) return;
      fitted[static_cast<std::size_t>(f)] = edges.fit(face, raw, amplitude, bgr, noise_m);
      edges.read_border(face, trace.cloud);
    });
    // A face that took in a strip of its neighbour overlaps the neighbour's own face: it is cut back
    // to that face's side and fitted again.
    std::vector<int> candidates;
    for (std::size_t f = 0; f < trace.faces.size(); ++f) {
      if (is_box_face_candidate(trace.faces[f])) candidates.push_back(static_cast<int>(f));
    }
    const std::vector<int> trimmed = overlap_trimmer.trim(trace.faces, candidates);
    for_each_index(static_cast<int>(trimmed.size()), [&](int k) {
      const auto f = static_cast<std::size_t>(trimmed[static_cast<std::size_t>(k)]);
      fitted[f] = edges.fit(trace.faces[f], raw, amplitude, bgr, noise_m);
      edges.read_border(trace.faces[f], trace.cloud);
    });
    result.counts["faces_trimmed"] = static_cast<int>(trimmed.size());
    int snapped = 0, floor_parallel = 0;
    for (const EdgeFitReport& report : fitted) {
      if (report.sides_snapped > 0) ++snapped;
      if (report.floor_parallel) ++floor_parallel;
    }
    result.counts["faces_edge_fitted"] = snapped;
    result.counts["faces_floor_parallel"] = floor_parallel;
    clock.lap("edge_fit");
  }

  /// Whether ranking.min_seen_px points of `cloud` lie seen_height_m above the bin floor and 20 mm
  /// inside its walls (the walls' own points and their mixed edges lie nearer them).
  bool something_above_floor(const OrganizedCloud& cloud) const {
    if (!calibration.bin || options.ranking.min_seen_px <= 0) return false;
    constexpr double kWallMargin = 0.020;
    const Transform bin_from_base = calibration.bin->T_base_bin.inverse();
    int above = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      if (!cloud.valid(i)) continue;
      const Eigen::Vector3d p = bin_from_base * cloud.points[i].cast<double>();
      if (p.z() > options.ranking.seen_height_m && calibration.bin->over_floor(p, -kWallMargin) &&
          ++above >= options.ranking.min_seen_px) {
        return true;
      }
    }
    return false;
  }

  /// Faces the cup could use: not the walls, not larger than a box, not the bin floor, not a
  /// fragment of too few depth points (the ranking refuses those as noise) nor a strip of a wall.
  bool is_box_face_candidate(const Face& face) const {
    if (face.T_base_face.linear()(2, 2) <= 0.5 || face.length_m >= options.ranking.max_face_size_m) return false;
    if (static_cast<int>(face.support.size()) < options.ranking.min_box_points) return false;
    if (ranker.on_bin_wall(face)) return false;
    if (!calibration.bin) return true;
    const Eigen::Vector3d in_bin = calibration.bin->T_base_bin.inverse() * face.T_base_face.translation();
    return in_bin.z() >= options.ranking.min_box_height_m;
  }

  void localize_paper(const cv::Mat& depth_m, const cv::Mat& bgr, const SegmentationResult& segmentation,
                      detail::LapTimer& clock, DetectionResult& result, PipelineTrace& trace) const {
    trace.cloud = fusion.fuse(depth_m, bgr, segmentation.labels);
    result.counts["fused_points"] = trace.cloud.valid_count;
    clock.lap("fusion");
    std::vector<Points> per_segment(segmentation.segments.size());
    for (std::size_t i = 0; i < trace.cloud.size(); ++i) {
      const int label = trace.cloud.labels[i];
      if (label >= 0 && label < static_cast<int>(per_segment.size()) && trace.cloud.valid(i)) {
        per_segment[static_cast<std::size_t>(label)].push_back(trace.cloud.points[i]);
      }
    }
    clock.lap("mask_cloud");
    std::vector<std::pair<std::string, double>> stage_ms;
    for (std::size_t s = 0; s < per_segment.size(); ++s) {
      Face face;
      if (!paper.localize(per_segment[s], viewpoint, face, stage_ms, result.counts)) continue;
      face.segment = static_cast<int>(s);
      face.mask_rgb_polygon = segmentation.segments[s].polygon;
      trace.faces.push_back(std::move(face));
    }
    for (auto& entry : stage_ms) result.timing_ms.push_back(entry);
    clock.restart_lap();
  }

  PerceptionOptions options;
  CellCalibration calibration;
  std::unique_ptr<Segmenter> segmenter;
  Fusion fusion;
  WallMultipathCorrector multipath;
  BinCrop crop;
  Eigen::Vector3d viewpoint;
  SaturationFiller saturation_filler;
  DepthSmoother smoother;
  HoleFiller hole_filler;
  OrganizedNormals normals;
  RegionGrower grower;
  SegmentMerger merger;
  ConcaveSplitter concave;
  StepSplitter step_splitter;
  FoldSplitter fold_splitter;
  PlaneFitter plane_fitter;
  FaceOutliner outliner;
  SeamSplitter seams;
  EdgeFitter edges;
  OverlapTrimmer overlap_trimmer;
  PaperLocalizer paper;
  PickRanker ranker;
};

Pipeline::Pipeline(const PerceptionOptions& options, const CellCalibration& calibration,
                   std::unique_ptr<Segmenter> segmenter)
    : options_(options), roi_(bin_roi_in_rgb(calibration)) {
  schema::validate(options_, "perception");
  const bool wants_segmenter = options_.profile == "paper" || options_.fast.use_segmenter;
  if (!segmenter && wants_segmenter) segmenter = make_segmenter(options_.profile, options_.segmentation);
  impl_ = std::make_unique<Impl>(options_, calibration, std::move(segmenter));
}

Pipeline::~Pipeline() = default;

DetectionResult Pipeline::detect(const FrameSet& frames, PipelineTrace* trace_out) const {
  DetectionResult result;
  PipelineTrace local_trace;
  PipelineTrace& trace = trace_out ? *trace_out : local_trace;
  trace = PipelineTrace{};
  detail::LapTimer clock(result.timing_ms);
  const CellCalibration& calibration = impl_->calibration;
  const cv::Mat& depth = frames.depth.depth;
  if (depth.empty() || depth.type() != CV_16UC1 || depth.cols != calibration.depth.width ||
      depth.rows != calibration.depth.height) {
    result.termination = "depth frame missing or not " + std::to_string(calibration.depth.width) + "x" +
                         std::to_string(calibration.depth.height) + " 16-bit";
    clock.total("total");
    return result;
  }
  const cv::Mat& bgr = frames.rgb.bgr;
  const bool have_rgb =
      !bgr.empty() && bgr.type() == CV_8UC3 && bgr.cols == calibration.rgb.width && bgr.rows == calibration.rgb.height;
  if (have_rgb && impl_->segmenter) {
    trace.segmentation = impl_->segmenter->segment(bgr, roi_);
  }
  result.counts["segments"] = static_cast<int>(trace.segmentation.segments.size());
  clock.lap("segmentation");
  const double unit = frames.depth.depth_unit_m > 0.0 ? frames.depth.depth_unit_m : calibration.depth_unit_m;
  cv::Mat depth_m = depth_to_metres(depth, unit, options_.depth_range);
  if (cv::countNonZero(depth_m) == 0) {
    result.termination = "empty depth frame";
    clock.total("total");
    return result;
  }
  if (impl_->multipath.enabled()) {
    result.counts["multipath_corrected"] = impl_->multipath.correct(depth_m);
    clock.lap("multipath");
  }
  const cv::Mat no_rgb;
  if (options_.profile == "paper") {
    impl_->localize_paper(depth_m, have_rgb ? bgr : no_rgb, trace.segmentation, clock, result, trace);
  } else {
    impl_->localize_fast(depth_m, frames.depth.amplitude, have_rgb ? bgr : no_rgb, trace.segmentation, clock, result,
                         trace);
  }
  RankingSummary ranking = impl_->ranker.rank(trace.faces);
  trace.verdicts = std::move(ranking.verdicts);
  clock.lap("ranking");
  result.candidates = ranking.candidates;
  int background = 0;
  for (const auto& [reason, count] : ranking.rejected) {
    result.counts["rejected_" + reason] = count;
    if (reason == "noise" || reason == "floor" || reason == "bin_wall" || reason == "too_large") background += count;
  }
  result.counts["faces"] = static_cast<int>(trace.faces.size());
  result.boxes_seen = static_cast<int>(trace.faces.size()) - background;
  if (result.boxes_seen == 0) result.boxes_seen = impl_->something_above_floor(trace.cloud) ? 1 : 0;
  result.termination = "ok";
  clock.total("total");
  return result;
}

}  // namespace binpick::vision
