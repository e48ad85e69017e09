#include "sensors/room.h"

#include "sensors/scene_meshes.h"

namespace ipsim::sensors {

RoomScene MakeRoomScene(const RoomDescription& room) {
  RoomScene scene;
  const double t = room.thickness;
  const double sx = room.size_xy.x(), sy = room.size_xy.y(), h = room.wall_height;
  const double cx = room.center_xy.x(), cy = room.center_xy.y(), z0 = room.floor_z;
  auto place = [&](const Eigen::Vector3d& size, const Eigen::Vector3d& centre,
                   const Appearance& appearance) {
    scene.meshes.push_back(BoxMesh(size, appearance));
    common::Pose X_WM;
    X_WM.p = centre;
    scene.X_WM.push_back(X_WM);
  };
  Appearance floor;
  floor.texture = RenderMesh::kWoodGrain;
  floor.color = Eigen::Vector3f(0.55f, 0.55f, 0.6f);
  floor.texture_tile_m = 0.6f;
  Appearance wall;
  wall.texture = RenderMesh::kLabel;
  wall.color = Eigen::Vector3f(0.85f, 0.85f, 0.8f);
  wall.texture_tile_m = 0.5f;
  place({sx, sy, t}, {cx, cy, z0 - t / 2.0}, floor);
  place({t, sy, h}, {cx + sx / 2.0 + t / 2.0, cy, z0 + h / 2.0}, wall);
  place({sx, t, h}, {cx, cy + sy / 2.0 + t / 2.0, z0 + h / 2.0}, wall);
  place({sx, t, h}, {cx, cy - sy / 2.0 - t / 2.0, z0 + h / 2.0}, wall);
  return scene;
}

}  // namespace ipsim::sensors
