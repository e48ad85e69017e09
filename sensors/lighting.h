#pragma once

/// @file
/// The light of the simulated camera's scene: one directional light riding with the camera, and
/// ambient light.

#include <Eigen/Core>

#include "common/name_value.h"

namespace ipsim::sensors {

/// One directional light and the ambient light. The light rides with the camera, so every surface
/// the camera faces is lit wherever a scenario places the camera; the default comes from above
/// left behind the camera.
struct Lighting {
  /// Direction the light travels, in the camera frame C (normalized on use).
  Eigen::Vector3d direction_C{0.3, 0.6, 1.0};
  double ambient = 0.35;  ///< Ambient intensity, 0 to 1.
  double diffuse = 0.65;  ///< Directional intensity, 0 to 1.

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("direction_C", &direction_C)
                 .Doc("Direction the light travels, in the camera frame (x right, y down, z "
                      "forward); normalized on use."));
    a->Check(
        "direction_C", [this] { return direction_C.norm() > 1e-9; }, "must not be zero");
    a->Visit(Field("ambient", &ambient).NonNegative().Doc("Ambient intensity, 0 to 1."));
    a->Visit(Field("diffuse", &diffuse).NonNegative().Doc("Directional intensity, 0 to 1."));
  }
};

}  // namespace ipsim::sensors
