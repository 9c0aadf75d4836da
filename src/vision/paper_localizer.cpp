#include "binpick/vision/paper_localizer.hpp"

#include <cmath>
#include <numeric>

#include "lap_timer.hpp"
#include <Eigen/Eigenvalues>
#include <pcl/features/don.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <pcl/surface/mls.h>

namespace binpick::vision {

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

Cloud::Ptr to_pcl(const Points& points) {
  auto cloud = std::make_shared<Cloud>();
  cloud->reserve(points.size());
  for (const auto& p : points) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  return cloud;
}

template <class PointT>
Points from_pcl(const pcl::PointCloud<PointT>& cloud) {
  Points points;
  points.reserve(cloud.size());
  for (const auto& p : cloud) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) points.emplace_back(p.x, p.y, p.z);
  }
  return points;
}

}  // namespace

Points VoxelGridFilter::apply(const Points& points) const {
  if (points.empty()) return {};
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(to_pcl(points));
  const auto leaf = static_cast<float>(options_.leaf_m);
  grid.setLeafSize(leaf, leaf, leaf);
  Cloud out;
  grid.filter(out);
  return from_pcl(out);
}

Points StatisticalOutlierFilter::apply(const Points& points) const {
  if (static_cast<int>(points.size()) <= options_.mean_k) return points;
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> filter;
  filter.setInputCloud(to_pcl(points));
  filter.setMeanK(options_.mean_k);
  filter.setStddevMulThresh(options_.stddev_mul);
  Cloud out;
  filter.filter(out);
  return from_pcl(out);
}

Points MlsResampler::apply(const Points& points) const {
  if (points.size() < 10) return points;
  pcl::MovingLeastSquares<pcl::PointXYZ, pcl::PointXYZ> mls;
  mls.setInputCloud(to_pcl(points));
  mls.setSearchMethod(std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
  mls.setSearchRadius(options_.search_radius_m);
  mls.setPolynomialOrder(options_.polynomial_order);
  mls.setComputeNormals(false);
  Cloud out;
  mls.process(out);
  return from_pcl(out);
}

Points DonFilter::apply(const Points& points, const Eigen::Vector3d& viewpoint) const {
  if (points.size() < 10) return points;
  const Cloud::Ptr cloud = to_pcl(points);
  auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  tree->setInputCloud(cloud);
  const auto normals_at = [&](double radius) {
    pcl::NormalEstimation<pcl::PointXYZ, pcl::PointNormal> estimation;
    estimation.setInputCloud(cloud);
    estimation.setSearchMethod(tree);
    estimation.setRadiusSearch(radius);
    estimation.setViewPoint(static_cast<float>(viewpoint.x()), static_cast<float>(viewpoint.y()),
                            static_cast<float>(viewpoint.z()));
    auto normals = std::make_shared<pcl::PointCloud<pcl::PointNormal>>();
    estimation.compute(*normals);
    return normals;
  };
  const auto small = normals_at(options_.small_radius_m);
  const auto large = normals_at(options_.large_radius_m);
  pcl::DifferenceOfNormalsEstimation<pcl::PointXYZ, pcl::PointNormal, pcl::PointNormal> don;
  don.setInputCloud(cloud);
  don.setNormalScaleSmall(small);
  don.setNormalScaleLarge(large);
  pcl::PointCloud<pcl::PointNormal> result;
  if (!don.initCompute()) return points;
  result.resize(cloud->size());
  don.computeFeature(result);
  Points kept;
  kept.reserve(points.size());
  for (std::size_t i = 0; i < result.size(); ++i) {
    // The DoN magnitude lands in `curvature`; NaN where a scale had too few neighbours.
    const float magnitude = result[i].curvature;
    if (std::isfinite(magnitude) && magnitude <= static_cast<float>(options_.max_magnitude)) kept.push_back(points[i]);
  }
  return kept;
}

std::vector<PlaneSet> IterativeRansac::apply(const Points& cluster, const Eigen::Vector3d& up) const {
  std::vector<PlaneSet> planes;
  Points remaining = cluster;
  const auto stop_below = static_cast<std::size_t>(options_.stop_remaining_share * static_cast<double>(cluster.size()));
  while (static_cast<int>(planes.size()) < options_.max_planes &&
         static_cast<int>(remaining.size()) >= options_.min_inliers && remaining.size() > stop_below) {
    pcl::SACSegmentation<pcl::PointXYZ> ransac;  // fixed seed: deterministic
    ransac.setModelType(pcl::SACMODEL_PLANE);
    ransac.setMethodType(pcl::SAC_RANSAC);
    ransac.setDistanceThreshold(options_.distance_m);
    ransac.setMaxIterations(options_.max_iterations);
    ransac.setOptimizeCoefficients(true);
    ransac.setInputCloud(to_pcl(remaining));
    pcl::PointIndices inliers;
    pcl::ModelCoefficients coefficients;
    ransac.segment(inliers, coefficients);
    if (static_cast<int>(inliers.indices.size()) < options_.min_inliers) break;
    PlaneSet set;
    std::vector<char> taken(remaining.size(), 0);
    for (const int i : inliers.indices) {
      taken[static_cast<std::size_t>(i)] = 1;
      set.inliers.push_back(remaining[static_cast<std::size_t>(i)]);
    }
    set.plane = fit_plane(set.inliers, up);
    Points rest;
    rest.reserve(remaining.size() - set.inliers.size());
    for (std::size_t i = 0; i < remaining.size(); ++i) {
      if (!taken[i]) rest.push_back(remaining[i]);
    }
    remaining = std::move(rest);
    planes.push_back(std::move(set));
  }
  return planes;
}

std::vector<PlaneSet> PlaneMerger::apply(std::vector<PlaneSet> planes, const Eigen::Vector3d& up) const {
  const double cos_max = std::cos(deg_to_rad(options_.max_angle_deg));
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t a = 0; a < planes.size() && !merged; ++a) {
      for (std::size_t b = a + 1; b < planes.size() && !merged; ++b) {
        const Plane& pa = planes[a].plane;
        const Plane& pb = planes[b].plane;
        if (std::abs(pa.normal.dot(pb.normal)) < cos_max) continue;
        if (std::abs(pa.distance(pb.centroid)) > options_.max_offset_m) continue;
        if ((pa.centroid - pb.centroid).norm() > options_.max_centroid_distance_m) continue;
        planes[a].inliers.insert(planes[a].inliers.end(), planes[b].inliers.begin(), planes[b].inliers.end());
        planes[a].plane = fit_plane(planes[a].inliers, up);
        planes.erase(planes.begin() + static_cast<std::ptrdiff_t>(b));
        merged = true;
      }
    }
  }
  return planes;
}

bool PaperLocalizer::localize(const Points& segment_cloud, const Eigen::Vector3d& viewpoint, Face& face,
                              std::vector<std::pair<std::string, double>>& timing_ms,
                              std::map<std::string, int>& counts) const {
  if (static_cast<int>(segment_cloud.size()) < options_.min_segment_points) return false;
  detail::LapTimer clock(timing_ms);
  const Points voxels = VoxelGridFilter(options_.voxel_grid).apply(segment_cloud);
  clock.accumulate("voxel_grid");
  const Points inliers = StatisticalOutlierFilter(options_.outlier_removal).apply(voxels);
  clock.accumulate("outlier_removal");
  const Points smooth = MlsResampler(options_.mls).apply(inliers);
  clock.accumulate("mls");
  const Points flat = DonFilter(options_.don).apply(smooth, viewpoint);
  clock.accumulate("don");
  counts["cloud_points"] += static_cast<int>(flat.size());
  const HdbscanResult clusters = hdbscan(flat, options_.hdbscan);
  clock.accumulate("hdbscan");
  counts["clusters"] += clusters.cluster_count;

  // Up is towards the sensor: faces seen by the camera point at it.
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  std::vector<Points> members(static_cast<std::size_t>(clusters.cluster_count));
  for (std::size_t i = 0; i < flat.size(); ++i) {
    const int label = clusters.labels[i];
    if (label >= 0) members[static_cast<std::size_t>(label)].push_back(flat[i]);
  }
  std::vector<PlaneSet> planes;
  const IterativeRansac ransac(options_.ransac);
  for (const Points& cluster : members) {
    std::vector<PlaneSet> found = ransac.apply(cluster, up);
    for (auto& p : found) planes.push_back(std::move(p));
  }
  clock.accumulate("ransac");
  counts["planes"] += static_cast<int>(planes.size());
  planes = PlaneMerger(options_.plane_merge).apply(std::move(planes), up);
  clock.accumulate("plane_merge");
  if (planes.empty()) return false;
  // One box per segment: its top face is the largest plane.
  const auto top = std::max_element(planes.begin(), planes.end(), [](const PlaneSet& a, const PlaneSet& b) {
    return a.inliers.size() < b.inliers.size();
  });
  const Plane& plane = top->plane;
  // Mean Shift starts from the inliers' mean, which is the plane's centroid (fit_plane of them).
  const MeanShiftResult mode = mean_shift_mode(top->inliers, plane.centroid, options_.mean_shift);
  clock.accumulate("mean_shift");

  // Frame: z = the plane normal, x = the principal in-plane axis of the inliers.
  const Eigen::Vector3d& n = plane.normal;
  const Eigen::Vector3d centre = mode.mode - n * plane.distance(mode.mode);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : top->inliers) {
    Eigen::Vector3d d = p.cast<double>() - centre;
    d -= n * n.dot(d);
    scatter += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
  const Eigen::Vector3d x_axis = (solver.eigenvectors().col(2) - n * n.dot(solver.eigenvectors().col(2))).normalized();
  const Eigen::Vector3d y_axis = n.cross(x_axis);
  double x_lo = 0.0, x_hi = 0.0, y_lo = 0.0, y_hi = 0.0;
  for (const auto& p : top->inliers) {
    const Eigen::Vector3d d = p.cast<double>() - centre;
    x_lo = std::min(x_lo, d.dot(x_axis));
    x_hi = std::max(x_hi, d.dot(x_axis));
    y_lo = std::min(y_lo, d.dot(y_axis));
    y_hi = std::max(y_hi, d.dot(y_axis));
  }
  face.T_base_face = Transform::Identity();
  face.T_base_face.linear().col(0) = x_axis;
  face.T_base_face.linear().col(1) = y_axis;
  face.T_base_face.linear().col(2) = n;
  face.T_base_face.translation() = centre;
  face.length_m = x_hi - x_lo;
  face.width_m = y_hi - y_lo;
  face.rms_m = plane.rms_m;
  face.support = top->inliers;
  const double fit_quality = std::exp(-(plane.rms_m / 0.004) * (plane.rms_m / 0.004));
  const double share =
      static_cast<double>(top->inliers.size()) / static_cast<double>(std::max<std::size_t>(1, flat.size()));
  face.confidence = std::clamp(0.5 * fit_quality + 0.5 * share, 0.0, 1.0);
  clock.accumulate("face_frame");
  return true;
}

}  // namespace binpick::vision
