#include "estimator/hand_hold.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "estimator/lie.h"

namespace ipsim::estimator {
namespace {

// Hand poses are kept this long (seconds): an interaction's reach, close and move fit well
// within it, and the memory stays bounded over a long stream.
constexpr double kHandMemory = 120.0;

double Angle(const Eigen::Matrix3d& R) { return LogSO3(R).norm(); }

}  // namespace

HandHold::HandHold(HandHoldOptions options) : options_(options) {
  if (options_.frames < 2 || options_.min_features < 3 || !(options_.max_position_scatter > 0.0) ||
      !(options_.max_angle_scatter > 0.0) || !(options_.min_hand_motion > 0.0) ||
      options_.slip_frames < 1 || options_.rest_frames < 2 || !(options_.rest_distance > 0.0) ||
      !(options_.rest_angle > 0.0))
    throw std::invalid_argument("hand hold options outside their domain");
}

void HandHold::AddHandPose(double time, const Eigen::Isometry3d& X_CS) {
  X_CS_[time] = X_CS;
  X_CS_.erase(X_CS_.begin(), X_CS_.lower_bound(time - kHandMemory));
}

void HandHold::Release() {
  X_CS_.clear();
  history_.clear();
  held_body_ = -1;
  slipping_frames_ = 0;
}

bool HandHold::Holds(const std::deque<Observation>& history, Eigen::Isometry3d* X_SB_mean,
                     double* position_scatter, double* angle_scatter) const {
  if (static_cast<int>(history.size()) < options_.frames) return false;
  for (const Observation& o : history)
    if (o.support < options_.min_features) return false;
  const Eigen::Isometry3d& X_CS_first = X_CS_.at(history.front().time);
  const Eigen::Isometry3d& X_CS_last = X_CS_.at(history.back().time);
  if ((X_CS_last.translation() - X_CS_first.translation()).norm() < options_.min_hand_motion)
    return false;
  // The mean about the first observation: the spread is small, so the tangent mean is the mean.
  const Eigen::Isometry3d& X_ref = history.front().X_SB;
  Eigen::Vector3d p_sum = Eigen::Vector3d::Zero(), w_sum = Eigen::Vector3d::Zero();
  for (const Observation& o : history) {
    p_sum += o.X_SB.translation();
    w_sum += LogSO3(X_ref.linear().transpose() * o.X_SB.linear());
  }
  const double n = static_cast<double>(history.size());
  Eigen::Isometry3d mean = Eigen::Isometry3d::Identity();
  mean.translation() = p_sum / n;
  mean.linear() = X_ref.linear() * ExpSO3(w_sum / n);
  double max_p = 0.0, max_a = 0.0;
  for (const Observation& o : history) {
    max_p = std::max(max_p, (o.X_SB.translation() - mean.translation()).norm());
    max_a = std::max(max_a, Angle(mean.linear().transpose() * o.X_SB.linear()));
  }
  if (max_p > options_.max_position_scatter || max_a > options_.max_angle_scatter) return false;
  *X_SB_mean = mean;
  *position_scatter = max_p;
  *angle_scatter = max_a;
  return true;
}

void HandHold::Update(double time, const RigidBodyTracker& bodies) {
  if (!options_.enabled) return;
  const auto hand = X_CS_.find(time);
  if (held_body_ >= 0 && bodies.Merged(held_body_)) {
    held_body_ = -1;
    slipping_frames_ = 0;
  }
  int best = -1;
  Eigen::Isometry3d best_mean = Eigen::Isometry3d::Identity();
  double best_p = 0.0, best_a = 0.0;
  for (const RigidBodyEstimate& body : bodies.bodies()) {
    if (body.id == 0 || bodies.Merged(body.id)) continue;
    std::deque<Observation>& history = history_[body.id];
    if (hand == X_CS_.end()) {
      history.clear();  // The frames must be consecutive.
      continue;
    }
    const int support = static_cast<int>(body.feature_ids.size());
    history.push_back({time, hand->second.inverse() * body.X_CB, support});
    while (static_cast<int>(history.size()) > options_.frames) history.pop_front();
    if (body.id == held_body_ && support >= options_.min_features) {
      const Eigen::Isometry3d off = X_SB_held_.inverse() * history.back().X_SB;
      const bool away = off.translation().norm() > 2.0 * options_.max_position_scatter ||
                        Angle(off.linear()) > 2.0 * options_.max_angle_scatter;
      slipping_frames_ = away ? slipping_frames_ + 1 : 0;
      if (slipping_frames_ >= options_.slip_frames) {
        held_body_ = -1;
        slipping_frames_ = 0;
      }
    }
    Eigen::Isometry3d mean;
    double p = 0.0, a = 0.0;
    if (!Holds(history, &mean, &p, &a)) continue;
    if (body.id == held_body_) {
      // Refreshed while the part stays well seen and put.
      X_SB_held_ = mean;
      position_scatter_ = p;
      angle_scatter_ = a;
      continue;
    }
    if (best < 0 || p < best_p) {
      best = body.id;
      best_mean = mean;
      best_p = p;
      best_a = a;
    }
  }
  if (held_body_ < 0 && best >= 0) {
    held_body_ = best;
    X_SB_held_ = best_mean;
    position_scatter_ = best_p;
    angle_scatter_ = best_a;
    slipping_frames_ = 0;
  }
}

std::optional<Eigen::Isometry3d> HandHold::HeldPose(double time) const {
  if (held_body_ < 0) return std::nullopt;
  const auto hand = X_CS_.find(time);
  if (hand == X_CS_.end()) return std::nullopt;
  return hand->second * X_SB_held_;
}

std::vector<std::pair<double, Eigen::Isometry3d>> HandHold::PosesSinceHandRest(double time) const {
  std::vector<std::pair<double, Eigen::Isometry3d>> poses;
  if (held_body_ < 0) return poses;
  // Back from `time` to the newest frame that ends rest_frames frames of the hand at rest.
  const auto end = X_CS_.lower_bound(time);
  auto rest = X_CS_.end();
  for (auto it = end; it != X_CS_.begin();) {
    --it;
    int still = 1;
    for (auto back = it; back != X_CS_.begin() && still < options_.rest_frames; ++still) {
      --back;
      const Eigen::Isometry3d change = back->second.inverse() * it->second;
      if (change.translation().norm() > options_.rest_distance ||
          Angle(change.linear()) > options_.rest_angle)
        break;
    }
    if (still >= options_.rest_frames) {
      rest = it;
      break;
    }
  }
  if (rest == X_CS_.end()) return poses;
  for (auto it = rest; it != end; ++it) poses.emplace_back(it->first, it->second * X_SB_held_);
  return poses;
}

}  // namespace ipsim::estimator
