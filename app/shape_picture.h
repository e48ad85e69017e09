#pragma once

/// @file
/// A picture of the reconstructed link meshes seen from the camera, rendered with the sensors'
/// own renderer, to show beside the camera image in a report.

#include <vector>

#include "common/camera.h"
#include "common/rgbd_frame.h"
#include "estimator/shape_reconstructor.h"

namespace ipsim::app {

/// The meshes of `shapes` (in W) rendered by `camera`: the environment grey, each moving body in
/// a colour of its own, on a dark background. Shapes without a mesh are left out. Throws what
/// sensors::RgbdRenderer throws.
common::RgbdFrame RenderShapes(const common::CameraCalibration& camera,
                               const std::vector<estimator::BodyShape>& shapes);

}  // namespace ipsim::app
