#pragma once

/// @file
/// A solid given as a signed distance sampled on a regular grid: what a reconstruction knows of
/// a part's volume (behind what the camera saw, and not where it saw through), as opposed to a
/// triangle mesh's surface alone. Contact queries interpolate it trilinearly, in a few lookups.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace ipsim::world {

/// The signed distance to a solid (negative inside), sampled at the centres of the cells of an
/// axis-aligned grid in its frame F: cell (i, j, k) has its centre at origin_F + (i + ½, j + ½,
/// k + ½) · cell. Built from which cells are solid (FromOccupancy); a value type, cheap to share
/// by pointer among simulations.
class SignedDistanceGrid {
 public:
  SignedDistanceGrid() = default;

  /// The grid of `dims` cells of edge `cell` (metres) from `origin_F`, where solid[i + dims.x()
  /// (j + dims.y() k)] != 0 marks the solid cells. The distance of a cell's centre to the
  /// nearest centre of the other kind, less half a cell, puts the surface on the cells' shared
  /// faces (exact Euclidean distance transform). A grid without solid cells is everywhere
  /// outside. Throws std::invalid_argument for a non-positive cell or dimension, or an
  /// occupancy of the wrong size.
  static SignedDistanceGrid FromOccupancy(const Eigen::Vector3d& origin_F, double cell,
                                          const Eigen::Vector3i& dims,
                                          const std::vector<std::uint8_t>& solid);

  /// The signed distance at p_F (metres, negative inside), interpolated trilinearly between the
  /// cell centres, and its gradient (unit where it is defined: the outward normal of the nearest
  /// surface). Beyond the grid's centres, the distance at the nearest point within them plus the
  /// distance to it.
  double Evaluate(const Eigen::Vector3d& p_F, Eigen::Vector3d* gradient_F) const;

  /// Whether the cell centre nearest p_F lies in the solid (false outside the grid).
  bool IsSolid(const Eigen::Vector3d& p_F) const;

  const Eigen::Vector3d& origin() const { return origin_F_; }
  double cell() const { return cell_; }
  const Eigen::Vector3i& dims() const { return dims_; }
  /// Solid cells.
  std::int64_t solid_cells() const { return solid_cells_; }
  /// The largest distance of a grid corner from F's origin.
  double BoundingRadius() const;

 private:
  float At(int i, int j, int k) const {
    return values_[static_cast<std::size_t>(i) +
                   static_cast<std::size_t>(dims_.x()) *
                       (static_cast<std::size_t>(j) + static_cast<std::size_t>(dims_.y()) * k)];
  }

  Eigen::Vector3d origin_F_ = Eigen::Vector3d::Zero();
  double cell_ = 0.0;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<float> values_;  ///< Signed distances at the cell centres, metres.
  std::int64_t solid_cells_ = 0;
};

}  // namespace ipsim::world
