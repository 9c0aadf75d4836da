#pragma once
// A hand-made organized grid holding one region, for the region splitters' tests: heights
// height(u, v) on 6.5 mm pixels (a ToF pixel at the bin) plus Gaussian noise of a fixed seed.

#include <random>

#include "binpick/vision/organized.hpp"

namespace binpick::vision::testing {

constexpr int kWidth = 40, kHeight = 30;
constexpr double kPitch = 0.0065;

struct RegionGrid {
  OrganizedCloud cloud;
  Regions regions;

  template <class Height>
  RegionGrid(Height height, double noise_m, unsigned seed) {
    cloud.width = kWidth;
    cloud.height = kHeight;
    std::mt19937 random(seed);
    std::normal_distribution<double> noise(0.0, noise_m);
    regions.pixels.emplace_back();
    for (int v = 0; v < kHeight; ++v) {
      for (int u = 0; u < kWidth; ++u) {
        cloud.points.emplace_back(static_cast<float>(u * kPitch), static_cast<float>(v * kPitch),
                                  static_cast<float>(height(u, v) + noise(random)));
        regions.pixels[0].push_back(cloud.index(u, v));
      }
    }
    cloud.valid_count = kWidth * kHeight;
    regions.id.assign(cloud.points.size(), 0);
  }
};

}  // namespace binpick::vision::testing
