#pragma once

/// @file
/// Throughput of the RGB-D renderer on the shipped cabinet, a wall-clock figure that is reported,
/// never asserted.

#include "sensors/rgbd_renderer.h"
#include "sensors/scene_meshes.h"

namespace ipsim::sensors {

/// The shipped cabinet (scenarios/cabinet.urdf of the source tree) at q = 0, cabinet in wood
/// grain, drawer with a label texture, door in a lighter wood, with the mesh poses in world.
struct CabinetScene {
  std::vector<RenderMesh> meshes;
  std::vector<common::Pose> X_WM;
};

/// Loads the cabinet scene described at CabinetScene. Throws what world::ReadUrdf throws.
CabinetScene LoadCabinetScene();

/// The camera pose used by the benchmark: 1.5 m in front of the cabinet's front face (the
/// cabinet's x points into it, z up), at half its height, looking at it.
common::Pose CabinetBenchmarkCameraPose();

/// Renders the cabinet scene `frames` times (colour and depth read back, default 640 x 480
/// intrinsics) from CabinetBenchmarkCameraPose after one untimed warm-up frame (llvmpipe compiles
/// its shaders on the first draw) and returns frames per second of wall time. llvmpipe runs on one
/// thread unless LP_NUM_THREADS says otherwise. Requires frames >= 1.
double BenchmarkRenderFps(int frames);

}  // namespace ipsim::sensors
