// The spatial cut: recursive bisection at the median along the longest side
// of the points' box, so tiles hold equal vertex counts (to one vertex)
// whatever the sampling density.
#include "core/tile/tile_files.h"

#include "core/errors.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace bmd::tile {

namespace {

struct Cutter {
  const std::vector<Vec3>& p;
  std::vector<int>& tile_of;
  std::vector<std::array<double, 6>>& cells;
  int next_tile = 0;

  void cut(std::vector<int>::iterator b, std::vector<int>::iterator e, int n, std::array<double, 6> cell) {
    if (n == 1) {
      for (auto it = b; it != e; ++it) tile_of[static_cast<std::size_t>(*it)] = next_tile;
      cells.push_back(cell);
      ++next_tile;
      return;
    }
    Vec3 lo(std::numeric_limits<double>::max()), hi(std::numeric_limits<double>::lowest());
    for (auto it = b; it != e; ++it) lo.minimize(p[static_cast<std::size_t>(*it)]), hi.maximize(p[static_cast<std::size_t>(*it)]);
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (hi[k] - lo[k] > hi[axis] - lo[axis]) axis = k;
    const int nl = n / 2;
    const auto count = e - b;
    auto mid = b + count * nl / n;
    // A strict total order (coordinate, then index): the split is the same on every run.
    auto less = [&](int a, int c) {
      const double x = p[static_cast<std::size_t>(a)][axis], y = p[static_cast<std::size_t>(c)][axis];
      return x < y || (x == y && a < c);
    };
    std::array<double, 6> left = cell, right = cell;
    if (mid != e) {
      std::nth_element(b, mid, e, less);
      const double split = p[static_cast<std::size_t>(*mid)][axis];
      left[3 + axis] = split;
      right[axis] = split;
    }
    cut(b, mid, nl, left);
    cut(mid, e, n - nl, right);
  }
};

}  // namespace

std::vector<std::array<double, 6>> partition(const std::vector<Vec3>& points, int n, std::vector<int>& tile_of) {
  if (n < 1) throw InvalidArgument("tiles must be >= 1 (got " + std::to_string(n) + ")");
  if (static_cast<std::size_t>(n) > points.size())
    throw InvalidArgument("cannot cut " + std::to_string(points.size()) + " vertices into " + std::to_string(n) +
                          " tiles");
  std::vector<int> idx(points.size());
  std::iota(idx.begin(), idx.end(), 0);
  tile_of.assign(points.size(), -1);
  std::vector<std::array<double, 6>> cells;
  const double inf = std::numeric_limits<double>::infinity();
  Cutter c{points, tile_of, cells};
  c.cut(idx.begin(), idx.end(), n, {-inf, -inf, -inf, inf, inf, inf});
  return cells;
}

}  // namespace bmd::tile
