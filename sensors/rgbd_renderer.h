#pragma once

/// @file
/// Offscreen RGB-D rendering with OSMesa (Mesa's software rasterizer llvmpipe), for the simulated
/// camera of the testbed.

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "common/camera.h"
#include "common/rgbd_frame.h"
#include "sensors/lighting.h"
#include "sensors/render_mesh.h"
#include "world/articulated_object.h"

namespace ipsim::sensors {

/// Appearance settings that are not part of a mesh.
struct RenderOptions {
  /// Colour of pixels where nothing was drawn, 8-bit RGB.
  Eigen::Matrix<uint8_t, 3, 1> background_rgb{0, 0, 0};
  Lighting lighting;  ///< The directional light riding with the camera, and the ambient light.
};

/// Renders registered colour and depth images of a set of rigid meshes seen by a pinhole camera.
///
/// Each renderer owns one OSMesa context (the context is process-wide library state, hence
/// wrapped in the renderer and released by its destructor). A renderer may be used from one
/// thread at a time; separate renderers may live side by side. Before the first context of the
/// process is created the renderer sets LP_NUM_THREADS=1 unless the environment sets it: llvmpipe
/// otherwise starts one rasterizer thread per core, which competes with the testbed's own worker
/// threads and makes the rendering a multi-threaded computation, where the determinism rules ask
/// for one thread per simulation. Images are byte-identical between renders of the same scene and
/// poses with the same build on the same machine (llvmpipe compiles its shaders for the host CPU,
/// so another CPU may round differently).
///
/// Rendering is pixel-exact with respect to the intrinsics: a surface covers pixel (u, v) when it
/// covers the pixel's centre, the point p_C projects to common::CameraIntrinsics::Project(p_C), and
/// depth is the camera-frame z recovered from a 24-bit depth buffer (better than 0.1 mm at 2 m with
/// the default near and far planes). There is no antialiasing, so colour and depth cover exactly
/// the same pixels.
class RgbdRenderer {
 public:
  /// Creates the OSMesa context. Throws std::invalid_argument for impossible intrinsics (size
  /// not positive, focal lengths not positive, not 0 < near < far) and std::runtime_error if
  /// OSMesa cannot create a context of that size with a depth buffer of at least 24 bits.
  explicit RgbdRenderer(const common::CameraIntrinsics& intrinsics,
                        const RenderOptions& options = {});
  ~RgbdRenderer();
  /// Moves the context; a moved-from renderer may only be destroyed or assigned to.
  RgbdRenderer(RgbdRenderer&&) noexcept;
  /// Moves the context; a moved-from renderer may only be destroyed or assigned to.
  RgbdRenderer& operator=(RgbdRenderer&&) noexcept;
  RgbdRenderer(const RgbdRenderer&) = delete;
  RgbdRenderer& operator=(const RgbdRenderer&) = delete;

  /// The camera this renderer images with.
  const common::CameraIntrinsics& intrinsics() const;

  /// Replaces the scene by `meshes` (copied). Throws std::invalid_argument naming the mesh if a
  /// triangle indexes a missing vertex or `uv` is neither empty nor one per vertex.
  void SetScene(const std::vector<RenderMesh>& meshes);

  /// Renders the scene from a camera whose frame C is at X_WC, with mesh i at X_WM[i]. Throws
  /// std::invalid_argument if X_WM does not hold one pose per mesh.
  common::RgbdFrame Render(const common::Pose& X_WC, const std::vector<common::Pose>& X_WM);

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ipsim::sensors
