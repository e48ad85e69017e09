#include "app/shape_evaluation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <variant>

#include "world/contact_geometry.h"

namespace ipsim::app {

namespace {

/// Points on the rectangle centre ± a/2 ± b/2 (a, b its edge vectors), about `spacing` apart.
void SampleRectangle(const Eigen::Vector3d& centre, const Eigen::Vector3d& a,
                     const Eigen::Vector3d& b, const Eigen::Vector3d& normal, double spacing,
                     int shape, std::vector<SurfacePoint>* points) {
  const int na = std::max(1, static_cast<int>(std::ceil(a.norm() / spacing)));
  const int nb = std::max(1, static_cast<int>(std::ceil(b.norm() / spacing)));
  for (int i = 0; i < na; ++i)
    for (int j = 0; j < nb; ++j)
      points->push_back(
          {centre + ((i + 0.5) / na - 0.5) * a + ((j + 0.5) / nb - 0.5) * b, normal, shape});
}

double CylinderSignedDistance(const world::Cylinder& cylinder, const Eigen::Vector3d& p_G) {
  const double radial = std::hypot(p_G.x(), p_G.y()) - cylinder.radius;
  const double axial = std::abs(p_G.z()) - 0.5 * cylinder.length;
  const double outside = std::hypot(std::max(radial, 0.0), std::max(axial, 0.0));
  return outside + std::min(std::max(radial, axial), 0.0);
}

}  // namespace

std::vector<SurfacePoint> SampleLinkSurface(const world::Link& link, double spacing) {
  std::vector<SurfacePoint> points;
  for (size_t s = 0; s < link.shapes.size(); ++s) {
    const world::Shape& shape = link.shapes[s];
    std::vector<SurfacePoint> in_G;
    const int index = static_cast<int>(s);
    if (const auto* box = std::get_if<world::Box>(&shape.geometry)) {
      const Eigen::Vector3d h = 0.5 * box->size;
      for (int axis = 0; axis < 3; ++axis) {
        const int a = (axis + 1) % 3, b = (axis + 2) % 3;
        for (double sign : {-1.0, 1.0}) {
          Eigen::Vector3d normal = Eigen::Vector3d::Zero();
          normal[axis] = sign;
          Eigen::Vector3d edge_a = Eigen::Vector3d::Zero(), edge_b = Eigen::Vector3d::Zero();
          edge_a[a] = box->size[a];
          edge_b[b] = box->size[b];
          SampleRectangle(sign * h[axis] * normal.cwiseAbs(), edge_a, edge_b, normal, spacing,
                          index, &in_G);
        }
      }
    } else if (const auto* cylinder = std::get_if<world::Cylinder>(&shape.geometry)) {
      const int around =
          std::max(8, static_cast<int>(std::ceil(2 * M_PI * cylinder->radius / spacing)));
      const int along = std::max(1, static_cast<int>(std::ceil(cylinder->length / spacing)));
      for (int i = 0; i < around; ++i) {
        const double angle = 2 * M_PI * (i + 0.5) / around;
        const Eigen::Vector3d radial(std::cos(angle), std::sin(angle), 0.0);
        for (int j = 0; j < along; ++j)
          in_G.push_back({cylinder->radius * radial + ((j + 0.5) / along - 0.5) * cylinder->length *
                                                          Eigen::Vector3d::UnitZ(),
                          radial, index});
      }
      const int rings = std::max(1, static_cast<int>(std::ceil(cylinder->radius / spacing)));
      for (double sign : {-1.0, 1.0})
        for (int r = 0; r < rings; ++r) {
          const double radius = cylinder->radius * (r + 0.5) / rings;
          const int n = std::max(4, static_cast<int>(std::ceil(2 * M_PI * radius / spacing)));
          for (int i = 0; i < n; ++i) {
            const double angle = 2 * M_PI * (i + 0.5) / n;
            in_G.push_back({Eigen::Vector3d(radius * std::cos(angle), radius * std::sin(angle),
                                            sign * 0.5 * cylinder->length),
                            sign * Eigen::Vector3d::UnitZ(), index});
          }
        }
    } else {
      const auto& mesh_file = std::get<world::Mesh>(shape.geometry);
      const world::TriangleMesh mesh = world::LoadMesh(mesh_file);
      for (const Eigen::Vector3i& t : mesh.triangles) {
        const Eigen::Vector3d& a = mesh.vertices[t[0]];
        const Eigen::Vector3d& b = mesh.vertices[t[1]];
        const Eigen::Vector3d& c = mesh.vertices[t[2]];
        const Eigen::Vector3d cross = (b - a).cross(c - a);
        const double area = 0.5 * cross.norm();
        if (area <= 0.0) continue;
        const int n = std::max(1, static_cast<int>(std::ceil(std::sqrt(area) / spacing)));
        for (int i = 0; i < n; ++i)
          for (int j = 0; i + j < n; ++j) {
            const double u = (i + 1.0 / 3.0) / n, v = (j + 1.0 / 3.0) / n;
            in_G.push_back({a + u * (b - a) + v * (c - a), cross.normalized(), index});
          }
      }
    }
    for (SurfacePoint& point : in_G) {
      point.p_L = shape.X_LG * point.p_L;
      point.n_L = shape.X_LG.R * point.n_L;
      points.push_back(point);
    }
  }
  return points;
}

LinkSurfaceDistance::LinkSurfaceDistance(const world::Link& link) : link_(link) {
  for (const world::Shape& shape : link.shapes) {
    const auto* mesh = std::get_if<world::Mesh>(&shape.geometry);
    meshes_.push_back(mesh ? std::make_unique<const world::ContactMesh>(world::LoadMesh(*mesh))
                           : nullptr);
  }
}

LinkSurfaceDistance::~LinkSurfaceDistance() = default;

double LinkSurfaceDistance::operator()(const Eigen::Vector3d& p_L) const {
  double distance = std::numeric_limits<double>::infinity();
  for (size_t s = 0; s < link_.shapes.size(); ++s) {
    const world::Shape& shape = link_.shapes[s];
    const Eigen::Vector3d p_G = shape.X_LG.inverse() * p_L;
    if (const auto* box = std::get_if<world::Box>(&shape.geometry)) {
      distance =
          std::min(distance, std::abs(world::BoxSignedDistance(0.5 * box->size, p_G, nullptr)));
    } else if (const auto* cylinder = std::get_if<world::Cylinder>(&shape.geometry)) {
      distance = std::min(distance, std::abs(CylinderSignedDistance(*cylinder, p_G)));
    } else {
      Eigen::Vector3d closest, normal;
      meshes_[s]->ClosestPoint(p_G, &closest, &normal);
      distance = std::min(distance, (closest - p_G).norm());
    }
  }
  return distance;
}

nlohmann::json EvaluateLinkShape(const world::Link& link, const common::Pose& X_WL_now,
                                 const world::TriangleMesh& mesh_W,
                                 const common::CameraCalibration& camera,
                                 const std::vector<LinkView>& views) {
  constexpr double kSpacing = 0.004;
  constexpr double kReach = 0.01;
  nlohmann::json result;
  result["mesh_vertices"] = mesh_W.vertices.size();
  result["mesh_triangles"] = mesh_W.triangles.size();
  if (mesh_W.triangles.empty()) return result;
  const common::Pose X_LW = X_WL_now.inverse();
  world::TriangleMesh mesh_L = mesh_W;
  double distance_sum = 0.0;
  std::vector<double> distances;
  const LinkSurfaceDistance distance_to_link(link);
  for (Eigen::Vector3d& v : mesh_L.vertices) {
    v = X_LW * v;
    distances.push_back(distance_to_link(v));
    distance_sum += distances.back();
  }
  result["shape_mean_distance_m"] = distance_sum / static_cast<double>(mesh_L.vertices.size());
  std::sort(distances.begin(), distances.end());
  result["shape_median_distance_m"] = distances[distances.size() / 2];
  result["shape_far_fraction"] =
      static_cast<double>(distances.end() -
                          std::upper_bound(distances.begin(), distances.end(), kReach)) /
      static_cast<double>(distances.size());

  const world::ContactMesh mesh(std::move(mesh_L));
  const std::vector<SurfacePoint> surface = SampleLinkSurface(link, kSpacing);
  const common::CameraIntrinsics& K = camera.intrinsics;
  const common::Pose X_CW = camera.X_WC.inverse();
  std::vector<int> seen(link.shapes.size(), 0), covered(link.shapes.size(), 0);
  for (const SurfacePoint& point : surface) {
    bool visible = false;
    for (const LinkView& view : views) {
      const Eigen::Vector3d p_C = X_CW * (view.X_WL * point.p_L);
      const Eigen::Vector3d n_C = X_CW.R * (view.X_WL.R * point.n_L);
      if (p_C.z() <= K.near || n_C.dot(-p_C) <= 0.0) continue;
      const Eigen::Vector2d uv = K.Project(p_C);
      const int u = static_cast<int>(std::lround(uv.x())),
                v = static_cast<int>(std::lround(uv.y()));
      if (u < 0 || v < 0 || u >= view.frame->width || v >= view.frame->height) continue;
      const std::size_t pixel = static_cast<std::size_t>(v) * view.frame->width + u;
      if (view.robot_pixels && !view.robot_pixels->empty() && (*view.robot_pixels)[pixel]) continue;
      const float z = view.frame->depth_m[pixel];
      if (std::isfinite(z) && std::abs(z - p_C.z()) < kReach) {
        visible = true;
        break;
      }
    }
    if (!visible) continue;
    ++seen[point.shape];
    Eigen::Vector3d closest, normal;
    mesh.ClosestPoint(point.p_L, &closest, &normal);
    if ((closest - point.p_L).norm() <= kReach) ++covered[point.shape];
  }
  int seen_total = 0, covered_total = 0;
  nlohmann::json by_shape = nlohmann::json::array();
  for (size_t s = 0; s < seen.size(); ++s) {
    seen_total += seen[s];
    covered_total += covered[s];
    by_shape.push_back(seen[s] > 0 ? nlohmann::json(double(covered[s]) / seen[s])
                                   : nlohmann::json(nullptr));
  }
  result["shape_coverage"] = seen_total > 0 ? double(covered_total) / seen_total : 0.0;
  result["shape_coverage_by_shape"] = by_shape;
  return result;
}

}  // namespace ipsim::app
