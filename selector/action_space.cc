#include "selector/action_space.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Geometry>

namespace ipsim::selector {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// The point of triangle (a, b, c) nearest to p (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3d ClosestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denominator = 1.0 / (va + vb + vc);
  return a + ab * (vb * denominator) + ac * (vc * denominator);
}

/// A unit vector perpendicular to unit `d`, horizontal unless d is nearly vertical.
Eigen::Vector3d PerpendicularTo(const Eigen::Vector3d& d) {
  Eigen::Vector3d e = Eigen::Vector3d::UnitZ().cross(d);
  if (e.norm() < 0.1) e = Eigen::Vector3d::UnitY().cross(d);
  return e.normalized();
}

}  // namespace

ActionSpace::ActionSpace(world::TriangleMesh mesh_W, ActionSpaceOptions options,
                         std::function<bool(const robot::Action&)> admissible)
    : mesh_W_(std::move(mesh_W)), options_(options), admissible_(std::move(admissible)) {
  double total = 0.0;
  cumulative_area_.reserve(mesh_W_.triangles.size());
  normals_W_.reserve(mesh_W_.triangles.size());
  for (const Eigen::Vector3i& t : mesh_W_.triangles) {
    const Eigen::Vector3d& a = mesh_W_.vertices.at(t[0]);
    const Eigen::Vector3d& b = mesh_W_.vertices.at(t[1]);
    const Eigen::Vector3d& c = mesh_W_.vertices.at(t[2]);
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double area = 0.5 * n.norm();
    total += std::isfinite(area) ? area : 0.0;
    cumulative_area_.push_back(total);
    normals_W_.push_back(n.norm() > 0.0 ? Eigen::Vector3d(n.normalized())
                                        : Eigen::Vector3d::Zero());
  }
  if (!(total > 0.0))
    throw std::invalid_argument("action space: the link's mesh has no triangle of positive area");
  lower_ = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d upper = -lower_;
  for (const Eigen::Vector3i& t : mesh_W_.triangles)
    for (int k = 0; k < 3; ++k) {
      lower_ = lower_.cwiseMin(mesh_W_.vertices[t[k]]);
      upper = upper.cwiseMax(mesh_W_.vertices[t[k]]);
    }
  // A flat mesh still spans a box of some thickness, so that every parameter means something.
  size_ = (upper - lower_).cwiseMax(1e-3);

  constexpr int kBinsPerAxis = 8;
  std::vector<Bin> bins(kBinsPerAxis * kBinsPerAxis * kBinsPerAxis);
  for (size_t k = 0; k < mesh_W_.triangles.size(); ++k) {
    if (normals_W_[k].squaredNorm() == 0.0) continue;
    const Eigen::Vector3i& t = mesh_W_.triangles[k];
    const Eigen::Vector3d centroid =
        (mesh_W_.vertices[t[0]] + mesh_W_.vertices[t[1]] + mesh_W_.vertices[t[2]]) / 3.0;
    const Eigen::Vector3d cell = (centroid - lower_).cwiseQuotient(size_) * kBinsPerAxis;
    int index = 0;
    for (int a = 2; a >= 0; --a)
      index = index * kBinsPerAxis + std::clamp(static_cast<int>(cell[a]), 0, kBinsPerAxis - 1);
    bins[index].triangles.push_back(static_cast<int>(k));
  }
  for (Bin& bin : bins) {
    if (bin.triangles.empty()) continue;
    Eigen::Vector3d low = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d high = -low;
    for (int k : bin.triangles)
      for (int v = 0; v < 3; ++v) {
        low = low.cwiseMin(mesh_W_.vertices[mesh_W_.triangles[k][v]]);
        high = high.cwiseMax(mesh_W_.vertices[mesh_W_.triangles[k][v]]);
      }
    bin.centre = 0.5 * (low + high);
    for (int k : bin.triangles)
      for (int v = 0; v < 3; ++v)
        bin.radius =
            std::max(bin.radius, (mesh_W_.vertices[mesh_W_.triangles[k][v]] - bin.centre).norm());
    bins_.push_back(std::move(bin));
  }
}

Eigen::Vector3d ActionSpace::PlaceOf(const ActionVector& x) const {
  return lower_ + size_.cwiseProduct(x.head<3>().cwiseMax(0.0).cwiseMin(1.0));
}

ActionVector ActionSpace::WithPlace(ActionVector x, const Eigen::Vector3d& p_W) const {
  x.head<3>() = (p_W - lower_).cwiseQuotient(size_).cwiseMax(0.0).cwiseMin(1.0);
  return x;
}

ActionVector ActionSpace::SampleUniform(common::SplitMix64& rng) const {
  SurfacePoint surface;
  ActionVector x = DrawUniform(rng, &surface);
  if (!admissible_) return x;
  for (int draw = 1; draw < kMaxAdmissibleDraws && !admissible_(ToAction(x, surface)); ++draw)
    x = DrawUniform(rng, &surface);
  return x;
}

ActionVector ActionSpace::DrawUniform(common::SplitMix64& rng, SurfacePoint* surface) const {
  const double pick = rng.Uniform(0.0, cumulative_area_.back());
  const size_t k =
      std::min<size_t>(std::upper_bound(cumulative_area_.begin(), cumulative_area_.end(), pick) -
                           cumulative_area_.begin(),
                       cumulative_area_.size() - 1);
  const Eigen::Vector3i& t = mesh_W_.triangles[k];
  double u = rng.Uniform01(), v = rng.Uniform01();
  if (u + v > 1.0) {
    u = 1.0 - u;
    v = 1.0 - v;
  }
  const Eigen::Vector3d& a = mesh_W_.vertices[t[0]];
  const Eigen::Vector3d p = a + u * (mesh_W_.vertices[t[1]] - a) + v * (mesh_W_.vertices[t[2]] - a);
  // Uniform over the disc: the radius as the square root of a uniform draw.
  const double radius = std::sqrt(rng.Uniform01());
  const double angle = rng.Uniform(-kPi, kPi);
  ActionVector x;
  x[3] = 0.5 + 0.5 * radius * std::cos(angle);
  x[4] = 0.5 + 0.5 * radius * std::sin(angle);
  x[5] = rng.Uniform01();
  surface->p_W = p;
  surface->normal_W = normals_W_[k];
  surface->triangle = static_cast<int>(k);
  return WithPlace(x, p);
}

SurfacePoint ActionSpace::Surface(const ActionVector& x) const {
  const Eigen::Vector3d place = PlaceOf(x);
  // The bins nearest first; a bin whose sphere lies farther than the best point so far holds
  // no nearer one. Ties go to the lowest triangle index, as a scan of all of them in order.
  std::vector<std::pair<double, int>> order;
  order.reserve(bins_.size());
  for (size_t i = 0; i < bins_.size(); ++i) {
    const double lower_bound = std::max(0.0, (place - bins_[i].centre).norm() - bins_[i].radius);
    order.emplace_back(lower_bound * lower_bound, static_cast<int>(i));
  }
  std::sort(order.begin(), order.end());
  SurfacePoint best;
  double best_distance = std::numeric_limits<double>::infinity();
  for (const auto& [bound, i] : order) {
    if (bound > best_distance) break;
    for (int k : bins_[i].triangles) {
      const Eigen::Vector3i& t = mesh_W_.triangles[k];
      const Eigen::Vector3d q = ClosestPointOnTriangle(
          place, mesh_W_.vertices[t[0]], mesh_W_.vertices[t[1]], mesh_W_.vertices[t[2]]);
      const double distance = (q - place).squaredNorm();
      if (distance < best_distance || (distance == best_distance && k < best.triangle)) {
        best_distance = distance;
        best.p_W = q;
        best.normal_W = normals_W_[k];
        best.triangle = k;
      }
    }
  }
  return best;
}

ActionVector ActionSpace::Project(const ActionVector& x) const {
  const ActionVector clamped = x.cwiseMax(0.0).cwiseMin(1.0);
  return WithPlace(clamped, Surface(clamped).p_W);
}

robot::Action ActionSpace::ToAction(const ActionVector& x) const { return ToAction(x, Surface(x)); }

robot::Action ActionSpace::ToAction(const ActionVector& x, const SurfacePoint& surface) const {
  const Eigen::Vector3d inward = -surface.normal_W;
  const Eigen::Vector3d e1 = PerpendicularTo(inward);
  const Eigen::Vector3d e2 = inward.cross(e1);
  Eigen::Vector2d disc(2.0 * x[3] - 1.0, 2.0 * x[4] - 1.0);
  if (disc.norm() > 1.0) disc.normalize();
  const double tilt = options_.max_tilt * disc.norm();
  const double azimuth = std::atan2(disc.y(), disc.x());
  const Eigen::Vector3d z =
      (std::cos(tilt) * inward + std::sin(tilt) * (std::cos(azimuth) * e1 + std::sin(azimuth) * e2))
          .normalized();
  const Eigen::Vector3d x0 = PerpendicularTo(z);
  const double roll = 2.0 * kPi * std::clamp(x[5], 0.0, 1.0) - kPi;
  const Eigen::Vector3d x_axis = std::cos(roll) * x0 + std::sin(roll) * z.cross(x0);
  return robot::HookGrasp(surface.p_W, x_axis, z, 0.0, options_.height_in_hand, options_.clearance);
}

}  // namespace ipsim::selector
