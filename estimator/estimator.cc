#include "estimator/estimator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "estimator/entropy.h"
#include "estimator/lie.h"

namespace ipsim::estimator {
namespace {

/// The rotation that takes tangent coordinates of S² at `axis_A` (TangentBasisS2) to tangent
/// coordinates at R_WA axis_A, so that a 2x2 axis covariance can change frames.
Eigen::Matrix2d TangentChange(const Eigen::Matrix3d& R_WA, const Eigen::Vector3d& axis_A) {
  return TangentBasisS2(R_WA * axis_A).transpose() * R_WA * TangentBasisS2(axis_A);
}

/// Per-coordinate standard deviations after rotating a diagonal covariance by R.
Eigen::Vector3d RotateStd(const Eigen::Matrix3d& R, const Eigen::Vector3d& std_A) {
  const Eigen::Matrix3d covariance = R * std_A.cwiseAbs2().asDiagonal() * R.transpose();
  return covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
}

/// How far a part was seen to move, in metres: a rotation counts as its arc at a door handle's
/// radius.
double MotionMeasure(double motion_translation, double motion_rotation) {
  constexpr double kHandleRadius = 0.4;
  return motion_translation + kHandleRadius * motion_rotation;
}
double MotionMeasure(const JointEstimate& estimate) {
  return MotionMeasure(estimate.motion_translation, estimate.motion_rotation);
}

/// Of two moving bodies found on one part, whether the first is the half to keep: the one that
/// saw more of the part's motion relative to the environment (found earlier, it counts the
/// configuration from further back); on a tie, the one with more support.
bool KeepFirstHalf(double seen_first, double seen_second, int support_first, int support_second) {
  return seen_first != seen_second ? seen_first > seen_second : support_first >= support_second;
}

/// Whether a part moved enough (2 cm) to count as seen moving.
bool SeenMoving(double motion_translation, double motion_rotation) {
  return MotionMeasure(motion_translation, motion_rotation) >= 0.02;
}
bool SeenMoving(const JointEstimate& estimate) {
  return SeenMoving(estimate.motion_translation, estimate.motion_rotation);
}

/// How far `body` was seen to move relative to the environment (MotionMeasure); 0 without a pair.
double MotionFromEnvironment(const std::map<std::pair<int, int>, JointEstimate>& estimates,
                             int body) {
  const auto it = estimates.find({0, body});
  return it == estimates.end() ? 0.0 : MotionMeasure(it->second);
}

}  // namespace

ArticulationEstimator::ArticulationEstimator(const common::CameraCalibration& camera,
                                             EstimatorOptions options)
    : camera_(camera.intrinsics),
      X_WC_(camera.X_WC.ToIsometry()),
      options_(std::move(options)),
      features_(camera.intrinsics, options_.features),
      bodies_(options_.bodies),
      surface_(camera.intrinsics, options_.surface_alignment, options_.bodies),
      hand_hold_(options_.hand_hold),
      shapes_(camera, options_.shapes) {}

FrameEstimate ArticulationEstimator::ProcessFrame(const common::RgbdFrame& frame,
                                                  const std::vector<std::uint8_t>* ignore) {
  if (frame.width != camera_.width || frame.height != camera_.height)
    throw std::invalid_argument(
        "frame of " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
        " for a camera of " + std::to_string(camera_.width) + "x" + std::to_string(camera_.height));
  if (!(frame.time > last_time_))
    throw std::invalid_argument("frame times must increase (got " + std::to_string(frame.time) +
                                " after " + std::to_string(last_time_) + ")");
  const size_t pixels = static_cast<size_t>(frame.width) * frame.height;
  if (frame.rgb.size() != 3 * pixels || frame.depth_m.size() != pixels)
    throw std::invalid_argument("frame without colour or depth pixels");
  last_time_ = frame.time;

  const std::vector<TrackedFeature>& features = features_.Track(frame, ignore);
  FrameEstimate estimate;
  estimate.time = frame.time;
  estimate.num_features = static_cast<int>(features.size());
  for (const TrackedFeature& feature : features) {
    if (!feature.has_depth) continue;
    ++estimate.num_features_3d;
    if (first_position_C_.emplace(feature.id, feature.p_CF).second)
      first_time_.emplace(feature.id, frame.time);
  }
  // Only features tracked now are ever looked up again: forget the lost ones, so that the maps
  // do not grow with the length of the stream.
  std::set<int> tracked;
  for (const TrackedFeature& feature : features) tracked.insert(feature.id);
  std::erase_if(first_position_C_, [&](const auto& entry) { return !tracked.count(entry.first); });
  std::erase_if(first_time_, [&](const auto& entry) { return !tracked.count(entry.first); });
  // The belief of the previous frame (belief_) predicts this one.
  if (options_.feed_back_joint_prediction) FeedBackPredictions(frame.time);
  surface_.SetFrame(frame, ignore);
  bodies_.Update(frame.time, features, &surface_);
  surface_.TakeSurfaces(bodies_, features);
  // The hand's pose at this frame: the latest wrist sample, unless the wrist stream went silent.
  constexpr double kWristSilence = 0.1;  // s
  if (latest_X_WS_ && frame.time - latest_wrist_time_ <= kWristSilence)
    hand_hold_.AddHandPose(frame.time, X_WC_.inverse() * latest_X_WS_->ToIsometry());
  hand_hold_.Update(frame.time, bodies_);
  UpdateJoints(frame.time);
  // Merging moves features between bodies but leaves every pair's joint level as it is.
  const PairEstimates estimates = EstimatePairs();
  MergeSplitParts(estimates);
  shapes_.AddFrame(frame, ignore, bodies_, features);
  if (hand_volume_S_ && latest_X_WS_)
    shapes_.AddFreeBox(X_WC_.inverse() * latest_X_WS_->ToIsometry(), *hand_volume_S_);

  estimate.num_bodies = static_cast<int>(bodies_.bodies().size());
  belief_ = MakeBelief(frame.time, estimates);
  estimate.belief = belief_;
  estimate.entropy = estimate.belief.Entropy();
  if (!estimate.belief.joints.empty()) {
    estimate.motion_translation = estimate.belief.joints.front().motion_translation;
    estimate.motion_rotation = estimate.belief.joints.front().motion_rotation;
    estimate.joint_entropy = estimate.belief.joints.front().entropy;
  }
  return estimate;
}

void ArticulationEstimator::FeedBackPredictions(double time) {
  const std::vector<RigidBodyEstimate>& bodies = bodies_.bodies();
  auto find_body = [&](int id) -> const RigidBodyEstimate* {
    for (const RigidBodyEstimate& body : bodies)
      if (body.id == id) return &body;
    return nullptr;
  };
  Matrix6d covariance = Matrix6d::Zero();
  covariance.diagonal().head<3>().setConstant(std::pow(options_.prediction_rotation_sigma, 2));
  covariance.diagonal().tail<3>().setConstant(std::pow(options_.prediction_translation_sigma, 2));
  for (const JointBelief& joint : belief_.joints) {
    // Only a kinematic model predicts better than constant velocity; rigid and disconnected
    // hypotheses leave the body to its own motion model.
    if (joint.most_probable != common::JointType::kPrismatic &&
        joint.most_probable != common::JointType::kRevolute)
      continue;
    const auto it = pairs_.find({joint.parent_body, joint.child_body});
    const RigidBodyEstimate* parent = find_body(joint.parent_body);
    if (it == pairs_.end() || parent == nullptr) continue;
    const std::optional<Eigen::Isometry3d> X_PB = it->second.joint.PredictPose(time);
    if (!X_PB) continue;
    bodies_.SetMotionPrediction(joint.child_body, parent->X_CB * *X_PB, covariance);
  }
}

void ArticulationEstimator::RecordMotionBeforeSegmentation(const RigidBodyEstimate& parent,
                                                           const RigidBodyEstimate& child,
                                                           PairState* pair) const {
  // A body is segmented only after it has moved. The features it holds now that were tracked
  // from their first frame on tell where it started: their centroid then and now. The joint
  // level fits its model from the segmentation on; once it knows the axis, the configuration
  // change between the two centroids is added to its configuration (OffsetBeforeSegmentation).
  // This holds for a static parent (the environment) only.
  const Eigen::Isometry3d X_AC = parent.X_CB.inverse();
  pair->p_A_first = pair->p_A_segmented = X_AC * child.X_CB.translation();
  if (parent.id != 0) return;
  const std::vector<TrackedFeature>& features = features_.features();
  double t_first = std::numeric_limits<double>::infinity();
  for (const int id : child.feature_ids)
    if (const auto f = first_time_.find(id); f != first_time_.end())
      t_first = std::min(t_first, f->second);
  Eigen::Vector3d sum_first = Eigen::Vector3d::Zero(), sum_now = Eigen::Vector3d::Zero();
  int n = 0;
  for (const int id : child.feature_ids) {
    const auto f = first_time_.find(id);
    if (f == first_time_.end() || f->second > t_first) continue;
    const auto now = std::find_if(features.begin(), features.end(),
                                  [id](const TrackedFeature& x) { return x.id == id; });
    if (now == features.end() || !now->has_depth) continue;
    sum_first += first_position_C_.at(id);
    sum_now += now->p_CF;
    ++n;
  }
  if (n < options_.min_first_pose_features) return;
  pair->p_A_first = X_AC * (sum_first / n);
  pair->p_A_segmented = X_AC * (sum_now / n);
  pair->has_motion_before_segmentation = true;
}

bool ArticulationEstimator::FeedPosesSinceRest(const RigidBodyEstimate& parent,
                                               const RigidBodyEstimate& child,
                                               const JointMeasurement& now, PairState* pair,
                                               bool* from_rest,
                                               Eigen::Isometry3d* X_AB_first_fed) const {
  // The rigid-body level reconstructs a new body's poses over its history window from its
  // features. The joint level gets the child's poses relative to the parent (both as recorded
  // at the same frames) from its rest on, so that it sees the motion from its start, as the
  // paper's estimator does with the demonstration. The current pose is left to the caller.
  constexpr double kRestDistance = 0.003, kRestAngle = 0.01;
  const std::vector<std::pair<double, Eigen::Isometry3d>> child_poses =
      bodies_.RecentPoses(child.id);
  const std::vector<std::pair<double, Eigen::Isometry3d>> parent_poses =
      parent.id == 0 ? std::vector<std::pair<double, Eigen::Isometry3d>>{}
                     : bodies_.RecentPoses(parent.id);
  std::vector<std::pair<double, Eigen::Isometry3d>> poses;  // X_AB, A the parent.
  // The environment holds still: its pose now stands for its poses then, whose tracking noise
  // would only add to the child's.
  const Eigen::Isometry3d X_AC_now = parent.X_CB.inverse();
  for (const auto& [time, X_CB] : child_poses) {
    if (parent.id == 0) {
      poses.emplace_back(time, X_AC_now * X_CB);
      continue;
    }
    const auto X_CA = std::find_if(parent_poses.begin(), parent_poses.end(),
                                   [time](const auto& entry) { return entry.first == time; });
    if (X_CA != parent_poses.end()) poses.emplace_back(time, X_CA->second.inverse() * X_CB);
  }
  if (poses.size() < 2) return false;
  poses.pop_back();
  // The poses before the motion's onset: each within the rest bounds of the mean of those before
  // it (the bounds grow to the measurement noise, which at a few metres scatters a part at rest
  // by millimetres). They share their errors (the same features on the same depth steps), so
  // they are fed as one measurement, their mean: forty of them would pin the rest place forty
  // times as hard as any pose of the motion, and a millimetre's offset there tilts the axis.
  const double rest_distance = std::max(kRestDistance, 2.0 * now.position_sigma);
  const double rest_angle = std::max(kRestAngle, now.rotation_sigma);
  Eigen::Isometry3d X_rest = poses.front().second;
  Vector6d sum = Vector6d::Zero();  // Of the rest poses' tangents at the oldest.
  size_t onset = 1;
  for (; onset < poses.size(); ++onset) {
    const Eigen::Isometry3d X_rel = X_rest.inverse() * poses[onset].second;
    if (X_rel.translation().norm() > rest_distance ||
        Eigen::AngleAxisd(X_rel.linear()).angle() > rest_angle)
      break;
    sum += LogSE3(poses.front().second.inverse() * poses[onset].second);
    X_rest = poses.front().second * ExpSE3(sum / static_cast<double>(onset + 1));
  }
  // At rest only if the oldest poses agree: a body already moving when its window began reached
  // rest before it, and what it moved then is added from its features (ToWorld).
  *from_rest = onset > 1;
  *X_AB_first_fed = X_rest;
  const auto feed = [&](double time, const Eigen::Isometry3d& X_AB) {
    if (!(time < now.time)) return;
    JointMeasurement m = now;
    m.time = time;
    m.p_AB = X_AB.translation();
    m.R_AB = Eigen::Quaterniond(X_AB.linear());
    Feed(m, pair);
  };
  feed(poses[onset - 1].first, X_rest);
  for (size_t i = onset; i < poses.size(); ++i) feed(poses[i].first, poses[i].second);
  // Where the child started, with the parent where it is now (the belief is drawn in W at the
  // parent's current pose).
  pair->p_WChild_first = X_WC_ * (parent.X_CB * X_rest.translation());
  return true;
}

void ArticulationEstimator::UpdateJoints(double time) {
  const std::vector<RigidBodyEstimate>& bodies = bodies_.bodies();
  // The RMS distance of each body's supporting features from their centroid, now.
  std::map<int, double> spread;
  {
    std::map<int, const TrackedFeature*> by_id;
    for (const TrackedFeature& f : features_.features()) by_id[f.id] = &f;
    for (const RigidBodyEstimate& body : bodies) {
      if (body.id == 0) continue;  // Never a child.
      std::vector<Eigen::Vector3d> points;
      for (const int id : body.feature_ids)
        if (const auto f = by_id.find(id); f != by_id.end() && f->second->has_depth)
          points.push_back(f->second->p_CF);
      double sum = 0.0;
      if (!points.empty()) {
        Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
        for (const Eigen::Vector3d& p : points) centroid += p;
        centroid /= static_cast<double>(points.size());
        for (const Eigen::Vector3d& p : points) sum += (p - centroid).squaredNorm();
        sum /= static_cast<double>(points.size());
      }
      spread[body.id] = std::sqrt(sum);
    }
  }
  for (const RigidBodyEstimate& child : bodies) {
    if (child.id == 0) continue;
    if (static_cast<int>(child.feature_ids.size()) < options_.min_body_features) {
      // Too little of it seen for its pose; the hand that holds it still knows where it is.
      if (child.id != hand_hold_.held_body()) continue;
      const auto it = pairs_.find({0, child.id});
      if (it == pairs_.end()) continue;
      if (const std::optional<JointMeasurement> m = HandMeasurement(bodies.front(), time))
        Feed(*m, &it->second);
      continue;
    }
    for (const RigidBodyEstimate& parent : bodies) {
      if (parent.id >= child.id) continue;
      const std::pair<int, int> ids{parent.id, child.id};
      auto it = pairs_.find(ids);
      const Eigen::Isometry3d X_PB = parent.X_CB.inverse() * child.X_CB;
      const Matrix6d covariance = parent.covariance + child.covariance;
      JointMeasurement measurement;
      measurement.time = time;
      measurement.p_AB = X_PB.translation();
      measurement.R_AB = Eigen::Quaterniond(X_PB.linear());
      measurement.position_sigma =
          std::max(options_.min_position_sigma,
                   std::sqrt(std::max(0.0, covariance.diagonal().tail<3>().sum()) / 3.0));
      // A body seen over a small patch has its orientation only as well as the position floor
      // over the patch's extent allows.
      measurement.rotation_sigma =
          std::max({options_.min_rotation_sigma,
                    std::sqrt(std::max(0.0, covariance.diagonal().head<3>().sum()) / 3.0),
                    options_.min_position_sigma / std::max(1e-3, spread.at(child.id))});
      if (it == pairs_.end()) {
        it = pairs_.emplace(ids, PairState{JointModelEstimator(options_.joints)}).first;
        PairState& state = it->second;
        RecordMotionBeforeSegmentation(parent, child, &state);
        state.p_WChild_first = X_WC_ * (parent.X_CB * state.p_A_first);
        bool from_rest = false;
        Eigen::Isometry3d X_AB_first_fed;
        // A moving parent's rebuilt poses are as uncertain as the child's: only a parent tracked
        // before the child was found measures the child's motion before that.
        if ((parent.id == 0 || parent.created_time < child.created_time) &&
            FeedPosesSinceRest(parent, child, measurement, &state, &from_rest, &X_AB_first_fed)) {
          state.from_rest = from_rest;
          if (from_rest) state.fed.clear();  // Never fed again.
          if (from_rest) {
            // The joint level has seen the motion from rest: nothing to add afterwards.
            state.has_motion_before_segmentation = false;
          } else {
            // It has seen the motion from its first fed pose on: the motion before is from the
            // features' first centroid to where that pose put the same centroid.
            state.p_A_segmented = X_AB_first_fed * (X_PB.inverse() * state.p_A_segmented);
          }
        }
      }
      PairState& state = it->second;
      Feed(measurement, &state);
      // Found late, the part was already moving; if the hand holds it, the hand's poses reach
      // back to its rest.
      if (parent.id == 0 && child.id == hand_hold_.held_body() && !state.from_rest &&
          !state.rebuilt_from_hand && RebuildFromHandRest(parent, &state))
        state.rebuilt_from_hand = true;
    }
  }
}

void ArticulationEstimator::Feed(const JointMeasurement& m, PairState* pair) {
  pair->joint.Update(m);
  // Kept only while the hand's poses could still be put before them.
  if (!pair->from_rest) pair->fed.push_back(m);
}

std::optional<JointMeasurement> ArticulationEstimator::HandMeasurement(
    const RigidBodyEstimate& environment, double time) const {
  const std::optional<Eigen::Isometry3d> X_CB = hand_hold_.HeldPose(time);
  if (!X_CB) return std::nullopt;
  return HandMeasurement(environment, time, *X_CB);
}

JointMeasurement ArticulationEstimator::HandMeasurement(const RigidBodyEstimate& environment,
                                                        double time,
                                                        const Eigen::Isometry3d& X_CB) const {
  const Eigen::Isometry3d X_AB = environment.X_CB.inverse() * X_CB;
  JointMeasurement m;
  m.time = time;
  m.p_AB = X_AB.translation();
  m.R_AB = Eigen::Quaterniond(X_AB.linear());
  m.position_sigma = std::max(options_.min_position_sigma, hand_hold_.position_scatter());
  m.rotation_sigma = std::max(options_.min_rotation_sigma, hand_hold_.angle_scatter());
  return m;
}

bool ArticulationEstimator::RebuildFromHandRest(const RigidBodyEstimate& environment,
                                                PairState* pair) const {
  if (pair->fed.empty()) return false;
  const JointMeasurement& first = pair->fed.front();
  const std::optional<JointMeasurement> hand_first = HandMeasurement(environment, first.time);
  if (!hand_first || !first.R_AB) return false;
  // The hand and the camera must agree on where the part was when the joint level began: the
  // hold's bounds, with room for that first pose being rebuilt from features found later.
  constexpr double kAgreement = 3.0;
  const Eigen::Isometry3d off = (Eigen::Translation3d(first.p_AB) * *first.R_AB).inverse() *
                                (Eigen::Translation3d(hand_first->p_AB) * *hand_first->R_AB);
  if (off.translation().norm() > kAgreement * options_.hand_hold.max_position_scatter ||
      Eigen::AngleAxisd(off.linear()).angle() > kAgreement * options_.hand_hold.max_angle_scatter)
    return false;
  const std::vector<std::pair<double, Eigen::Isometry3d>> before =
      hand_hold_.PosesSinceHandRest(first.time);
  if (before.empty()) return false;
  std::vector<JointMeasurement> fed;
  fed.reserve(before.size() + pair->fed.size());
  for (const auto& [time, X_CB] : before) fed.push_back(HandMeasurement(environment, time, X_CB));
  fed.insert(fed.end(), pair->fed.begin(), pair->fed.end());
  pair->joint = JointModelEstimator(options_.joints);
  pair->fed.clear();
  pair->from_rest = true;
  for (const JointMeasurement& m : fed) Feed(m, pair);
  pair->has_motion_before_segmentation = false;
  pair->p_WChild_first = X_WC_ * before.front().second.translation();
  return true;
}

JointBelief ArticulationEstimator::ToWorld(int parent_id, int child_id, const PairState& pair,
                                           const JointEstimate& estimate) const {
  Eigen::Isometry3d X_CA = Eigen::Isometry3d::Identity();
  for (const RigidBodyEstimate& body : bodies_.bodies())
    if (body.id == parent_id) X_CA = body.X_CB;
  const Eigen::Isometry3d X_WA = X_WC_ * X_CA;
  const Eigen::Matrix3d R_WA = X_WA.linear();

  JointBelief belief;
  belief.parent_body = parent_id;
  belief.child_body = child_id;
  belief.probabilities = estimate.probabilities;
  belief.most_probable = estimate.type;
  belief.entropy = estimate.entropy;
  belief.num_measurements = estimate.num_measurements;
  belief.p_WChild_first = pair.p_WChild_first;
  belief.motion_translation = estimate.motion_translation;
  belief.motion_rotation = estimate.motion_rotation;
  // The configuration counts from the first frame the part was seen in, not from its
  // segmentation (see RecordMotionBeforeSegmentation).
  const Eigen::Vector3d moved = pair.p_A_segmented - pair.p_A_first;
  if (estimate.prismatic_valid) {
    const PrismaticEstimate& p = estimate.prismatic;
    const double offset = pair.has_motion_before_segmentation ? moved.dot(p.axis) : 0.0;
    const Eigen::Matrix2d T = TangentChange(R_WA, p.axis);
    belief.prismatic_valid = true;
    belief.prismatic_axis_W = R_WA * p.axis;
    belief.prismatic_axis_covariance = T * p.axis_covariance * T.transpose();
    belief.prismatic_q = p.q + offset;
    belief.prismatic_q_std = p.q_std;
    belief.prismatic_q_min = std::min(0.0, p.q_min + offset);
    belief.prismatic_q_max = std::max(0.0, p.q_max + offset);
  }
  if (estimate.revolute_valid) {
    const RevoluteEstimate& r = estimate.revolute;
    double offset = 0.0;
    if (pair.has_motion_before_segmentation) {
      // The angle about the axis from the first centroid to the segmented one.
      const Eigen::Vector3d a = r.axis.normalized();
      Eigen::Vector3d u1 = pair.p_A_first - r.point, u2 = pair.p_A_segmented - r.point;
      u1 -= u1.dot(a) * a;
      u2 -= u2.dot(a) * a;
      if (u1.norm() > 1e-6 && u2.norm() > 1e-6)
        offset = std::atan2(a.dot(u1.cross(u2)), u1.dot(u2));
    }
    const Eigen::Matrix2d T = TangentChange(R_WA, r.axis);
    belief.revolute_valid = true;
    belief.revolute_axis_W = R_WA * r.axis;
    belief.revolute_axis_covariance = T * r.axis_covariance * T.transpose();
    belief.revolute_point_W = X_WA * r.point;
    belief.revolute_point_std = RotateStd(R_WA, r.point_std);
    belief.revolute_radius = r.radius;
    belief.revolute_radius_std = r.radius_std;
    belief.revolute_q = r.q + offset;
    belief.revolute_q_std = r.q_std;
    belief.revolute_q_min = std::min(0.0, r.q_min + offset);
    belief.revolute_q_max = std::max(0.0, r.q_max + offset);
  }
  return belief;
}

bool ArticulationEstimator::MovedTogether(int a, int b) const {
  // Over the tracker's recent frames (a young body's first poses are still settling, which the
  // joint level's evidence remembers for long): both bodies moved by at least kMoved while their
  // relative pose stayed within kStill and kStillAngle of the latest.
  constexpr double kMoved = 0.03, kStill = 0.005, kStillAngle = 0.02;
  constexpr size_t kFrames = 10;
  const int frames = options_.bodies.history_frames;
  const std::vector<std::pair<double, Eigen::Isometry3d>> poses_a = bodies_.RecentPoses(a, frames);
  const std::vector<std::pair<double, Eigen::Isometry3d>> poses_b = bodies_.RecentPoses(b, frames);
  if (poses_a.size() < kFrames || poses_b.size() < kFrames) return false;
  const size_t n = std::min(poses_a.size(), poses_b.size());
  const auto at = [](const auto& poses, size_t k) -> const auto& {
    return poses[poses.size() - 1 - k];
  };
  const Eigen::Isometry3d X_AB_now = at(poses_a, 0).second.inverse() * at(poses_b, 0).second;
  for (size_t k = 1; k < n; ++k) {
    if (at(poses_a, k).first != at(poses_b, k).first) return false;
    const Eigen::Isometry3d X_AB = at(poses_a, k).second.inverse() * at(poses_b, k).second;
    const Eigen::Isometry3d change = X_AB_now.inverse() * X_AB;
    if (change.translation().norm() > kStill ||
        Eigen::AngleAxisd(change.linear()).angle() > kStillAngle)
      return false;
  }
  const auto moved = [&](const auto& poses) {
    const Eigen::Isometry3d change = at(poses, 0).second.inverse() * at(poses, n - 1).second;
    return MotionMeasure(change.translation().norm(), Eigen::AngleAxisd(change.linear()).angle());
  };
  return moved(poses_a) >= kMoved && moved(poses_b) >= kMoved;
}

ArticulationEstimator::PairEstimates ArticulationEstimator::EstimatePairs() const {
  PairEstimates estimates;
  for (const auto& [ids, pair] : pairs_) estimates.emplace(ids, pair.joint.Estimate());
  return estimates;
}

void ArticulationEstimator::MergeSplitParts(const PairEstimates& estimates) {
  // Two moving bodies that the joint level finds rigidly joined, beyond doubt and over a while,
  // or whose features move by one rigid motion (MoveAsOne), are one part that the rigid-body
  // level found twice (features found late, or an occluding edge). The half to keep
  // (KeepFirstHalf) takes both's features.
  constexpr double kRigid = 0.95;
  constexpr int kMeasurements = 10;
  for (const auto& [ids, estimate] : estimates) {
    if (ids.first == 0 || bodies_.Merged(ids.first) || bodies_.Merged(ids.second)) continue;
    // Features that fit one motion need no joint-level evidence to wait for.
    if (!bodies_.MoveAsOne(ids.first, ids.second)) {
      if (estimate.num_measurements < kMeasurements) continue;
      if (estimate.probabilities[static_cast<int>(common::JointType::kRigid)] < kRigid &&
          !MovedTogether(ids.first, ids.second))
        continue;
    }
    const bool keep_first = KeepFirstHalf(
        MotionFromEnvironment(estimates, ids.first), MotionFromEnvironment(estimates, ids.second),
        static_cast<int>(bodies_.bodies()[ids.first].feature_ids.size()),
        static_cast<int>(bodies_.bodies()[ids.second].feature_ids.size()));
    const int absorbed = keep_first ? ids.second : ids.first;
    bodies_.Merge(absorbed, keep_first ? ids.first : ids.second);
  }
}

Belief ArticulationEstimator::MakeBelief(double time, const PairEstimates& estimates) const {
  Belief belief;
  belief.time = time;
  // Each moving body hangs from the tracked body it is most probably connected to; a tie goes to
  // the lower id (the environment first), as the kinematic tree grows from the environment.
  std::map<int, std::pair<int, double>> best_parent;  // child -> (parent, P(connected))
  std::map<int, int> support;                         // body id -> supporting features now
  for (const RigidBodyEstimate& body : bodies_.bodies())
    support[body.id] = static_cast<int>(body.feature_ids.size());
  // Two moving bodies joined rigidly are one part that the rigid-body level split (features
  // found late, or an occluding edge): until MergeSplitParts joins them, the half not kept
  // (KeepFirstHalf) is left out of the belief.
  std::set<int> parts_of_another;
  for (const auto& [ids, estimate] : estimates) {
    if (ids.first == 0) continue;
    if (estimate.type != common::JointType::kRigid ||
        estimate.probabilities[static_cast<int>(common::JointType::kRigid)] < 0.5)
      continue;
    const bool keep_first = KeepFirstHalf(MotionFromEnvironment(estimates, ids.first),
                                          MotionFromEnvironment(estimates, ids.second),
                                          support[ids.first], support[ids.second]);
    parts_of_another.insert(keep_first ? ids.second : ids.first);
  }
  for (const auto& [ids, estimate] : estimates) {
    // A body that lost its support (a few features left on an edge, or occluded) is no longer
    // measured: its joint keeps what it learnt while the body was seen, if it was seen to move
    // (a door turned edge-on); a body that never moved says nothing.
    if (support[ids.second] < options_.min_body_features && !SeenMoving(estimate)) continue;
    if (bodies_.Merged(ids.first) || bodies_.Merged(ids.second)) continue;
    if (parts_of_another.count(ids.second) || parts_of_another.count(ids.first)) continue;
    const double connected =
        1.0 - estimate.probabilities[static_cast<int>(common::JointType::kDisconnected)];
    auto it = best_parent.find(ids.second);
    if (it == best_parent.end() || connected > it->second.second + 1e-12)
      best_parent[ids.second] = {ids.first, connected};
  }
  for (const auto& [child, parent] : best_parent)
    belief.joints.push_back(ToWorld(parent.first, child, pairs_.at({parent.first, child}),
                                    estimates.at({parent.first, child})));
  // The joint the interaction was about comes first: among the parts seen to move, the one with
  // the most support.
  auto moved = [&](const JointBelief& joint) {
    return SeenMoving(joint.motion_translation, joint.motion_rotation);
  };
  std::stable_sort(belief.joints.begin(), belief.joints.end(),
                   [&](const JointBelief& a, const JointBelief& b) {
                     if (moved(a) != moved(b)) return moved(a);
                     return support[a.child_body] > support[b.child_body];
                   });
  for (size_t i = 0; i < belief.joints.size(); ++i) {
    if (i == 0 && friction_)
      EstimateFriction(&belief.joints[i]);
    else
      KeepFrictionPrior(&belief.joints[i], friction_ ? "not the joint the hand moved"
                                                     : "no hand description for the wrist");
  }
  return belief;
}

namespace {

/// The differential entropy of three independent Gaussians (the friction's), nats.
double FrictionEntropy(double stiction_std, double kinetic_std, double damping_std) {
  return GaussianEntropy(Eigen::Vector3d(stiction_std * stiction_std, kinetic_std * kinetic_std,
                                         damping_std * damping_std)
                             .asDiagonal()
                             .toDenseMatrix());
}

/// The largest standard deviation of a tangent covariance on S², rad.
double LargestStd(const Eigen::Matrix2d& covariance) {
  return std::sqrt(std::max(
      0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(covariance).eigenvalues().maxCoeff()));
}

}  // namespace

void ArticulationEstimator::KeepFrictionPrior(JointBelief* joint, const std::string& note) const {
  const double prior = joint->most_probable == common::JointType::kRevolute
                           ? options_.friction.prior_std_revolute
                           : options_.friction.prior_std;
  joint->stiction = joint->kinetic = joint->damping = FrictionGaussian{0.0, prior, false};
  joint->friction_note = note;
  joint->friction_entropy = FrictionEntropy(prior, prior, prior);
}

void ArticulationEstimator::EstimateFriction(JointBelief* joint) const {
  common::JointModel model;
  model.type = joint->most_probable;
  double axis_std = 0.0;
  Eigen::Vector3d point_std = Eigen::Vector3d::Zero();
  if (model.type == common::JointType::kPrismatic && joint->prismatic_valid) {
    model.axis_W = joint->prismatic_axis_W;
    axis_std = LargestStd(joint->prismatic_axis_covariance);
  } else if (model.type == common::JointType::kRevolute && joint->revolute_valid) {
    model.axis_W = joint->revolute_axis_W;
    model.point_W = joint->revolute_point_W;
    axis_std = LargestStd(joint->revolute_axis_covariance);
    point_std = joint->revolute_point_std;
  } else {
    KeepFrictionPrior(joint, "not a prismatic or revolute joint (yet)");
    return;
  }
  const FrictionEstimate estimate = friction_->Estimate(model, axis_std, point_std);
  joint->stiction = estimate.stiction;
  joint->kinetic = estimate.kinetic;
  joint->damping = estimate.damping;
  joint->friction_note = estimate.note;
  joint->friction_entropy =
      FrictionEntropy(estimate.stiction.std, estimate.kinetic.std, estimate.damping.std);
}

void ArticulationEstimator::SetHand(const HandInertia& hand) {
  friction_.emplace(hand, options_.friction);
}

void ArticulationEstimator::BeginInteraction() {
  hand_hold_.Release();
  if (friction_) friction_->BeginInteraction();
}

void ArticulationEstimator::SetHandVolume(const Eigen::AlignedBox3d& box_S) {
  hand_volume_S_ = box_S;
}

void ArticulationEstimator::AddWristSample(const WristSample& sample) {
  latest_X_WS_ = sample.X_WS;
  latest_wrist_time_ = sample.time;
  if (friction_) friction_->Add(sample);
}

Belief ArticulationEstimator::CurrentBelief() const { return belief_; }

std::vector<BodyShape> ArticulationEstimator::ReconstructShapes() const {
  // The joint that moves each part of the environment, by its most probable model.
  std::map<int, common::JointModel> joint_of_body;
  for (const JointBelief& joint : belief_.joints) {
    if (joint.parent_body != 0) continue;
    const std::optional<common::JointModel> model = MostProbableJointModel(joint);
    if (model && (model->type == common::JointType::kPrismatic ||
                  model->type == common::JointType::kRevolute))
      joint_of_body[joint.child_body] = *model;
  }
  return shapes_.Reconstruct(bodies_.bodies(), joint_of_body);
}

}  // namespace ipsim::estimator
