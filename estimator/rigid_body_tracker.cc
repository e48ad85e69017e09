#include "estimator/rigid_body_tracker.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>

#include "common/random.h"
#include "estimator/rigid_alignment.h"

namespace ipsim::estimator {

namespace {

void Require(bool condition, const std::string& what) {
  if (!condition) throw std::invalid_argument("RigidBodyTracker: " + what);
}

/// The adjoint of X = (R, p) on [ω; v] twists: Ad_X V is the twist V of frame B seen in A.
Matrix6d Adjoint(const Eigen::Isometry3d& X) {
  Matrix6d A = Matrix6d::Zero();
  const Eigen::Matrix3d R = X.linear();
  A.topLeftCorner<3, 3>() = R;
  A.bottomRightCorner<3, 3>() = R;
  A.bottomLeftCorner<3, 3>() = Skew(X.translation()) * R;
  return A;
}

/// d(X Exp(ε) p_B)/dε at ε = 0 for X = (R, p): R [-[p_B]x, I].
Eigen::Matrix<double, 3, 6> PointJacobian(const Eigen::Isometry3d& X, const Eigen::Vector3d& p_B) {
  Eigen::Matrix<double, 3, 6> J;
  J.leftCols<3>() = -X.linear() * Skew(p_B);
  J.rightCols<3>() = X.linear();
  return J;
}

Matrix6d Symmetrized(const Matrix6d& P) { return 0.5 * (P + P.transpose()); }

bool IsFinite(const Eigen::Isometry3d& X) { return X.matrix().allFinite(); }

}  // namespace

RigidBodyTracker::RigidBodyTracker(RigidBodyTrackerOptions options) : options_(options) {
  const RigidBodyTrackerOptions& o = options_;
  Require(o.ransac_iterations >= 1, "ransac_iterations must be at least 1");
  Require(o.ransac_inlier_threshold_m > 0 && o.inlier_threshold_m > 0,
          "inlier thresholds must be positive");
  Require(o.ransac_min_spread_m2 >= 0, "ransac_min_spread_m2 must not be negative");
  Require(o.outlier_frames_to_leave >= 1, "outlier_frames_to_leave must be at least 1");
  Require(o.min_features_new_body >= 3 && o.min_features_small_body >= 3,
          "min_features_new_body and min_features_small_body must be at least 3");
  Require(o.confirm_frames_small_body >= 1, "confirm_frames_small_body must be at least 1");
  Require(o.min_motion_to_segment_m >= 0, "min_motion_to_segment_m must not be negative");
  Require(o.history_frames >= 2, "history_frames must be at least 2");
  Require(o.rebuild_frames >= 2, "rebuild_frames must be at least 2");
  Require(o.normal_sigma_rad > 0 && o.normal_inlier_threshold_rad > 0,
          "normal_sigma_rad and normal_inlier_threshold_rad must be positive");
  Require(o.frames_to_assign >= 1 && o.frames_to_assign < o.history_frames,
          "frames_to_assign must be in [1, history_frames)");
  Require(o.min_features_update >= 3, "min_features_update must be at least 3");
  Require(o.update_iterations >= 1, "update_iterations must be at least 1");
  Require(o.process_sigma_rotation >= 0 && o.process_sigma_translation >= 0,
          "process noise must not be negative");
  Require(o.measurement_sigma_px >= 0 && o.measurement_sigma_depth_m >= 0 &&
              o.measurement_sigma_depth_per_m2 >= 0 && o.measurement_sigma_floor_m > 0,
          "measurement noise must not be negative (and the floor positive)");
  Require(o.focal_length_px > 0, "focal_length_px must be positive");
  Require(o.velocity_smoothing > 0 && o.velocity_smoothing <= 1,
          "velocity_smoothing must be in (0, 1]");
  Require(o.feature_refinement_frames >= 1, "feature_refinement_frames must be at least 1");
  Require(o.initial_sigma_rotation > 0 && o.initial_sigma_translation > 0,
          "initial sigmas must be positive");
}

const std::vector<RigidBodyEstimate>& RigidBodyTracker::bodies() const { return bodies_; }

int RigidBodyTracker::KeptFrames() const {
  return std::max(options_.history_frames, options_.rebuild_frames);
}

std::vector<std::pair<double, Eigen::Isometry3d>> RigidBodyTracker::RecentPoses(
    int body_id, int max_frames) const {
  Require(body_id >= 0 && body_id < static_cast<int>(bodies_.size()), "unknown body");
  const int H = KeptFrames();
  std::vector<std::pair<double, Eigen::Isometry3d>> poses;
  for (int lag = std::min(H, max_frames > 0 ? max_frames : H) - 1; lag >= 0; --lag) {
    if (frame_ - lag < 0) continue;
    const size_t slot = static_cast<size_t>((frame_ - lag) % H);
    if (const std::optional<Eigen::Isometry3d>& X = body_states_[body_id].history[slot])
      poses.emplace_back(frame_times_[slot], *X);
  }
  return poses;
}

void RigidBodyTracker::Merge(int absorbed, int kept) {
  const int n = static_cast<int>(bodies_.size());
  Require(absorbed > 0 && absorbed < n && kept >= 0 && kept < n && absorbed != kept,
          "Merge of unknown or equal bodies, or of the environment");
  const Eigen::Isometry3d X_KA = bodies_[kept].X_CB.inverse() * bodies_[absorbed].X_CB;
  for (auto& [id, f] : feature_states_) {
    if (f.body != absorbed) continue;
    f.body = kept;
    f.p_BF = X_KA * f.p_BF;
    if (f.n_BF) f.n_BF = X_KA.linear() * *f.n_BF;
    f.outlier_frames = 0;
  }
  for (const int id : bodies_[absorbed].feature_ids) bodies_[kept].feature_ids.push_back(id);
  std::sort(bodies_[kept].feature_ids.begin(), bodies_[kept].feature_ids.end());
  bodies_[absorbed].feature_ids.clear();
  body_states_[absorbed].retired = true;
}

bool RigidBodyTracker::Merged(int body_id) const {
  Require(body_id >= 0 && body_id < static_cast<int>(bodies_.size()), "unknown body");
  return body_states_[body_id].retired;
}

bool RigidBodyTracker::MoveAsOne(int a, int b) const {
  const int n = static_cast<int>(bodies_.size());
  Require(a >= 0 && a < n && b >= 0 && b < n, "MoveAsOne of an unknown body");
  if (a == 0 || b == 0 || a == b || body_states_[a].retired || body_states_[b].retired)
    return false;
  const int kept = KeptFrames();
  const auto slot = [kept](std::int64_t frame) { return static_cast<size_t>(frame % kept); };
  const int window = static_cast<int>(std::min<std::int64_t>(options_.history_frames - 1, frame_));
  if (window < 2) return false;
  constexpr double kInlierFraction = 0.8;
  for (const int lag : {window, window / 2}) {
    std::vector<Eigen::Vector3d> then, now;
    std::vector<int> owner;
    for (const auto& [id, f] : feature_states_) {
      if ((f.body != a && f.body != b) || f.outlier_frames != 0) continue;
      const std::optional<Eigen::Vector3d>& p_now = f.history[slot(frame_)];
      const std::optional<Eigen::Vector3d>& p_then = f.history[slot(frame_ - lag)];
      if (!p_now || !p_then) continue;
      then.push_back(*p_then);
      now.push_back(*p_now);
      owner.push_back(f.body);
    }
    const int count_a = static_cast<int>(std::count(owner.begin(), owner.end(), a));
    const int count_b = static_cast<int>(owner.size()) - count_a;
    if (count_a < options_.min_features_update || count_b < options_.min_features_update)
      return false;
    const auto inliers_of = [&](const Eigen::Isometry3d& T) {
      std::vector<bool> inlier(then.size());
      for (size_t k = 0; k < then.size(); ++k)
        inlier[k] =
            (T * then[k] - now[k]).norm() < AtDepth(options_.ransac_inlier_threshold_m, now[k]);
      return inlier;
    };
    std::optional<Eigen::Isometry3d> T = AlignPoints(now, then);
    if (!T) return false;
    // Refit on the first fit's inliers: a few features leaving either body would bias it.
    std::vector<bool> inlier = inliers_of(*T);
    std::vector<Eigen::Vector3d> then_in, now_in;
    for (size_t k = 0; k < then.size(); ++k)
      if (inlier[k]) {
        then_in.push_back(then[k]);
        now_in.push_back(now[k]);
      }
    if (static_cast<int>(then_in.size()) < options_.min_features_update) return false;
    T = AlignPoints(now_in, then_in);
    if (!T) return false;
    inlier = inliers_of(*T);
    int in_a = 0, in_b = 0, moved = 0;
    for (size_t k = 0; k < then.size(); ++k) {
      if (inlier[k]) ++(owner[k] == a ? in_a : in_b);
      if ((now[k] - then[k]).norm() > AtDepth(options_.min_motion_to_segment_m, now[k])) ++moved;
    }
    if (in_a < kInlierFraction * count_a || in_b < kInlierFraction * count_b ||
        2 * moved <= static_cast<int>(then.size()))
      return false;
  }
  return true;
}

int RigidBodyTracker::BodyOfFeature(int feature_id) const {
  const auto it = feature_states_.find(feature_id);
  return it == feature_states_.end() ? -1 : it->second.body;
}

void RigidBodyTracker::SetMotionPrediction(int body_id, const Eigen::Isometry3d& X_CB_predicted,
                                           const Matrix6d& covariance) {
  Require(body_id >= 0 && body_id < static_cast<int>(bodies_.size()),
          "SetMotionPrediction for unknown body " + std::to_string(body_id));
  Require(IsFinite(X_CB_predicted) && covariance.allFinite(), "prediction is not finite");
  Require((covariance - covariance.transpose()).cwiseAbs().maxCoeff() <=
              1e-9 * std::max(1.0, covariance.cwiseAbs().maxCoeff()),
          "prediction covariance is not symmetric");
  Require(covariance.llt().info() == Eigen::Success,
          "prediction covariance is not positive definite");
  Eigen::Isometry3d X = X_CB_predicted;
  // Re-orthonormalize: a pose composed through many products may have drifted off SO(3).
  X.linear() = Eigen::Quaterniond(X.linear()).normalized().toRotationMatrix();
  body_states_[body_id].prediction = Prediction{X, covariance};
}

Matrix6d RigidBodyTracker::MeasurementFreeCovariance() const {
  Vector6d d;
  const double r2 = options_.initial_sigma_rotation * options_.initial_sigma_rotation;
  const double t2 = options_.initial_sigma_translation * options_.initial_sigma_translation;
  d << r2, r2, r2, t2, t2, t2;
  return d.asDiagonal();
}

double AxialDepthSigma(const RigidBodyTrackerOptions& o, double z) {
  z = std::max(z, 0.05);
  return o.measurement_sigma_depth_m + o.measurement_sigma_depth_per_m2 * z * z +
         o.measurement_sigma_floor_m;
}

double RigidBodyTracker::AxialSigma(const Eigen::Vector3d& p_CF) const {
  return AxialDepthSigma(options_, p_CF.z());
}

Eigen::Matrix3d RigidBodyTracker::MeasurementCovariance(const Eigen::Vector3d& p_CF) const {
  const RigidBodyTrackerOptions& o = options_;
  const double z = std::max(p_CF.z(), 0.05);
  const double lateral =
      o.measurement_sigma_px * z / o.focal_length_px + o.measurement_sigma_floor_m;
  const double axial = AxialSigma(p_CF);
  return Eigen::Vector3d(lateral * lateral, lateral * lateral, axial * axial).asDiagonal();
}

double RigidBodyTracker::AtDepth(double threshold, const Eigen::Vector3d& p_CF) const {
  return std::max(threshold, options_.threshold_axial_sigmas * AxialSigma(p_CF));
}

void RigidBodyTracker::Predict(int body, double dt) {
  RigidBodyEstimate& b = bodies_[body];
  BodyState& s = body_states_[body];
  if (dt > 0) {
    const Eigen::Isometry3d step = ExpSE3(b.velocity * dt);
    const Matrix6d F = Adjoint(step.inverse());
    Vector6d q;
    const double r2 = options_.process_sigma_rotation * options_.process_sigma_rotation;
    const double t2 = options_.process_sigma_translation * options_.process_sigma_translation;
    q << r2, r2, r2, t2, t2, t2;
    b.X_CB = b.X_CB * step;
    b.covariance = Symmetrized(F * b.covariance * F.transpose() + Matrix6d(q.asDiagonal()) * dt);
  }
  if (s.prediction) {
    // Product of the two Gaussians in the tangent space at the constant-velocity prediction; the
    // joint prediction's covariance lives at its own mean, which differs from this tangent space
    // by Ad(Exp(δ)) ≈ I for the small δ between the two predictions.
    const Vector6d delta = LogSE3(b.X_CB.inverse() * s.prediction->X_CB);
    const Matrix6d information_cv = b.covariance.inverse();
    const Matrix6d information_joint = s.prediction->covariance.inverse();
    const Matrix6d P = Symmetrized((information_cv + information_joint).inverse());
    const Vector6d fused = P * (information_joint * delta);
    if (P.allFinite() && fused.allFinite()) {
      b.X_CB = b.X_CB * ExpSE3(fused);
      b.covariance = P;
    }
    s.prediction.reset();
  }
}

void RigidBodyTracker::Correct(int body, const std::vector<TrackedFeature>& features, double dt,
                               const Eigen::Isometry3d& X_CB_before, const PoseEvidence* evidence) {
  RigidBodyEstimate& b = bodies_[body];
  struct Measurement {
    Eigen::Vector3d p_BF, p_CF;
    Eigen::Matrix3d information;
  };
  // A surface normal n_CF = R_CB n_BF: it turns with the body, whatever the features' layout.
  struct NormalMeasurement {
    Eigen::Vector3d n_BF, n_CF;
    double information;  // Per axis, 1/rad².
  };
  std::vector<Measurement> measurements;
  std::vector<NormalMeasurement> normals;
  for (const TrackedFeature& f : features) {
    if (!f.has_depth) continue;
    const FeatureState& s = feature_states_.at(f.id);
    if (s.body != body) continue;
    // The feature's place in B was measured too: its noise adds to the current measurement's,
    // shrinking with the number of observations averaged into it.
    const Eigen::Matrix3d R = MeasurementCovariance(f.p_CF) * (1.0 + 1.0 / s.refinements);
    measurements.push_back({s.p_BF, f.p_CF, R.inverse()});
    if (f.has_normal && s.n_BF) {
      const double variance = options_.normal_sigma_rad * options_.normal_sigma_rad +
                              s.n_BF_sigma * s.n_BF_sigma + f.normal_sigma * f.normal_sigma;
      normals.push_back({*s.n_BF, f.n_CF, 1.0 / variance});
    }
  }
  if (static_cast<int>(measurements.size()) < options_.min_features_update) return;

  const Eigen::Isometry3d X_pred = b.X_CB;
  const Matrix6d prior_information = b.covariance.inverse();
  Eigen::Isometry3d X = X_pred;
  Matrix6d A;
  const double c2 = options_.inlier_threshold_m * options_.inlier_threshold_m;
  const double gate2 = options_.measurement_gate_sigma * options_.measurement_gate_sigma;
  std::vector<double> weights(measurements.size(), 1.0);
  const double normal_c2 =
      options_.normal_inlier_threshold_rad * options_.normal_inlier_threshold_rad;
  std::vector<double> normal_weights(normals.size(), 0.0);
  for (size_t i = 0; i < normals.size(); ++i) normal_weights[i] = normals[i].information;
  // Gauss–Newton on the MAP cost |Log(X_pred⁻¹ X)|²_P⁻¹ + Σ w |p_CF - X p_BF|²_R⁻¹ with X =
  // X_i Exp(ε). First iteratively reweighted with Cauchy weights w = 1 / (1 + r²/c²), which
  // tolerate a poor prediction (a part that starts moving) while the features that left the body
  // fade out; then with the measurements within the Mahalanobis gate of that fit at full weight,
  // so that features drifting away slowly do not drag the body along.
  // One stage of Gauss–Newton from X; false if it failed numerically.
  const auto solve = [&](bool gated) {
    for (int iteration = 0; iteration < options_.update_iterations; ++iteration) {
      A = prior_information;
      Vector6d g = -prior_information * LogSE3(X_pred.inverse() * X);
      for (size_t i = 0; i < measurements.size(); ++i) {
        const Measurement& m = measurements[i];
        const Eigen::Vector3d r = m.p_CF - X * m.p_BF;
        const double w = gated ? weights[i] : 1.0 / (1.0 + r.squaredNorm() / c2);
        if (w == 0.0) continue;
        const Eigen::Matrix<double, 3, 6> J = PointJacobian(X, m.p_BF);
        const Eigen::Matrix<double, 6, 3> JtW = J.transpose() * (w * m.information);
        A.noalias() += JtW * J;
        g.noalias() += JtW * r;
      }
      for (size_t i = 0; i < normals.size(); ++i) {
        const NormalMeasurement& m = normals[i];
        const Eigen::Vector3d r = m.n_CF - X.linear() * m.n_BF;
        const double w =
            gated ? normal_weights[i] : m.information / (1.0 + r.squaredNorm() / normal_c2);
        if (w == 0.0) continue;
        // d(R Exp(ω) n)/dω = -R [n]x; a normal says nothing of the position.
        const Eigen::Matrix3d J = -X.linear() * Skew(m.n_BF);
        A.topLeftCorner<3, 3>().noalias() += w * J.transpose() * J;
        g.head<3>().noalias() += w * J.transpose() * r;
      }
      if (evidence != nullptr && body != 0)
        evidence->Accumulate(body, X, {gated, options_.measurement_gate_sigma}, &A, &g);
      const Vector6d epsilon = A.ldlt().solve(g);
      if (!epsilon.allFinite()) return false;
      X = X * ExpSE3(epsilon);
      if (epsilon.squaredNorm() < 1e-16) break;
    }
    return true;
  };
  if (!solve(false)) return;
  int inliers = 0;
  for (size_t i = 0; i < measurements.size(); ++i) {
    const Eigen::Vector3d r = measurements[i].p_CF - X * measurements[i].p_BF;
    weights[i] = r.dot(measurements[i].information * r) < gate2 ? 1.0 : 0.0;
    inliers += weights[i] > 0 ? 1 : 0;
  }
  for (size_t i = 0; i < normals.size(); ++i) {
    const Eigen::Vector3d r = normals[i].n_CF - X.linear() * normals[i].n_BF;
    normal_weights[i] =
        r.squaredNorm() * normals[i].information < gate2 ? normals[i].information : 0.0;
  }
  // Too few within the gate: the Cauchy fit stands.
  if (inliers >= options_.min_features_update && !solve(true)) return;
  const Matrix6d P = Symmetrized(A.inverse());
  if (!IsFinite(X) || !P.allFinite()) return;
  b.X_CB = X;
  b.covariance = P;
  if (dt > 0) {
    const Vector6d measured = LogSE3(X_CB_before.inverse() * X) / dt;
    b.velocity =
        (1.0 - options_.velocity_smoothing) * b.velocity + options_.velocity_smoothing * measured;
  }
}

std::optional<int> RigidBodyTracker::OldestCommonLag(const FeatureState& f, int body) const {
  if (body_states_[body].retired) return std::nullopt;
  const int kept = KeptFrames();
  const auto slot = [kept](std::int64_t frame) { return static_cast<size_t>(frame % kept); };
  if (!f.history[slot(frame_)] || !body_states_[body].history[slot(frame_)]) return std::nullopt;
  for (int lag = options_.history_frames - 1; lag >= 1; --lag) {
    if (frame_ - lag < 0) continue;
    if (f.history[slot(frame_ - lag)] && body_states_[body].history[slot(frame_ - lag)]) return lag;
  }
  return std::nullopt;
}

std::optional<Eigen::Vector3d> RigidBodyTracker::PredictionSince(const FeatureState& f, int body,
                                                                 int lag) const {
  const int kept = KeptFrames();
  const auto slot = [kept](std::int64_t frame) { return static_cast<size_t>(frame % kept); };
  const std::optional<Eigen::Isometry3d>& X_now = body_states_[body].history[slot(frame_)];
  const std::optional<Eigen::Vector3d>& p_then = f.history[slot(frame_ - lag)];
  const std::optional<Eigen::Isometry3d>& X_then = body_states_[body].history[slot(frame_ - lag)];
  if (!X_now || !p_then || !X_then) return std::nullopt;
  return Eigen::Vector3d(*X_now * (X_then->inverse() * *p_then));
}

std::optional<double> RigidBodyTracker::HistoryResidual(const FeatureState& f, int body) const {
  const std::optional<int> lag = OldestCommonLag(f, body);
  if (!lag) return std::nullopt;
  const Eigen::Vector3d& p_now = *f.history[static_cast<size_t>(frame_ % KeptFrames())];
  // The longest baseline discriminates best between bodies that move slowly relative to each
  // other; the half-way check keeps a feature that moved late in the window from fitting a body
  // that moved by as much early in it (a door opening along a drawer's path just after the drawer
  // came to rest).
  double residual = (*PredictionSince(f, body, *lag) - p_now).norm();
  if (*lag >= 2)
    if (const std::optional<Eigen::Vector3d> p_half = PredictionSince(f, body, *lag / 2))
      residual = std::max(residual, (*p_half - p_now).norm());
  return residual;
}

std::optional<double> RigidBodyTracker::RecentMotionDifference(const FeatureState& f, int a,
                                                               int b) const {
  const std::optional<int> lag_a = OldestCommonLag(f, a), lag_b = OldestCommonLag(f, b);
  if (!lag_a || !lag_b) return std::nullopt;
  const int lag = std::min(*lag_a, *lag_b);
  return (*PredictionSince(f, a, lag) - *PredictionSince(f, b, lag)).norm();
}

void RigidBodyTracker::Join(FeatureState& f, int body, const TrackedFeature& feature) {
  f.body = body;
  f.p_BF = bodies_[body].X_CB.inverse() * feature.p_CF;
  f.n_BF = std::nullopt;
  if (feature.has_normal) {
    f.n_BF = bodies_[body].X_CB.linear().transpose() * feature.n_CF;
    f.n_BF_sigma = feature.normal_sigma;
  }
  f.refinements = 1;
  f.outlier_frames = 0;
}

void RigidBodyTracker::AssignAndReassign(const std::vector<TrackedFeature>& features) {
  const int n_bodies = static_cast<int>(bodies_.size());
  const double threshold = options_.inlier_threshold_m;

  // Classify every assigned feature against its body's corrected pose first, so that the
  // nearest-neighbour choice below sees this frame's supporting features.
  for (const TrackedFeature& f : features) {
    if (!f.has_depth) continue;
    FeatureState& s = feature_states_.at(f.id);
    if (s.body < 0) continue;
    const Eigen::Isometry3d& X_CB = bodies_[s.body].X_CB;
    const double residual = (X_CB * s.p_BF - f.p_CF).norm();
    if (residual < AtDepth(threshold, f.p_CF)) {
      s.outlier_frames = 0;
      // Only close fits refine the feature's place: one that is leaving the body would carry
      // the body's frame with it.
      if (s.refinements < options_.feature_refinement_frames &&
          residual < options_.refinement_threshold_m) {
        ++s.refinements;
        s.p_BF += (X_CB.inverse() * f.p_CF - s.p_BF) / s.refinements;
      }
    } else {
      ++s.outlier_frames;
    }
  }

  const auto nearest_body = [&](const Eigen::Vector3d& p_CF, const std::vector<int>& among) {
    int best = among.front();
    double best_d2 = std::numeric_limits<double>::infinity();
    for (const TrackedFeature& g : features) {
      if (!g.has_depth) continue;
      const FeatureState& t = feature_states_.at(g.id);
      if (t.body < 0 || t.outlier_frames != 0) continue;
      if (std::find(among.begin(), among.end(), t.body) == among.end()) continue;
      const double d2 = (g.p_CF - p_CF).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best = t.body;
      }
    }
    return best;
  };

  for (const TrackedFeature& f : features) {
    if (!f.has_depth) continue;
    FeatureState& s = feature_states_.at(f.id);
    if (s.body >= 0 && s.outlier_frames < options_.outlier_frames_to_leave) continue;
    if (s.body < 0 && n_bodies > 1 && s.depth_frames < options_.frames_to_assign) continue;

    const double fit_threshold = AtDepth(threshold, f.p_CF);
    std::vector<double> residual(n_bodies, std::numeric_limits<double>::infinity());
    std::vector<int> fits;
    int best = -1;
    for (int c = 0; c < n_bodies; ++c) {
      const std::optional<double> e = HistoryResidual(s, c);
      if (!e) continue;
      residual[c] = *e;
      if (*e < fit_threshold) fits.push_back(c);
      if (best < 0 || *e < residual[best]) best = c;
    }

    if (s.body < 0) {
      // A new feature: the body its recent motion follows; several when they have not moved
      // apart lately, then the one of its nearest supporting neighbour.
      std::vector<int> all(n_bodies);
      for (int c = 0; c < n_bodies; ++c) all[c] = c;
      int body;
      if (fits.size() == 1) {
        body = fits.front();
      } else if (fits.size() > 1) {
        body = nearest_body(f.p_CF, fits);
      } else if (best >= 0) {
        body = best;
      } else {
        body = nearest_body(f.p_CF, all);
      }
      Join(s, body, f);
      continue;
    }
    // A feature that left its body's fit: moves to another body that explains its recent motion
    // where its own does not. Otherwise it stays (down-weighted in the update) and may found a
    // new body in Segment().
    if (residual[s.body] < fit_threshold) continue;
    // Only to a body whose recent motion at the feature differs from its own body's by more than
    // the fit threshold: between two bodies that have lately been still relative to each other
    // (a drawer at rest and the cabinet), the one that "fits" a feature starting to move on a
    // third part does so by its pose's noise alone.
    int target = -1;
    for (int c : fits) {
      if (c == s.body || (target >= 0 && residual[c] >= residual[target])) continue;
      const std::optional<double> apart = RecentMotionDifference(s, s.body, c);
      if (apart && *apart < fit_threshold) continue;
      target = c;
    }
    if (target >= 0) Join(s, target, f);
  }
}

namespace {

/// Of `members` (indices into p), the largest group linked by neighbours nearer than √link2,
/// ascending.
std::vector<int> LargestLinkedGroup(const std::vector<int>& members,
                                    const std::vector<Eigen::Vector3d>& p, double link2) {
  const size_t n = members.size();
  std::vector<bool> grouped(n, false);
  std::vector<int> largest;
  for (size_t seed = 0; seed < n; ++seed) {
    if (grouped[seed]) continue;
    std::vector<int> group{static_cast<int>(seed)};
    grouped[seed] = true;
    for (size_t k = 0; k < group.size(); ++k)
      for (size_t j = 0; j < n; ++j)
        if (!grouped[j] && (p[members[group[k]]] - p[members[j]]).squaredNorm() < link2) {
          grouped[j] = true;
          group.push_back(static_cast<int>(j));
        }
    if (group.size() > largest.size()) largest = std::move(group);
  }
  std::vector<int> result;
  for (int k : largest) result.push_back(members[k]);
  // In the order of `members`, as the inliers were before.
  std::sort(result.begin(), result.end());
  return result;
}

}  // namespace

bool RigidBodyTracker::ConfirmSmallGroup(const std::vector<int>& group,
                                         const std::vector<const TrackedFeature*>& candidates) {
  std::vector<int> ids;
  for (int i : group) ids.push_back(candidates[i]->id);
  std::sort(ids.begin(), ids.end());
  SmallGroup& last = small_group_;
  std::vector<int> common;
  std::set_intersection(ids.begin(), ids.end(), last.feature_ids.begin(), last.feature_ids.end(),
                        std::back_inserter(common));
  // The same group: found in the previous frame's search, and most of it the same features.
  const bool same = last.last_frame == frame_ - 1 && 4 * common.size() >= 3 * ids.size();
  last.searches = same ? last.searches + 1 : 1;
  last.feature_ids = std::move(ids);
  last.last_frame = frame_;
  return last.searches >= options_.confirm_frames_small_body;
}

void RigidBodyTracker::Segment(const std::vector<TrackedFeature>& features, double time,
                               double dt) {
  const RigidBodyTrackerOptions& o = options_;
  const int H = o.history_frames;
  const int kept = KeptFrames();
  const auto slot = [kept](std::int64_t frame) { return static_cast<size_t>(frame % kept); };
  // Candidates: the features that left their body's fit, whichever body that was: a part that
  // starts to move may have had its features spread over the environment and a part at rest
  // beside it, and neither share alone would be enough to found it. Their motion is taken in C,
  // where a new part's features agree on one motion whatever bodies they leave, over one window
  // common to all of them (where they were `lag` frames ago against now), the longest that most
  // of them moved over relative to their own bodies: features found at different times on a part
  // that was already moving (a drawer's side as it comes out) moved by different amounts since
  // they joined, and no single motion would explain them.
  std::vector<const TrackedFeature*> leaving;
  for (const TrackedFeature& f : features) {
    if (!f.has_depth) continue;
    const FeatureState& s = feature_states_.at(f.id);
    if (s.body < 0 || s.outlier_frames < o.outlier_frames_to_leave) continue;
    leaving.push_back(&f);
  }
  const int fewest = std::min(o.min_features_new_body, o.min_features_small_body);
  if (static_cast<int>(leaving.size()) < fewest) return;
  std::vector<const TrackedFeature*> candidates;
  std::vector<Eigen::Vector3d> p_anchor, p_now;  // Both in C.
  int candidates_lag = 0;                        // p_anchor is where they were then.
  for (int lag = std::min<std::int64_t>(H - 1, frame_); lag >= 1; --lag) {
    std::vector<const TrackedFeature*> moved;
    std::vector<Eigen::Vector3d> then, now;
    for (const TrackedFeature* f : leaving) {
      const FeatureState& s = feature_states_.at(f->id);
      const std::optional<Eigen::Vector3d>& p_then = s.history[slot(frame_ - lag)];
      // Where its body's motion since then would have carried it.
      const std::optional<Eigen::Vector3d> p_carried = PredictionSince(s, s.body, lag);
      if (!p_then || !p_carried) continue;
      if ((f->p_CF - *p_carried).norm() < AtDepth(o.min_motion_to_segment_m, f->p_CF)) continue;
      moved.push_back(f);
      then.push_back(*p_then);
      now.push_back(f->p_CF);
    }
    if (moved.size() > candidates.size()) {
      candidates = std::move(moved);
      p_anchor = std::move(then);
      p_now = std::move(now);
      candidates_lag = lag;
    }
  }
  common::SplitMix64 rng(common::DeriveSeed(
      common::DeriveSeed(o.seed, static_cast<std::uint64_t>(frame_)), std::uint64_t{0}));
  std::vector<double> ransac_threshold;
  for (const TrackedFeature* f : candidates)
    ransac_threshold.push_back(AtDepth(o.ransac_inlier_threshold_m, f->p_CF));
  // A part is one piece: of the features that agree with a motion, the largest group linked
  // by neighbours nearer than segment_link_distance_m. Far apart, noise that happens to agree
  // with a small motion (a far floor's depth steps) would otherwise join a part found early.
  const double link2 = o.segment_link_distance_m * o.segment_link_distance_m;
  std::vector<bool> taken(candidates.size(), false);
  while (true) {
    std::vector<int> open;
    for (size_t i = 0; i < candidates.size(); ++i)
      if (!taken[i]) open.push_back(static_cast<int>(i));
    const int n = static_cast<int>(open.size());
    if (n < fewest) break;

    const auto inliers_of = [&](const Eigen::Isometry3d& T) {
      std::vector<int> inliers;
      for (int i : open)
        if ((T * p_anchor[i] - p_now[i]).norm() < ransac_threshold[i]) inliers.push_back(i);
      return LargestLinkedGroup(inliers, p_now, link2);
    };
    std::vector<int> best;
    for (int iteration = 0; iteration < o.ransac_iterations; ++iteration) {
      const int a = open[rng.Next() % n], b = open[rng.Next() % n], c = open[rng.Next() % n];
      if (a == b || b == c || a == c) continue;
      const std::optional<Eigen::Isometry3d> T =
          AlignPoints({p_now[a], p_now[b], p_now[c]}, {p_anchor[a], p_anchor[b], p_anchor[c]},
                      o.ransac_min_spread_m2);
      if (!T) continue;
      std::vector<int> inliers = inliers_of(*T);
      if (inliers.size() > best.size()) best = std::move(inliers);
    }
    // A part that moves carries with it most of the leaving features around it; a minority
    // that agrees is the debris of occluding edges (features dragged along a moving
    // silhouette). Only the open candidates within the link distance of the group count.
    int near = 0;
    for (int i : open)
      for (int j : best)
        if ((p_now[i] - p_now[j]).squaredNorm() < link2) {
          ++near;
          break;
        }
    if (2 * static_cast<int>(best.size()) <= near) break;
    if (static_cast<int>(best.size()) < o.min_features_new_body) {
      if (static_cast<int>(best.size()) < o.min_features_small_body ||
          !ConfirmSmallGroup(best, candidates))
        break;
    }
    // Refit on all inliers and take the inliers of the refit.
    std::vector<Eigen::Vector3d> from, to;
    for (int i : best) {
      from.push_back(p_anchor[i]);
      to.push_back(p_now[i]);
    }
    const std::optional<Eigen::Isometry3d> T = AlignPoints(to, from);
    if (T) {
      std::vector<int> refit = inliers_of(*T);
      if (refit.size() >= std::min<size_t>(best.size(), o.min_features_new_body))
        best = std::move(refit);
    }
    small_group_ = SmallGroup{};
    for (int i : best) taken[i] = true;

    // A group that an existing body explains after all (its motion in the history window was
    // too small to tell before) joins that body instead of duplicating it.
    // The group's motion, fitted to all of it, is compared with each body's over the same
    // frames at the group's points (less noisy than each feature's own track), since the
    // window began and since half as long: a door that swings just after a drawer above it
    // came to rest may have moved as far as the drawer did over the window, but not when.
    // Only a body whose motion differs there from that of the body a feature left counts: one
    // at rest with it explains the feature's small motion no better.
    const auto motion_of = [&](int body, int lag) -> std::optional<Eigen::Isometry3d> {
      const std::optional<Eigen::Isometry3d>& X_then =
          body_states_[body].history[slot(frame_ - lag)];
      const std::optional<Eigen::Isometry3d>& X_now = body_states_[body].history[slot(frame_)];
      if (body_states_[body].retired || !X_then || !X_now) return std::nullopt;
      return Eigen::Isometry3d(*X_now * X_then->inverse());
    };
    // Per member of best, whether body c moved with the group over `lag` frames (none where
    // either motion is unknown); a member without a position then is not judged (true,
    // unless it left c).
    const auto moved_with = [&](int c, int lag) {
      std::vector<bool> with(best.size(), false);
      std::vector<Eigen::Vector3d> then, now;
      std::vector<size_t> known;
      for (size_t k = 0; k < best.size(); ++k) {
        const FeatureState& s = feature_states_.at(candidates[best[k]]->id);
        const std::optional<Eigen::Vector3d>& p = s.history[slot(frame_ - lag)];
        if (!p) {
          with[k] = s.body != c;
          continue;
        }
        then.push_back(*p);
        now.push_back(p_now[best[k]]);
        known.push_back(k);
      }
      const std::optional<Eigen::Isometry3d> M_c = motion_of(c, lag);
      const std::optional<Eigen::Isometry3d> T_group =
          static_cast<int>(known.size()) >= o.min_features_update ? AlignPoints(now, then)
                                                                  : std::nullopt;
      if (!M_c || !T_group) return std::vector<bool>(best.size(), false);
      for (size_t j = 0; j < known.size(); ++j) {
        const size_t k = known[j];
        const int i = best[k];
        const int own = feature_states_.at(candidates[i]->id).body;
        if (c == own) continue;
        const Eigen::Vector3d p_c = *M_c * then[j];
        if ((p_c - *T_group * then[j]).norm() >= ransac_threshold[i]) continue;
        const std::optional<Eigen::Isometry3d> M_own = motion_of(own, lag);
        if (M_own && (p_c - *M_own * then[j]).norm() < ransac_threshold[i]) continue;
        with[k] = true;
      }
      return with;
    };
    int existing = -1;
    for (int c = 0; c < static_cast<int>(bodies_.size()) && existing < 0; ++c) {
      const std::vector<bool> whole = moved_with(c, candidates_lag);
      const std::vector<bool> half =
          candidates_lag >= 2 ? moved_with(c, candidates_lag / 2) : whole;
      int explained = 0;
      for (size_t k = 0; k < best.size(); ++k) explained += whole[k] && half[k] ? 1 : 0;
      if (2 * explained > static_cast<int>(best.size())) existing = c;
    }
    if (existing >= 0) {
      for (int i : best) Join(feature_states_.at(candidates[i]->id), existing, *candidates[i]);
      continue;
    }

    // A new body: origin at its features' centroid, axes parallel to C's.
    const int id = static_cast<int>(bodies_.size());
    RigidBodyEstimate body;
    body.id = id;
    body.created_time = time;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int i : best) centroid += candidates[i]->p_CF;
    centroid /= static_cast<double>(best.size());
    body.X_CB = Eigen::Isometry3d::Identity();
    body.X_CB.translation() = centroid;

    // Its covariance: what its features say about the pose, plus a weak prior.
    Matrix6d information = MeasurementFreeCovariance().inverse();
    for (int i : best) {
      const Eigen::Vector3d p_BF = candidates[i]->p_CF - centroid;
      const Eigen::Matrix<double, 3, 6> J = PointJacobian(body.X_CB, p_BF);
      information +=
          J.transpose() * (2.0 * MeasurementCovariance(candidates[i]->p_CF)).inverse() * J;
    }
    body.covariance = Symmetrized(information.inverse());

    // Its past poses, from where its features were in the history window (so that history
    // tests can judge other features against it at once), and from the last step its velocity.
    BodyState state;
    state.history.assign(kept, std::nullopt);
    state.history[slot(frame_)] = body.X_CB;
    // Its features' positions in B are fixed; where they were `lag` frames ago gives its pose
    // then. Few or clustered features pin its position but not its orientation (a 5-cm patch
    // with millimetres of tracking drift turns by tenths of a radian): where n features of
    // spread s (m) give an orientation worse than kMaxRotationSigma under the noise σ their fit
    // leaves (σ / (√n s), σ at least the measurement floor), the orientation of the pose a frame
    // later is kept and only the position is fitted.
    constexpr double kMaxRotationSigma = 0.02;
    const Eigen::Isometry3d X_BC_new = body.X_CB.inverse();
    Eigen::Matrix3d R_later = body.X_CB.linear();
    const auto pose_then = [&](const std::vector<Eigen::Vector3d>& then,
                               const std::vector<Eigen::Vector3d>& now) {
      std::optional<Eigen::Isometry3d> S = AlignPoints(now, then, o.ransac_min_spread_m2);
      if (S) {
        double squared = 0.0;
        for (size_t k = 0; k < then.size(); ++k) squared += (now[k] - *S * then[k]).squaredNorm();
        const double n = static_cast<double>(then.size());
        const double sigma = std::max(o.measurement_sigma_floor_m, std::sqrt(squared / n));
        S = AlignPoints(now, then, sigma * sigma / (kMaxRotationSigma * kMaxRotationSigma * n));
      }
      if (S) return Eigen::Isometry3d(S->inverse() * body.X_CB);  // p_now = S p_then
      Eigen::Vector3d mean_then = Eigen::Vector3d::Zero(), mean_B = Eigen::Vector3d::Zero();
      for (size_t k = 0; k < then.size(); ++k) {
        mean_then += then[k];
        mean_B += X_BC_new * now[k];
      }
      mean_then /= static_cast<double>(then.size());
      mean_B /= static_cast<double>(then.size());
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.linear() = R_later;
      X.translation() = mean_then - R_later * mean_B;
      return X;
    };
    // Going back, the features' recorded positions end where they were not yet on the part
    // (an edge feature that slid onto it, a depth from the background behind): the rebuild
    // stops at the first frame where fewer than half of them fit its pose within
    // kRebuildInlierFactor inlier thresholds, and a minority that does not is left out of it.
    constexpr double kRebuildInlierFactor = 2.0;
    for (int lag = 1; lag < kept && frame_ - lag >= 0; ++lag) {
      std::vector<Eigen::Vector3d> then, now;
      for (int i : best) {
        const std::optional<Eigen::Vector3d>& p =
            feature_states_.at(candidates[i]->id).history[slot(frame_ - lag)];
        if (!p) continue;
        then.push_back(*p);
        now.push_back(candidates[i]->p_CF);
      }
      if (static_cast<int>(then.size()) < o.min_features_update) continue;
      Eigen::Isometry3d X_then = pose_then(then, now);
      std::vector<Eigen::Vector3d> then_in, now_in;
      for (size_t k = 0; k < then.size(); ++k) {
        if ((then[k] - X_then * (X_BC_new * now[k])).norm() <
            kRebuildInlierFactor * AtDepth(o.inlier_threshold_m, then[k])) {
          then_in.push_back(then[k]);
          now_in.push_back(now[k]);
        }
      }
      if (2 * then_in.size() < then.size() ||
          static_cast<int>(then_in.size()) < o.min_features_update)
        break;
      if (then_in.size() < then.size()) X_then = pose_then(then_in, now_in);
      R_later = X_then.linear();
      state.history[slot(frame_ - lag)] = X_then;
      if (lag == 1 && dt > 0) body.velocity = LogSE3(X_then.inverse() * body.X_CB) / dt;
    }
    bodies_.push_back(body);
    body_states_.push_back(std::move(state));
    for (int i : best) Join(feature_states_.at(candidates[i]->id), id, *candidates[i]);
  }
}

void RigidBodyTracker::Update(double time, const std::vector<TrackedFeature>& features,
                              const PoseEvidence* evidence) {
  Require(std::isfinite(time), "time is not finite");
  Require(frame_ < 0 || time >= last_time_, "time went backwards");
  {
    std::vector<int> ids;
    ids.reserve(features.size());
    for (const TrackedFeature& f : features) ids.push_back(f.id);
    std::sort(ids.begin(), ids.end());
    Require(std::adjacent_find(ids.begin(), ids.end()) == ids.end(), "two features share an id");
  }
  const double dt = frame_ < 0 ? 0.0 : time - last_time_;
  ++frame_;
  last_time_ = time;
  const int H = KeptFrames();
  const size_t slot = static_cast<size_t>(frame_ % H);
  if (frame_times_.empty()) frame_times_.assign(H, 0.0);
  frame_times_[slot] = time;

  if (bodies_.empty()) {
    RigidBodyEstimate environment;
    environment.id = 0;
    environment.created_time = time;
    // Body 0 is identity by definition at the start; a small covariance keeps it invertible.
    environment.covariance = Matrix6d::Identity() * 1e-12;
    bodies_.push_back(environment);
    BodyState state;
    state.history.assign(H, std::nullopt);
    body_states_.push_back(std::move(state));
  }

  for (auto& [id, s] : feature_states_) s.seen = false;
  for (const TrackedFeature& f : features) {
    FeatureState& s = feature_states_[f.id];
    s.seen = true;
    if (s.history.empty()) s.history.assign(H, std::nullopt);
    // A depth that is not finite is treated as none, whatever has_depth says.
    const bool depth = f.has_depth && f.p_CF.allFinite() && f.p_CF.z() > 0;
    s.history[slot] = depth ? std::optional<Eigen::Vector3d>(f.p_CF) : std::nullopt;
    if (depth) ++s.depth_frames;
  }
  std::erase_if(feature_states_, [](const auto& entry) { return !entry.second.seen; });
  // The rest of the frame works on the features with a usable depth only (has_depth cleared on
  // a private copy where the caller's p_CF is not finite).
  std::vector<TrackedFeature> usable = features;
  for (TrackedFeature& f : usable) {
    if (!(f.has_depth && f.p_CF.allFinite() && f.p_CF.z() > 0)) f.has_depth = false;
    // A normal counts only with a depth, finite, of unit length and with a positive noise.
    if (!(f.has_normal && f.has_depth && f.n_CF.allFinite() &&
          std::abs(f.n_CF.norm() - 1.0) < 1e-3 && std::isfinite(f.normal_sigma) &&
          f.normal_sigma > 0.0))
      f.has_normal = false;
  }

  const int n_bodies = static_cast<int>(bodies_.size());
  for (int b = 0; b < n_bodies; ++b) {
    const Eigen::Isometry3d X_before = bodies_[b].X_CB;
    if (b == 0 && options_.static_environment) {
      body_states_[b].history[slot] = bodies_[b].X_CB;
      continue;
    }
    Predict(b, dt);
    Correct(b, usable, dt, X_before, evidence);
    body_states_[b].history[slot] = bodies_[b].X_CB;
  }
  AssignAndReassign(usable);
  Segment(usable, time, dt);

  for (RigidBodyEstimate& b : bodies_) b.feature_ids.clear();
  for (const TrackedFeature& f : usable) {
    if (!f.has_depth) continue;
    const FeatureState& s = feature_states_.at(f.id);
    if (s.body >= 0 && s.outlier_frames == 0) bodies_[s.body].feature_ids.push_back(f.id);
  }
  for (RigidBodyEstimate& b : bodies_) std::sort(b.feature_ids.begin(), b.feature_ids.end());
}

}  // namespace ipsim::estimator
