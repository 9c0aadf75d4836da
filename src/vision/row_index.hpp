#pragma once
// Row-major indices into the flat per-line arrays of the grid and line searches.

#include <cstddef>

namespace binpick::vision::detail {

/// Index of element `column` of row `row` in a row-major array `width` wide; widened before the
/// product, so that no int multiply can overflow first.
inline std::size_t row_index(int row, int width, int column = 0) {
  return static_cast<std::size_t>(row) * static_cast<std::size_t>(width) + static_cast<std::size_t>(column);
}

}  // namespace binpick::vision::detail
