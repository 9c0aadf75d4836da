#include "binpick/vision/multipath.hpp"

#include <algorithm>
#include <cmath>

#include "parallel.hpp"

namespace binpick::vision {

WallMultipathCorrector::WallMultipathCorrector(const CellCalibration& calibration,
                                               const WallMultipathOptions& options) {
  const CameraIntrinsics& depth = calibration.depth;
  enabled_ = options.wall_bias_mm > 0.0 && calibration.bin.has_value() && depth.width > 0 && depth.height > 0 &&
             depth.fx > 0.0 && depth.fy > 0.0;
  if (!enabled_) return;
  const BinGeometry& bin = *calibration.bin;
  const Transform T_bin_depth = bin.T_base_bin.inverse() * calibration.T_base_depth;
  bin_rotation_ = T_bin_depth.linear().cast<float>();
  bin_translation_ = T_bin_depth.translation().cast<float>();
  half_length_m_ = static_cast<float>(bin.size.x() / 2.0);
  half_width_m_ = static_cast<float>(bin.size.y() / 2.0);
  rim_height_m_ = static_cast<float>(bin.size.z());
  // Tabulated to 8 decay lengths (the bias is then below 0.04 % of the wall's) in steps of 1/200 of
  // one: the nearest entry is within 0.25 % of the exponential, a few micrometres.
  inverse_lut_step_ = static_cast<float>(200.0 / options.decay_m);
  bias_lut_.resize(1601);
  for (std::size_t i = 0; i < bias_lut_.size(); ++i) {
    bias_lut_[i] = static_cast<float>(options.wall_bias_mm * 0.001 * std::exp(-static_cast<double>(i) / 200.0));
  }
  bias_lut_.back() = 0.0f;
  bin_rays_.resize(static_cast<std::size_t>(depth.width) * static_cast<std::size_t>(depth.height));
  ray_lengths_.resize(bin_rays_.size());
  for (int v = 0; v < depth.height; ++v) {
    for (int u = 0; u < depth.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v * depth.width + u);
      const Eigen::Vector3f ray = depth.unproject({u, v}).cast<float>();
      // Turned once here: a point of depth z lies at bin_rays_[i] * z + bin_translation_.
      bin_rays_[i] = bin_rotation_ * ray;
      ray_lengths_[i] = ray.norm();
    }
  }
}

std::optional<float> WallMultipathCorrector::bias_in_bin(const Eigen::Vector3f& p) const {
  const float to_wall = std::min(half_length_m_ - std::abs(p.x()), half_width_m_ - std::abs(p.y()));
  if (to_wall <= 0.0f || p.z() >= rim_height_m_) return std::nullopt;
  const int step =
      std::min(static_cast<int>(to_wall * inverse_lut_step_ + 0.5f), static_cast<int>(bias_lut_.size()) - 1);
  return bias_lut_[static_cast<std::size_t>(step)];
}

double WallMultipathCorrector::range_bias_m(const Eigen::Vector3d& p_depth) const {
  if (!enabled_) return 0.0;
  return static_cast<double>(bias_in_bin(bin_rotation_ * p_depth.cast<float>() + bin_translation_).value_or(0.0f));
}

int WallMultipathCorrector::correct(cv::Mat& depth_m) const {
  if (!enabled_ || depth_m.type() != CV_32FC1 || static_cast<std::size_t>(depth_m.total()) != bin_rays_.size())
    return 0;
  std::vector<int> changed(static_cast<std::size_t>(depth_m.rows), 0);
  detail::for_each_index(depth_m.rows, [&](int v) {
    auto* row = depth_m.ptr<float>(v);
    for (int u = 0; u < depth_m.cols; ++u) {
      const float z = row[u];
      if (!(z > 0.0f)) continue;
      const std::size_t i = static_cast<std::size_t>(v * depth_m.cols + u);
      const std::optional<float> bias = bias_in_bin(bin_rays_[i] * z + bin_translation_);
      if (!bias) continue;
      // The bias lies along the ray: depth shrinks by range bias / |ray|.
      row[u] = z - *bias / ray_lengths_[i];
      ++changed[static_cast<std::size_t>(v)];
    }
  });
  int total = 0;
  for (const int n : changed) total += n;
  return total;
}

WallMultipathFit fit_wall_multipath(const std::vector<cv::Mat>& depth_m, const CellCalibration& calibration,
                                    const WallMultipathFitOptions& options) {
  WallMultipathFit fit;
  if (!calibration.bin) {
    fit.why_not = "the calibration has no bin";
    return fit;
  }
  const CameraIntrinsics& intrinsics = calibration.depth;
  const BinGeometry& bin = *calibration.bin;
  const Transform T_bin_depth = bin.T_base_bin.inverse() * calibration.T_base_depth;
  const double half_length = bin.size.x() / 2.0;
  const double half_width = bin.size.y() / 2.0;
  const auto steps = static_cast<std::size_t>(std::ceil(std::min(half_length, half_width) / fit.profile_step_m));
  std::vector<double> sum(steps, 0.0);
  fit.profile_count.assign(steps, 0);
  // Each reading: distance d of its ray's floor point to the nearest wall, range residual e.
  std::vector<double> distances;
  std::vector<double> residuals;
  for (const cv::Mat& depth : depth_m) {
    if (depth.type() != CV_32FC1 || depth.cols != intrinsics.width || depth.rows != intrinsics.height) continue;
    for (int v = 0; v < depth.rows; ++v) {
      const auto* row = depth.ptr<float>(v);
      for (int u = 0; u < depth.cols; ++u) {
        if (!(row[u] > 0.0f)) continue;
        const Eigen::Vector3d ray = intrinsics.unproject({u, v});
        const Eigen::Vector3d direction = T_bin_depth.linear() * ray;
        if (direction.z() >= -1e-6) continue;  // never meets the floor
        const double floor_depth = -T_bin_depth.translation().z() / direction.z();
        const Eigen::Vector3d floor_point = T_bin_depth.translation() + direction * floor_depth;
        const double d = std::min(half_length - std::abs(floor_point.x()), half_width - std::abs(floor_point.y()));
        const double residual = (static_cast<double>(row[u]) - floor_depth) * ray.norm();
        if (d < options.min_wall_distance_m || std::abs(residual) > options.max_residual_m) continue;
        distances.push_back(d);
        residuals.push_back(residual);
        const auto step = std::min(static_cast<std::size_t>(d / fit.profile_step_m), steps - 1);
        sum[step] += residual;
        ++fit.profile_count[step];
      }
    }
  }
  fit.points = static_cast<int>(residuals.size());
  fit.profile_mm.resize(steps);
  for (std::size_t k = 0; k < steps; ++k) {
    fit.profile_mm[k] = fit.profile_count[k] > 0 ? 1000.0 * sum[k] / fit.profile_count[k] : 0.0;
  }
  if (fit.points < options.min_points) {
    fit.why_not = std::to_string(fit.points) + " floor readings inside the bin (at least " +
                  std::to_string(options.min_points) + " wanted): is the bin empty and the calibration right?";
    return fit;
  }
  // e = offset + bias * exp(-d / decay): linear in offset and bias for each decay, which is searched on
  // a logarithmic grid (2 % steps).
  double sum_e = 0.0, sum_ee = 0.0;
  for (const double e : residuals) {
    sum_e += e;
    sum_ee += e * e;
  }
  const double n = static_cast<double>(residuals.size());
  double best_sse = sum_ee - sum_e * sum_e / n;  // no multipath: the offset alone
  fit.floor_offset_mm = 1000.0 * sum_e / n;
  for (double decay = options.min_decay_m; decay <= options.max_decay_m; decay *= 1.02) {
    double sum_g = 0.0, sum_gg = 0.0, sum_ge = 0.0;
    for (std::size_t i = 0; i < residuals.size(); ++i) {
      const double g = std::exp(-distances[i] / decay);
      sum_g += g;
      sum_gg += g * g;
      sum_ge += g * residuals[i];
    }
    const double determinant = n * sum_gg - sum_g * sum_g;
    if (determinant <= 1e-12 * n * n) continue;
    const double bias = (n * sum_ge - sum_g * sum_e) / determinant;
    const double offset = (sum_e - bias * sum_g) / n;
    const double sse = sum_ee - offset * sum_e - bias * sum_ge;
    if (sse < best_sse) {
      best_sse = sse;
      fit.wall_bias_mm = 1000.0 * bias;
      fit.decay_m = decay;
      fit.floor_offset_mm = 1000.0 * offset;
    }
  }
  fit.rms_mm = 1000.0 * std::sqrt(std::max(0.0, best_sse) / n);
  fit.ok = true;
  return fit;
}

}  // namespace binpick::vision
