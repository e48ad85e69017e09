#include "sensors/scene_meshes.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "world/mesh_io.h"

namespace ipsim::sensors {
namespace {

constexpr double kPi = 3.14159265358979323846;

RenderMesh WithAppearance(const Appearance& appearance) {
  RenderMesh mesh;
  mesh.texture = appearance.texture;
  mesh.color = appearance.color;
  mesh.texture_tile_m = appearance.texture_tile_m;
  return mesh;
}

RenderMesh::Texture ToTexture(world::TextureKind kind) {
  switch (kind) {
    case world::TextureKind::kNone:
      return RenderMesh::kNone;
    case world::TextureKind::kWoodGrain:
      return RenderMesh::kWoodGrain;
    case world::TextureKind::kLabel:
      return RenderMesh::kLabel;
    case world::TextureKind::kChecker:
      return RenderMesh::kChecker;
  }
  return RenderMesh::kNone;
}

/// How `shape` looks: its own appearance if it has one, else the link's.
Appearance LookOf(const world::Shape& shape, const Appearance& link_look) {
  if (!shape.appearance) return link_look;
  Appearance look;
  look.texture = ToTexture(shape.appearance->texture);
  look.color = shape.appearance->color.cast<float>();
  look.texture_tile_m = static_cast<float>(shape.appearance->texture_tile);
  return look;
}

/// Appends the quad a, b, c, d (in order around it) with texture coordinates as two triangles.
void AddQuad(RenderMesh& mesh, const Eigen::Vector3f (&corners)[4],
             const Eigen::Vector2f (&uv)[4]) {
  const int first = static_cast<int>(mesh.vertices.size());
  for (int k = 0; k < 4; ++k) {
    mesh.vertices.push_back(corners[k]);
    mesh.uv.push_back(uv[k]);
  }
  mesh.triangles.emplace_back(first, first + 1, first + 2);
  mesh.triangles.emplace_back(first, first + 2, first + 3);
}

}  // namespace

RenderMesh BoxMesh(const Eigen::Vector3d& size, const Appearance& appearance) {
  RenderMesh mesh = WithAppearance(appearance);
  const Eigen::Vector3f half = (0.5 * size).cast<float>();
  const float tile = appearance.texture_tile_m;
  for (int axis = 0; axis < 3; ++axis) {
    // The face's in-plane axes a and b, chosen cyclically so that (a, b, axis) is right-handed
    // and the quad below winds counter-clockwise seen from outside on the + face.
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    for (const float sign : {1.0f, -1.0f}) {
      Eigen::Vector3f corners[4];
      Eigen::Vector2f uv[4];
      const float du[4] = {-1, 1, 1, -1}, dv[4] = {-1, -1, 1, 1};
      for (int k = 0; k < 4; ++k) {
        // The - face reverses a so that it, too, winds counter-clockwise from outside.
        const float ua = sign * du[k];
        corners[k][axis] = sign * half[axis];
        corners[k][a] = ua * half[a];
        corners[k][b] = dv[k] * half[b];
        uv[k] = {(ua + 1.0f) * half[a] / tile, (dv[k] + 1.0f) * half[b] / tile};
      }
      AddQuad(mesh, corners, uv);
    }
  }
  return mesh;
}

RenderMesh CylinderMesh(double radius, double length, int sides, const Appearance& appearance) {
  if (sides < 3) throw std::invalid_argument("a cylinder needs at least 3 sides");
  RenderMesh mesh = WithAppearance(appearance);
  const float r = static_cast<float>(radius), h = static_cast<float>(0.5 * length);
  const float tile = appearance.texture_tile_m;
  auto ring = [&](int i) {
    const double angle = 2.0 * kPi * i / sides;
    return Eigen::Vector2f(static_cast<float>(radius * std::cos(angle)),
                           static_cast<float>(radius * std::sin(angle)));
  };
  // Side: one quad per facet, with its own vertices so that texture coordinates do not wrap at
  // the seam.
  const float facet = static_cast<float>(2.0 * radius * std::sin(kPi / sides));
  for (int i = 0; i < sides; ++i) {
    const Eigen::Vector2f p0 = ring(i), p1 = ring(i + 1);
    const Eigen::Vector3f corners[4] = {
        {p0.x(), p0.y(), -h}, {p1.x(), p1.y(), -h}, {p1.x(), p1.y(), h}, {p0.x(), p0.y(), h}};
    const float s0 = i * facet / tile, s1 = (i + 1) * facet / tile;
    const Eigen::Vector2f uv[4] = {{s0, 0.0f}, {s1, 0.0f}, {s1, 2 * h / tile}, {s0, 2 * h / tile}};
    AddQuad(mesh, corners, uv);
  }
  // Caps: fans around a centre vertex.
  for (const float z : {-h, h}) {
    const int centre = static_cast<int>(mesh.vertices.size());
    mesh.vertices.emplace_back(0.0f, 0.0f, z);
    mesh.uv.emplace_back(r / tile, r / tile);
    for (int i = 0; i < sides; ++i) {
      const Eigen::Vector2f p = ring(i);
      mesh.vertices.emplace_back(p.x(), p.y(), z);
      mesh.uv.emplace_back((p.x() + r) / tile, (p.y() + r) / tile);
    }
    for (int i = 0; i < sides; ++i) {
      const int a = centre + 1 + i, b = centre + 1 + (i + 1) % sides;
      if (z > 0)
        mesh.triangles.emplace_back(centre, a, b);
      else
        mesh.triangles.emplace_back(centre, b, a);
    }
  }
  return mesh;
}

std::vector<LinkRenderMesh> MeshesOfLink(const world::Link& link, const Appearance& link_appearance,
                                         int cylinder_sides) {
  std::vector<LinkRenderMesh> meshes;
  for (const world::Shape& shape : link.shapes) {
    const Appearance appearance = LookOf(shape, link_appearance);
    RenderMesh mesh = std::visit(
        [&](const auto& geometry) {
          using T = std::decay_t<decltype(geometry)>;
          if constexpr (std::is_same_v<T, world::Box>) {
            return BoxMesh(geometry.size, appearance);
          } else if constexpr (std::is_same_v<T, world::Cylinder>) {
            return CylinderMesh(geometry.radius, geometry.length, cylinder_sides, appearance);
          } else {
            const world::TriangleMesh file = world::LoadMesh(geometry);
            RenderMesh out = WithAppearance(appearance);
            out.vertices.reserve(file.vertices.size());
            for (const Eigen::Vector3d& v : file.vertices) out.vertices.push_back(v.cast<float>());
            out.triangles = file.triangles;
            return out;  // Empty uv: the renderer box-projects the texture.
          }
        },
        shape.geometry);
    meshes.push_back({std::move(mesh), shape.X_LG});
  }
  return meshes;
}

std::vector<common::Pose> ObjectRenderScene::MeshPoses(
    const std::vector<common::Pose>& X_WL) const {
  std::vector<common::Pose> X_WM;
  X_WM.reserve(meshes.size());
  for (size_t i = 0; i < meshes.size(); ++i) X_WM.push_back(X_WL.at(link_of_mesh[i]) * X_LM[i]);
  return X_WM;
}

ObjectRenderScene MakeObjectRenderScene(const world::ArticulatedObject& object,
                                        const std::vector<Appearance>& appearance) {
  ObjectRenderScene scene;
  for (size_t i = 0; i < object.links.size(); ++i) {
    const Appearance look = i < appearance.size() ? appearance[i] : Appearance{};
    for (LinkRenderMesh& mesh : MeshesOfLink(object.links[i], look)) {
      scene.meshes.push_back(std::move(mesh.mesh));
      scene.link_of_mesh.push_back(static_cast<int>(i));
      scene.X_LM.push_back(mesh.X_LG);
    }
  }
  return scene;
}

}  // namespace ipsim::sensors
