#pragma once

/// @file
/// Import of articulated objects from URDF files (through urdfdom), so that third-party
/// articulated-object descriptions load.

#include <string>

#include "world/articulated_object.h"

namespace ipsim::world {

/// Reads the URDF file at `path` into an ArticulatedObject named after the URDF robot. Links keep
/// their inertials (a link without one, other than the root, is an error) and their collision
/// geometry (or visual geometry where a link has no collision element) as shapes; boxes, cylinders
/// and meshes are supported, with mesh file names resolved relative to the URDF's folder. URDF
/// "fixed" joints become rigid, "continuous" become unlimited revolute; `<dynamics friction>`
/// becomes both stiction and kinetic friction and `<dynamics damping>` the damping. The root
/// pose is the identity. Throws std::runtime_error naming the file and the offending element.
ArticulatedObject ReadUrdf(const std::string& path);

}  // namespace ipsim::world
