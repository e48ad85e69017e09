#include "world/distance_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ipsim::world {

namespace {

constexpr double kFar = 1e20;

/// The squared distance transform of one line of samples f (Felzenszwalb and Huttenlocher,
/// "Distance transforms of sampled functions", 2012): d[q] = min_p (q - p)² + f[p], by the lower
/// envelope of the parabolas rooted at the samples.
void SquaredDistanceLine(const std::vector<double>& f, std::vector<double>* d,
                         std::vector<int>* roots, std::vector<double>* bounds) {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  const int n = static_cast<int>(f.size());
  roots->assign(n, 0);
  bounds->assign(n + 1, kInfinity);
  (*bounds)[0] = -kInfinity;
  int k = 0;
  for (int q = 1; q < n; ++q) {
    // Finite samples keep s finite, so the first bound (minus infinity) is never passed.
    double s = 0.0;
    while (true) {
      const int r = (*roots)[k];
      s = ((f[q] + double(q) * q) - (f[r] + double(r) * r)) / (2.0 * (q - r));
      if (s > (*bounds)[k]) break;
      --k;
    }
    ++k;
    (*roots)[k] = q;
    (*bounds)[k] = s;
    (*bounds)[k + 1] = kInfinity;
  }
  d->assign(n, 0.0);
  k = 0;
  for (int q = 0; q < n; ++q) {
    while ((*bounds)[k + 1] < q) ++k;
    const int r = (*roots)[k];
    (*d)[q] = double(q - r) * (q - r) + f[r];
  }
}

/// Per cell the squared distance (in cells) to the nearest cell where `feature` is true.
std::vector<double> SquaredDistanceTransform(const Eigen::Vector3i& dims,
                                             const std::vector<bool>& feature) {
  const std::size_t nx = dims.x(), ny = dims.y(), nz = dims.z();
  std::vector<double> g(feature.size());
  for (std::size_t c = 0; c < feature.size(); ++c) g[c] = feature[c] ? 0.0 : kFar;
  std::vector<double> line, out, bounds;
  std::vector<int> roots;
  const auto pass = [&](std::size_t count, std::size_t stride, auto first_of) {
    // One pass along the axis with `count` samples `stride` apart, every line of it.
    const std::size_t lines = g.size() / count;
    line.resize(count);
    for (std::size_t l = 0; l < lines; ++l) {
      const std::size_t first = first_of(l);
      for (std::size_t i = 0; i < count; ++i) line[i] = g[first + i * stride];
      SquaredDistanceLine(line, &out, &roots, &bounds);
      for (std::size_t i = 0; i < count; ++i) g[first + i * stride] = out[i];
    }
  };
  pass(nx, 1, [&](std::size_t l) { return l * nx; });
  pass(ny, nx, [&](std::size_t l) { return (l / nx) * nx * ny + l % nx; });
  pass(nz, nx * ny, [&](std::size_t l) { return l; });
  return g;
}

}  // namespace

SignedDistanceGrid SignedDistanceGrid::FromOccupancy(const Eigen::Vector3d& origin_F, double cell,
                                                     const Eigen::Vector3i& dims,
                                                     const std::vector<std::uint8_t>& solid) {
  if (!(cell > 0.0)) throw std::invalid_argument("distance grid: the cell must be positive");
  if ((dims.array() <= 0).any())
    throw std::invalid_argument("distance grid: every dimension must be positive");
  const std::size_t cells = static_cast<std::size_t>(dims.x()) * dims.y() * dims.z();
  if (solid.size() != cells)
    throw std::invalid_argument("distance grid: the occupancy has " + std::to_string(solid.size()) +
                                " cells, not " + std::to_string(cells));
  SignedDistanceGrid grid;
  grid.origin_F_ = origin_F;
  grid.cell_ = cell;
  grid.dims_ = dims;
  std::vector<bool> inside(cells), outside(cells);
  for (std::size_t c = 0; c < cells; ++c) {
    inside[c] = solid[c] != 0;
    outside[c] = !inside[c];
    grid.solid_cells_ += inside[c];
  }
  grid.values_.assign(cells, 0.0f);
  if (grid.solid_cells_ == 0) {
    // Nothing solid: far outside everywhere.
    std::fill(grid.values_.begin(), grid.values_.end(), std::numeric_limits<float>::max());
    return grid;
  }
  const std::vector<double> to_solid = SquaredDistanceTransform(dims, inside);
  const std::vector<double> to_free = grid.solid_cells_ == static_cast<std::int64_t>(cells)
                                          ? std::vector<double>(cells, kFar)
                                          : SquaredDistanceTransform(dims, outside);
  for (std::size_t c = 0; c < cells; ++c) {
    const double d = inside[c] ? -(std::sqrt(to_free[c]) - 0.5) : std::sqrt(to_solid[c]) - 0.5;
    grid.values_[c] = static_cast<float>(d * cell);
  }
  return grid;
}

double SignedDistanceGrid::Evaluate(const Eigen::Vector3d& p_F, Eigen::Vector3d* gradient_F) const {
  if (values_.empty()) {
    *gradient_F = Eigen::Vector3d::UnitZ();
    return std::numeric_limits<double>::max();
  }
  // Continuous index of p among the cell centres, clamped into them.
  const Eigen::Vector3d g = (p_F - origin_F_) / cell_ - Eigen::Vector3d::Constant(0.5);
  const Eigen::Vector3d upper = (dims_.cast<double>().array() - 1.0).matrix();
  const Eigen::Vector3d clamped = g.cwiseMax(0.0).cwiseMin(upper);
  const double beyond = (g - clamped).norm() * cell_;
  Eigen::Vector3i i0;
  Eigen::Vector3d t;
  for (int a = 0; a < 3; ++a) {
    i0[a] = std::min(static_cast<int>(std::floor(clamped[a])), std::max(0, dims_[a] - 2));
    t[a] = dims_[a] > 1 ? clamped[a] - i0[a] : 0.0;
  }
  const int i1x = std::min(i0.x() + 1, dims_.x() - 1), i1y = std::min(i0.y() + 1, dims_.y() - 1),
            i1z = std::min(i0.z() + 1, dims_.z() - 1);
  const double c000 = At(i0.x(), i0.y(), i0.z()), c100 = At(i1x, i0.y(), i0.z());
  const double c010 = At(i0.x(), i1y, i0.z()), c110 = At(i1x, i1y, i0.z());
  const double c001 = At(i0.x(), i0.y(), i1z), c101 = At(i1x, i0.y(), i1z);
  const double c011 = At(i0.x(), i1y, i1z), c111 = At(i1x, i1y, i1z);
  const double x = t.x(), y = t.y(), z = t.z();
  const double c00 = c000 + x * (c100 - c000), c10 = c010 + x * (c110 - c010);
  const double c01 = c001 + x * (c101 - c001), c11 = c011 + x * (c111 - c011);
  const double c0 = c00 + y * (c10 - c00), c1 = c01 + y * (c11 - c01);
  const double value = c0 + z * (c1 - c0);
  Eigen::Vector3d gradient;
  gradient.x() = (1 - y) * (1 - z) * (c100 - c000) + y * (1 - z) * (c110 - c010) +
                 (1 - y) * z * (c101 - c001) + y * z * (c111 - c011);
  gradient.y() = (1 - z) * (c10 - c00) + z * (c11 - c01);
  gradient.z() = c1 - c0;
  if (beyond > 0.0) {
    // Outside the centres the distance grows away from the grid.
    const Eigen::Vector3d away = (g - clamped).normalized();
    *gradient_F = away;
    return value + beyond;
  }
  const double norm = gradient.norm();
  *gradient_F = norm > 1e-12 ? Eigen::Vector3d(gradient / norm) : Eigen::Vector3d::UnitZ();
  return value;
}

bool SignedDistanceGrid::IsSolid(const Eigen::Vector3d& p_F) const {
  if (values_.empty()) return false;
  const Eigen::Vector3d g = (p_F - origin_F_) / cell_;
  Eigen::Vector3i i;
  for (int a = 0; a < 3; ++a) {
    i[a] = static_cast<int>(std::floor(g[a]));
    if (i[a] < 0 || i[a] >= dims_[a]) return false;
  }
  return At(i.x(), i.y(), i.z()) < 0.0f;
}

double SignedDistanceGrid::BoundingRadius() const {
  double radius = 0.0;
  const Eigen::Vector3d extent = dims_.cast<double>() * cell_;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d p = origin_F_ + Eigen::Vector3d((corner & 1) ? extent.x() : 0.0,
                                                          (corner & 2) ? extent.y() : 0.0,
                                                          (corner & 4) ? extent.z() : 0.0);
    radius = std::max(radius, p.norm());
  }
  return radius;
}

}  // namespace ipsim::world
