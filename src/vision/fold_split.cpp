#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "grid_component.hpp"

#include "binpick/vision/face.hpp"
#include "binpick/vision/organized.hpp"

namespace binpick::vision {

namespace {

/// The mean of the unit normals `normals[i]` for the pixels `i` in `pixels` of `group` (by
/// `labels`), normalised; zero when none.
Eigen::Vector3d mean_normal(const std::vector<int>& pixels, const std::vector<std::uint8_t>& labels, std::uint8_t group,
                            const std::vector<Eigen::Vector3f>& normals) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < pixels.size(); ++k) {
    if (labels[k] == group) sum += normals[static_cast<std::size_t>(pixels[k])].cast<double>();
  }
  const double norm = sum.norm();
  return norm > 0.0 ? Eigen::Vector3d(sum / norm) : Eigen::Vector3d::Zero();
}

}  // namespace

int FoldSplitter::split(const OrganizedCloud& cloud, const std::vector<Eigen::Vector3f>& normals,
                        Regions& regions) const {
  if (!options_.enabled || normals.size() != cloud.size()) return 0;
  const double min_cos = std::cos(options_.min_angle_deg * 3.14159265358979323846 / 180.0);
  constexpr std::uint8_t kNone = 2;  // a pixel without a normal is in neither group
  int cuts = 0;
  const std::size_t count = regions.pixels.size();
  std::vector<std::uint8_t> labels;
  std::vector<int> component;
  // Per grid pixel, reset after each region: the group it is in (-1: none) and whether it was met.
  std::vector<int> group_of(cloud.size(), -1);
  std::vector<std::uint8_t> visited(cloud.size(), 0);
  for (std::size_t r = 0; r < count; ++r) {
    const std::vector<int>& pixels = regions.pixels[r];
    const auto n = static_cast<int>(pixels.size());
    if (n < 2 * options_.min_part_px || n > options_.max_region_px) continue;
    // Seeds: the normal farthest from the region's mean, then the one farthest from that.
    labels.assign(pixels.size(), 0);
    for (std::size_t k = 0; k < pixels.size(); ++k) {
      if (!normals[static_cast<std::size_t>(pixels[k])].allFinite()) labels[k] = kNone;
    }
    const Eigen::Vector3d mean = mean_normal(pixels, labels, 0, normals);
    if (mean.isZero()) continue;
    const auto farthest_from = [&](const Eigen::Vector3d& from) {
      double lowest = 2.0;
      Eigen::Vector3d found = from;
      for (std::size_t k = 0; k < pixels.size(); ++k) {
        if (labels[k] == kNone) continue;
        const Eigen::Vector3d normal = normals[static_cast<std::size_t>(pixels[k])].cast<double>();
        if (normal.dot(from) < lowest) {
          lowest = normal.dot(from);
          found = normal;
        }
      }
      return found;
    };
    Eigen::Vector3d a = farthest_from(mean);
    Eigen::Vector3d b = farthest_from(a);
    if (a.dot(b) > min_cos) continue;  // no two normals that far apart: one plane
    // Two-means on the normals (a few rounds settle it: the groups are far apart or not at all).
    constexpr int kRounds = 5;
    for (int round = 0; round < kRounds; ++round) {
      for (std::size_t k = 0; k < pixels.size(); ++k) {
        if (labels[k] == kNone) continue;
        const Eigen::Vector3d normal = normals[static_cast<std::size_t>(pixels[k])].cast<double>();
        labels[k] = normal.dot(a) >= normal.dot(b) ? 0 : 1;
      }
      a = mean_normal(pixels, labels, 0, normals);
      b = mean_normal(pixels, labels, 1, normals);
      if (a.isZero() || b.isZero()) break;
    }
    if (a.isZero() || b.isZero() || a.dot(b) > min_cos) continue;
    // Each group's largest 4-connected part on the grid.
    for (std::size_t k = 0; k < pixels.size(); ++k) {
      if (labels[k] != kNone) group_of[static_cast<std::size_t>(pixels[k])] = labels[k];
    }
    std::vector<int> parts[2];
    for (const int seed : pixels) {
      const int group = group_of[static_cast<std::size_t>(seed)];
      if (group < 0 || visited[static_cast<std::size_t>(seed)]) continue;
      detail::grow_component(
          cloud, seed, [&](int j) { return group_of[static_cast<std::size_t>(j)] == group; }, visited, component);
      std::vector<int>& part = parts[group];
      if (component.size() > part.size()) part.swap(component);
    }
    for (const int i : pixels) {
      group_of[static_cast<std::size_t>(i)] = -1;
      visited[static_cast<std::size_t>(i)] = 0;
    }
    if (static_cast<int>(parts[0].size()) < options_.min_part_px ||
        static_cast<int>(parts[1].size()) < options_.min_part_px) {
      continue;
    }
    // The parts' planes, fitted to their points, must be as far apart as their normals: the
    // normals of a small noisy face also fall in two halves, its points on one plane.
    const auto plane_of = [&](const std::vector<int>& part) {
      std::vector<Eigen::Vector3f> points;
      points.reserve(part.size());
      for (const int i : part) points.push_back(cloud.points[static_cast<std::size_t>(i)]);
      return fit_plane(points, mean);
    };
    if (plane_of(parts[0]).normal.dot(plane_of(parts[1]).normal) > min_cos) continue;
    for (const int i : pixels) regions.id[static_cast<std::size_t>(i)] = -1;
    const int id = static_cast<int>(regions.pixels.size());
    for (const int i : parts[0]) regions.id[static_cast<std::size_t>(i)] = static_cast<int>(r);
    for (const int i : parts[1]) regions.id[static_cast<std::size_t>(i)] = id;
    regions.pixels[r] = std::move(parts[0]);
    regions.pixels.push_back(std::move(parts[1]));
    ++cuts;
  }
  return cuts;
}

}  // namespace binpick::vision
