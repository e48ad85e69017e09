#pragma once

/// @file
/// A room around the scene for the RGB-D camera: a floor and three walls with textures, so that
/// the static environment shows features beyond the object itself, as a lab does.

#include <vector>

#include <Eigen/Core>

#include "common/name_value.h"
#include "sensors/lighting.h"
#include "sensors/render_mesh.h"
#include "world/articulated_object.h"

namespace ipsim::sensors {

/// Where the room's surfaces are, in the world frame W (z up).
struct RoomDescription {
  double floor_z = 0.0;                 ///< Height of the floor's top face, m.
  Eigen::Vector2d center_xy{1.0, 0.0};  ///< The room's centre on the floor, m.
  Eigen::Vector2d size_xy{5.0, 5.0};    ///< Floor extent along x and y, m.
  double wall_height = 2.5;             ///< m.
  double thickness = 0.02;              ///< Of the floor and the walls, m.
  Lighting lighting;                    ///< The room's light, as the camera sees the scene.

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("floor_z", &floor_z).Unit("m").Doc("Height of the floor's top face."));
    a->Visit(Field("center_xy", &center_xy).Unit("m").Doc("The room's centre on the floor."));
    a->Visit(Field("size_xy", &size_xy).Unit("m").Positive().Doc("Floor extent along x and y."));
    a->Visit(Field("wall_height", &wall_height).Unit("m").Positive().Doc("Height of the walls."));
    a->Visit(Field("thickness", &thickness)
                 .Unit("m")
                 .Positive()
                 .Doc("Thickness of the floor and the walls."));
    a->Visit(Field("lighting", &lighting)
                 .Doc("The directional light riding with the camera, and the ambient light."));
  }
};

/// The room's render meshes with their world poses: the floor, the wall at +x (behind the object
/// as the shipped scenarios place it) and the walls at ±y. The side facing the camera (-x) stays
/// open so that the camera can stand anywhere in the room.
struct RoomScene {
  std::vector<RenderMesh> meshes;
  std::vector<common::Pose> X_WM;
};

/// The room of `room`: a tiled grey floor (wood-grain texture, tinted) and pale walls carrying
/// printed labels, both with enough texture for corner features.
RoomScene MakeRoomScene(const RoomDescription& room = {});

}  // namespace ipsim::sensors
