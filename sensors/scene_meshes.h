#pragma once

/// @file
/// Conversion of the world's link geometry (boxes, cylinders, mesh files) into render meshes.

#include <vector>

#include <Eigen/Core>

#include "sensors/render_mesh.h"
#include "world/articulated_object.h"

namespace ipsim::sensors {

/// How a link looks: the geometry has no appearance of its own.
struct Appearance {
  RenderMesh::Texture texture = RenderMesh::kWoodGrain;
  Eigen::Vector3f color = Eigen::Vector3f::Ones();  ///< Multiplies the texture.
  float texture_tile_m = 0.25f;                     ///< Metres per texture repeat.
};

/// A render mesh placed in its link: the shape's pose X_LG.
struct LinkRenderMesh {
  RenderMesh mesh;  ///< In the geometry frame G.
  common::Pose X_LG;
};

/// A box of full edge lengths `size` centred on its frame: 24 vertices (4 per face, so that each
/// face has its own texture coordinates, measured in metres from a face corner over `tile_m`)
/// and 12 triangles.
RenderMesh BoxMesh(const Eigen::Vector3d& size, const Appearance& appearance = {});

/// A cylinder centred on its frame with its axis along z, as a prism over a regular `sides`-gon
/// inscribed in the circle (sides >= 3): 4 x sides triangles. The side is textured by arc length
/// and height, the caps by their x and y.
RenderMesh CylinderMesh(double radius, double length, int sides = 24,
                        const Appearance& appearance = {});

/// The render meshes of every shape of `link`, each with its pose in the link frame; a shape
/// with an appearance of its own (world::Shape::appearance) looks like that, the others like
/// `appearance`. Mesh files are read with world::ReadMesh (scale applied) and box-projected;
/// throws what ReadMesh throws.
std::vector<LinkRenderMesh> MeshesOfLink(const world::Link& link, const Appearance& appearance = {},
                                         int cylinder_sides = 24);

/// All render meshes of an articulated object, with what is needed to place them from link poses.
struct ObjectRenderScene {
  std::vector<RenderMesh> meshes;
  std::vector<int> link_of_mesh;   ///< Index into the object's links.
  std::vector<common::Pose> X_LM;  ///< Pose of each mesh in its link.

  /// X_WM of every mesh given the world pose X_WL of every link.
  std::vector<common::Pose> MeshPoses(const std::vector<common::Pose>& X_WL) const;
};

/// The meshes of every link of `object`; link i looks like appearance[i], or like the default
/// Appearance where `appearance` has no entry for it.
ObjectRenderScene MakeObjectRenderScene(const world::ArticulatedObject& object,
                                        const std::vector<Appearance>& appearance = {});

}  // namespace ipsim::sensors
