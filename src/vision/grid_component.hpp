#pragma once
// The 4-connected part of an organized grid around a seed pixel, over the pixels a predicate
// admits: the step and fold splits keep the largest such part of each level or group.

#include <cstdint>
#include <vector>

#include "binpick/vision/fusion.hpp"

namespace binpick::vision::detail {

/// Fills `component` with the pixels 4-connected to `seed` on the grid of `cloud` for which
/// `admits(index)` holds, seed first, and marks them in `visited` (one flag per grid pixel;
/// marked pixels are not entered again). The seed must be admitted and not yet visited.
template <class Admits>
void grow_component(const OrganizedCloud& cloud, int seed, Admits admits, std::vector<std::uint8_t>& visited,
                    std::vector<int>& component) {
  component.assign(1, seed);
  visited[static_cast<std::size_t>(seed)] = 1;
  for (std::size_t head = 0; head < component.size(); ++head) {
    const int u = component[head] % cloud.width, v = component[head] / cloud.width;
    const int neighbours[4][2] = {{u + 1, v}, {u - 1, v}, {u, v + 1}, {u, v - 1}};
    for (const auto& q : neighbours) {
      if (q[0] < 0 || q[1] < 0 || q[0] >= cloud.width || q[1] >= cloud.height) continue;
      const int j = cloud.index(q[0], q[1]);
      if (visited[static_cast<std::size_t>(j)] || !admits(j)) continue;
      visited[static_cast<std::size_t>(j)] = 1;
      component.push_back(j);
    }
  }
}

}  // namespace binpick::vision::detail
