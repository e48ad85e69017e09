#pragma once

/// @file
/// Scores a reconstructed link mesh against the true link's shapes: how far its vertices lie from
/// the true surface, and how much of the surface the camera saw is within reach of the mesh.
/// Ground truth is used here, after the fact; the estimator never sees it.

#include <cstdint>
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/camera.h"
#include "common/pose.h"
#include "common/rgbd_frame.h"
#include "world/articulated_object.h"
#include "world/mesh_io.h"

namespace ipsim::world {
class ContactMesh;
}  // namespace ipsim::world

namespace ipsim::app {

/// A point on a link's surface with its outward normal, in the link frame L, and the index of
/// the link shape it lies on.
struct SurfacePoint {
  Eigen::Vector3d p_L = Eigen::Vector3d::Zero();
  Eigen::Vector3d n_L = Eigen::Vector3d::UnitZ();
  int shape = 0;
};

/// Points on every shape of `link` about `spacing` apart (boxes face by face, cylinders on their
/// side and caps, meshes per triangle by area). Throws what ReadMesh throws.
std::vector<SurfacePoint> SampleLinkSurface(const world::Link& link, double spacing);

/// Distances to the surface of a link's shapes: the absolute signed distance for boxes and
/// cylinders, the distance to the nearest triangle for meshes (whose trees are built once, on
/// construction). `link` must outlive it.
class LinkSurfaceDistance {
 public:
  /// Throws what world::LoadMesh throws.
  explicit LinkSurfaceDistance(const world::Link& link);
  ~LinkSurfaceDistance();
  LinkSurfaceDistance(const LinkSurfaceDistance&) = delete;
  LinkSurfaceDistance& operator=(const LinkSurfaceDistance&) = delete;

  /// The distance from p_L (in the link frame) to the nearest surface of any of the shapes.
  double operator()(const Eigen::Vector3d& p_L) const;

 private:
  const world::Link& link_;
  std::vector<std::unique_ptr<const world::ContactMesh>> meshes_;  ///< Per shape; null if none.
};

/// A camera image of the link, for what of its surface the camera saw.
struct LinkView {
  const common::RgbdFrame* frame = nullptr;
  const std::vector<std::uint8_t>* robot_pixels = nullptr;  ///< Empty or null: none masked.
  common::Pose X_WL;                                        ///< The link's pose then.
};

/// Scores `mesh_W` (the reconstruction, where the link is at X_WL_now) against `link`:
/// {"shape_mean_distance_m" (mean over the mesh's vertices of LinkSurfaceDistance), and their
/// median "shape_median_distance_m" and the fraction farther than 1 cm "shape_far_fraction",
/// "shape_coverage" (the fraction of the link's surface points facing the camera and matching the
/// depth within 1 cm, not on the robot, in any of `views`, that lie within 1 cm of the mesh),
/// "shape_coverage_by_shape" (the same per link shape; null for a shape not seen),
/// "mesh_vertices", "mesh_triangles"}.
nlohmann::json EvaluateLinkShape(const world::Link& link, const common::Pose& X_WL_now,
                                 const world::TriangleMesh& mesh_W,
                                 const common::CameraCalibration& camera,
                                 const std::vector<LinkView>& views);

}  // namespace ipsim::app
