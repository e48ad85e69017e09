#pragma once

/// @file
/// A noise model of a structured-light depth camera (Kinect v1, Asus Xtion): axial noise growing
/// with the square of the depth, quantization in disparity space, missing returns at grazing
/// incidence and along depth discontinuities, and a working range.

#include <cstdint>
#include <vector>

#include "common/camera.h"
#include "common/name_value.h"
#include "common/rgbd_frame.h"

namespace ipsim::sensors {

/// Parameters of StructuredLightDepthNoise. The defaults describe a Kinect v1 / Asus Xtion.
struct DepthNoiseOptions {
  /// False: Apply() returns its input unchanged (for tests and ground-truth runs).
  bool enabled = true;
  /// Root seed of the noise (a scenario's RandomStream::kDepthNoise); frame k uses the stream
  /// DeriveSeed(seed, k).
  std::uint64_t seed = 0;

  /// Axial (along z) standard deviation sigma(z) = sigma_a + sigma_b (z - sigma_z0)^2, metres:
  /// Nguyen, Izadi, Lovell, "Modeling Kinect sensor noise for improved 3D reconstruction and
  /// tracking" (3DIMPVT 2012), fitted for incidence angles of 10 to 60 degrees. It matches the
  /// quadratic growth that Khoshelham and Elberink ("Accuracy and resolution of Kinect depth data
  /// for indoor mapping applications", Sensors 2012) derive from disparity noise. The published
  /// sigma is the total scatter of measured (already quantized) depth, so the model draws its
  /// Gaussian part with the quantization variance step^2/12 taken off (see Apply()).
  double sigma_a_m = 0.0012;
  double sigma_b_per_m = 0.0019;  ///< Metres^-1.
  double sigma_z0_m = 0.4;

  /// Projector-camera baseline B, metres (7.5 cm on Kinect v1, Khoshelham and Elberink 2012).
  double baseline_m = 0.075;
  /// Disparity resolution, pixels: the PrimeSense chip reports disparity in 1/8 pixel steps, so
  /// depth z = fx B / d comes in steps of about z^2 / (fx B) * step.
  double disparity_step_px = 1.0 / 8.0;

  /// Returns outside [min_range_m, max_range_m] (measured depth) are dropped; the Xtion's
  /// specified working range is 0.8 m to 3.5 m, Kinect v1 returns from about 0.5 m.
  double min_range_m = 0.5;
  double max_range_m = 3.5;

  /// Pixels whose angle between the surface normal and the viewing ray exceeds this are dropped,
  /// radians: the projected pattern is too stretched to decode beyond about 70 to 80 degrees
  /// (Nguyen et al. 2012 report the axial noise blowing up past 70 degrees). Normals come from
  /// the local depth gradients of the input image.
  double max_incidence_angle_rad = 75.0 * 3.14159265358979323846 / 180.0;

  /// A depth difference to an 8-neighbour above this is a discontinuity, metres.
  double edge_threshold_m = 0.05;
  /// Probability that a pixel within one pixel of a discontinuity (on either side) is dropped:
  /// the correlation window straddling the edge fails to match (shadowing and mixed pixels).
  double edge_drop_probability = 0.5;

  /// Declares every field but `seed` once (scenarios derive the seed from their own).
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("enabled", &enabled).Doc("False renders exact depth (ground-truth runs)."));
    a->Visit(Field("sigma_a", &sigma_a_m)
                 .Unit("m")
                 .NonNegative()
                 .Doc("Constant term of the axial sigma(z) = sigma_a + sigma_b (z - sigma_z0)^2 "
                      "(Nguyen et al. "
                      "2012)."));
    a->Visit(Field("sigma_b", &sigma_b_per_m)
                 .Unit("1/m")
                 .NonNegative()
                 .Doc("Quadratic coefficient of the axial sigma."));
    a->Visit(Field("sigma_z0", &sigma_z0_m)
                 .Unit("m")
                 .Finite()
                 .Doc("Depth of the smallest axial sigma."));
    a->Visit(Field("baseline", &baseline_m)
                 .Unit("m")
                 .Positive()
                 .Doc("Projector-camera baseline (7.5 cm on Kinect v1)."));
    a->Visit(Field("disparity_step", &disparity_step_px)
                 .Unit("px")
                 .Positive()
                 .Doc("Disparity resolution (1/8 pixel on the PrimeSense chip)."));
    a->Visit(Field("min_range", &min_range_m)
                 .Unit("m")
                 .NonNegative()
                 .Doc("Returns nearer than this are dropped."));
    a->Visit(Field("max_range", &max_range_m)
                 .Unit("m")
                 .Positive()
                 .Doc("Returns farther than this are dropped."));
    a->Check(
        "min_range", [this] { return min_range_m < max_range_m; }, "must lie below max_range");
    a->Visit(Field("max_incidence_angle", &max_incidence_angle_rad)
                 .Unit("rad")
                 .Positive()
                 .Doc("Pixels seen at a larger angle between normal and ray are dropped."));
    a->Visit(Field("edge_threshold", &edge_threshold_m)
                 .Unit("m")
                 .Positive()
                 .Doc("A depth step to a neighbour above this is a discontinuity."));
    a->Visit(Field("edge_drop_probability", &edge_drop_probability)
                 .InRange(0.0, 1.0)
                 .Doc("Probability that a pixel next to a discontinuity is dropped."));
  }
};

/// The depth-noise model of a structured-light camera, applied to a rendered depth image.
///
/// For each pixel with a return (in this order): drop at grazing incidence, drop near a depth
/// discontinuity with edge_drop_probability, add Gaussian axial noise, quantize in disparity,
/// drop outside the range. Geometry (normals, discontinuities) is judged on the noise-free input,
/// which is what decides decodability on the real sensor. Every pixel draws from its own stream
/// DeriveSeed(DeriveSeed(seed, frame), pixel index), its first draw (Uniform01) deciding the edge
/// drop and its second (ZigguratNormal) being the Gaussian, so the result of one pixel depends
/// only on the seed, the frame, its index and its 3 x 3 neighbourhood's depths, and a frame is
/// reproducible on its own. A NaN or infinite input pixel (no return) becomes NaN and is neither
/// a discontinuity nor a normal sample for its neighbours.
///
/// Cost: a few milliseconds per VGA frame on one core. A pixel so far outside the working range
/// that no Gaussian draw can bring it back (more than 15 sigma) is dropped without drawing, and
/// the geometry is only judged for pixels whose noisy depth is in range; both give the results
/// of the full evaluation, bit for bit. Apply() keeps its working memory per thread, so frames
/// of one size allocate nothing after the first.
class StructuredLightDepthNoise {
 public:
  /// Throws std::invalid_argument if an option is out of its domain (negative sigma, baseline or
  /// step not positive, an empty range, a probability outside [0, 1]).
  explicit StructuredLightDepthNoise(const DepthNoiseOptions& options = {});

  /// The noisy version of `depth_m` (row-major, top row first, NaN = no return, depth along the
  /// camera z axis) taken with `intrinsics` (width, height, fx, fy, cx, cy are used; the
  /// renderer's near/far clip planes are not). Frame `frame_index` selects the random stream.
  /// The image is taken by value and overwritten in place, so a caller that moves its frame in
  /// allocates nothing per frame (a VGA image is 1.2 MB). Throws std::invalid_argument if
  /// depth_m.size() != width * height.
  std::vector<float> Apply(std::vector<float> depth_m, const common::CameraIntrinsics& intrinsics,
                           std::uint64_t frame_index) const;

  /// The total axial standard deviation sigma(z) at depth `z_m`, metres.
  double AxialSigma(double z_m) const;

  /// The depth step of one disparity step at depth `z_m` with focal length `fx_px`, metres
  /// (first-order: z^2 step / (fx B)).
  double QuantizationStep(double z_m, double fx_px) const;

  /// The depth that the sensor reports for a (noisy) depth `z_m`: z converted to disparity
  /// fx B / z, rounded to the disparity step, converted back. Requires z_m > 0.
  double QuantizeDepth(double z_m, double fx_px) const;

  const DepthNoiseOptions& options() const { return options_; }

 private:
  DepthNoiseOptions options_;
};

}  // namespace ipsim::sensors
