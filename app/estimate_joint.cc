#include "app/estimate_joint.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <vector>

#include <Eigen/Eigenvalues>

#include "estimator/track_io.h"

namespace ipsim::app {

namespace {

using common::JointType;
using estimator::JointEstimate;

nlohmann::json ToJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// The largest standard deviation of an axis in its tangent plane, in degrees.
double AxisStdDeg(const Eigen::Matrix2d& covariance) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(covariance);
  return std::sqrt(std::max(0.0, eig.eigenvalues()(1))) * 180.0 / M_PI;
}

nlohmann::json PrismaticJson(const JointEstimate& e) {
  const estimator::PrismaticEstimate& p = e.prismatic;
  return {{"valid", e.prismatic_valid},
          {"axis", ToJson(p.axis)},
          {"axis_std_deg", AxisStdDeg(p.axis_covariance)},
          {"origin", ToJson(p.origin)},
          {"q", p.q},
          {"q_std", p.q_std},
          {"range", {p.q_min, p.q_max}},
          {"unit", "m"}};
}

nlohmann::json RevoluteJson(const JointEstimate& e) {
  const estimator::RevoluteEstimate& r = e.revolute;
  return {{"valid", e.revolute_valid},
          {"axis", ToJson(r.axis)},
          {"axis_std_deg", AxisStdDeg(r.axis_covariance)},
          {"point", ToJson(r.point)},
          {"point_std", ToJson(r.point_std)},
          {"radius", r.radius},
          {"radius_std", r.radius_std},
          {"origin", ToJson(r.origin)},
          {"q", r.q},
          {"q_std", r.q_std},
          {"range", {r.q_min, r.q_max}},
          {"unit", "rad"}};
}

}  // namespace

nlohmann::json JointEstimateToJson(const JointEstimate& e) {
  nlohmann::json j;
  j["type"] = common::ToString(e.type);
  j["probabilities"] = {
      {"prismatic", e.probabilities[static_cast<int>(JointType::kPrismatic)]},
      {"revolute", e.probabilities[static_cast<int>(JointType::kRevolute)]},
      {"rigid", e.probabilities[static_cast<int>(JointType::kRigid)]},
      {"disconnected", e.probabilities[static_cast<int>(JointType::kDisconnected)]}};
  const nlohmann::json prismatic = PrismaticJson(e);
  const nlohmann::json revolute = RevoluteJson(e);
  // The most probable joint's parameters at top level, where a reader looks first.
  if (e.type == JointType::kPrismatic || e.type == JointType::kRevolute)
    for (const auto& [key, value] :
         (e.type == JointType::kPrismatic ? prismatic : revolute).items())
      j[key] = value;
  j["prismatic"] = prismatic;
  j["revolute"] = revolute;
  j["entropy"] = e.entropy;
  j["num_measurements"] = e.num_measurements;
  j["motion"] = {{"translation", e.motion_translation}, {"rotation", e.motion_rotation}};
  return j;
}

int RunEstimateJoint(const std::string& path, const EstimateJointOptions& options,
                     std::ostream& out, std::ostream& err) {
  constexpr int kBadInput = 2;
  if (!(options.period > 0) || !std::isfinite(options.period)) {
    err << "--period must be a positive number of seconds\n";
    return kBadInput;
  }
  if (options.position_sigma &&
      !(*options.position_sigma > 0 && std::isfinite(*options.position_sigma))) {
    err << "--sigma must be a positive number of metres\n";
    return kBadInput;
  }
  std::ifstream in(path);
  if (!in) {
    err << path << ": cannot open the track file\n";
    return kBadInput;
  }
  std::vector<estimator::JointMeasurement> track;
  try {
    track = estimator::ReadTrack(in, path, options.period);
  } catch (const estimator::TrackFormatError& e) {
    err << e.what() << "\n";
    return kBadInput;
  }
  const double sigma =
      options.position_sigma ? *options.position_sigma : estimator::EstimateJointNoise(track);
  estimator::JointModelEstimator joint;
  for (estimator::JointMeasurement& m : track) {
    m.position_sigma = sigma;
    m.rotation_sigma = options.rotation_sigma;
    joint.Update(m);
  }
  nlohmann::json j = JointEstimateToJson(joint.Estimate());
  j["position_sigma"] = sigma;
  j["period"] = options.period;
  out << j.dump() << "\n";
  return 0;
}

}  // namespace ipsim::app
