#include "estimator/friction_estimator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include <Eigen/Geometry>
#include <Eigen/LU>

namespace ipsim::estimator {
namespace {

void Require(bool condition, const char* message) {
  if (!condition) throw std::invalid_argument(std::string("FrictionEstimator: ") + message);
}

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

/// The working force and the hand's motion along one joint at one sample.
struct JointSample {
  double time = 0.0;
  double tau = 0.0;    // Working force along (or torque about) the joint, N or N m.
  double speed = 0.0;  // Hand's q̇ along the joint, m/s or rad/s.
  double accel = 0.0;  // Its q̈.
  double lever = 1.0;  // Metres per unit q at the hand (1 for prismatic).
};

/// The median of `values` (copied).
double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  return values[mid];
}

/// Inverse-variance fusion of the measured Gaussians of `parts`.
FrictionGaussian Fuse(const std::vector<FrictionGaussian>& parts, double prior_std) {
  double information = 0.0, weighted = 0.0;
  for (const FrictionGaussian& g : parts) {
    if (!g.measured || !(g.std > 0.0)) continue;
    information += 1.0 / (g.std * g.std);
    weighted += g.mean / (g.std * g.std);
  }
  FrictionGaussian fused;
  if (information <= 0.0) {
    fused.std = prior_std;
    return fused;
  }
  fused.mean = weighted / information;
  fused.std = std::sqrt(1.0 / information);
  fused.measured = true;
  return fused;
}

/// `axis` turned by `angle` about the unit `about`.
Eigen::Vector3d Turned(const Eigen::Vector3d& axis, const Eigen::Vector3d& about, double angle) {
  return Eigen::AngleAxisd(angle, about) * axis;
}

}  // namespace

FrictionEstimator::FrictionEstimator(HandInertia hand, FrictionEstimatorOptions options)
    : hand_(std::move(hand)), options_(std::move(options)) {
  Require(std::isfinite(hand_.mass_kg) && hand_.mass_kg >= 0.0, "the hand's mass must be >= 0");
  Require(Finite(hand_.p_SC) && Finite(hand_.g_W), "the hand's centre and gravity must be finite");
  Require(options_.offset_samples >= 1, "offset_samples must be at least 1");
  Require(options_.motion_fit_half_window >= 1, "motion_fit_half_window must be at least 1");
  Require(options_.force_smoothing_samples >= 1 && options_.force_smoothing_samples % 2 == 1,
          "force_smoothing_samples must be odd and positive");
  Require(options_.correlated_samples >= 1, "correlated_samples must be at least 1");
  Require(options_.sliding_speed > 0.0 && options_.max_sliding_acceleration > 0.0 &&
              options_.outlier_sigma > 0.0 && options_.force_noise_std > 0.0 &&
              options_.torque_noise_std > 0.0 && options_.prior_std > 0.0 &&
              options_.prior_std_revolute > 0.0,
          "speeds, accelerations, noises and spreads must be positive");
  Require((options_.force_range.array() > 0.0).all() && (options_.torque_range.array() > 0.0).all(),
          "the sensor's ranges must be positive");
}

void FrictionEstimator::BeginInteraction() { interactions_.emplace_back(); }

void FrictionEstimator::Add(const WristSample& sample) {
  ++num_samples_;
  const common::Wrench& w = sample.wrench;
  const bool finite = std::isfinite(sample.time) && sample.X_WS.R.allFinite() &&
                      Finite(sample.X_WS.p) && Finite(w.force_S) && Finite(w.torque_S);
  // A channel at the end of its range reads the range, not the load.
  const bool saturated =
      finite && ((w.force_S.cwiseAbs().array() >= 0.999 * options_.force_range.array()).any() ||
                 (w.torque_S.cwiseAbs().array() >= 0.999 * options_.torque_range.array()).any());
  if (!finite || saturated || sample.time < last_time_) {
    ++num_dropped_;
    return;
  }
  last_time_ = sample.time;
  if (interactions_.empty()) BeginInteraction();
  Interaction& interaction = interactions_.back();
  Point point;
  point.time = sample.time;
  point.X_WS = sample.X_WS;
  point.reading = w;
  interaction.points.push_back(point);
  const size_t half = static_cast<size_t>(options_.motion_fit_half_window);
  const size_t n = interaction.points.size();
  if (n < 2 * half + 1) return;
  // The points a centred window can never reach (the first `half`) stay unfitted.
  const size_t index = n - 1 - half;
  FitMotion(&interaction, index);
  interaction.fitted_count = index + 1;
  if (interaction.offset_known) {
    Compensate(&interaction, index);
    return;
  }
  const size_t offset_end = half + static_cast<size_t>(options_.offset_samples);
  if (interaction.fitted_count < offset_end) return;
  EstimateOffset(&interaction, 0, offset_end);
  for (size_t k = 0; k < interaction.fitted_count; ++k) Compensate(&interaction, k);
}

void FrictionEstimator::FitMotion(Interaction* interaction, size_t index) const {
  // p(t) = p0 + v dt + a dt^2 / 2 by least squares over the window around `index`.
  const int half = options_.motion_fit_half_window;
  std::vector<Point>& points = interaction->points;
  const double t0 = points[index].time;
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d right = Eigen::Matrix3d::Zero();  // Rows: the three basis functions.
  for (size_t k = index - half; k <= index + half; ++k) {
    const double dt = points[k].time - t0;
    const Eigen::Vector3d basis(1.0, dt, 0.5 * dt * dt);
    normal += basis * basis.transpose();
    right += basis * points[k].X_WS.p.transpose();
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(normal);
  if (!lu.isInvertible()) return;
  const Eigen::Matrix3d coefficients = lu.solve(right);
  Point& point = points[index];
  point.v_WS = coefficients.row(1).transpose();
  point.a_WS = coefficients.row(2).transpose();
  point.fitted = true;
}

common::Wrench FrictionEstimator::FreeHandReading(const Point& point) const {
  // The sensor carries the hand: it reads the hand's weight less the force that accelerates it.
  const Eigen::Vector3d inertial_S =
      point.X_WS.R.transpose() * (hand_.mass_kg * (hand_.g_W - point.a_WS));
  common::Wrench free;
  free.force_S = inertial_S;
  free.torque_S = hand_.p_SC.cross(inertial_S);
  return free;
}

bool FrictionEstimator::EstimateOffset(Interaction* interaction, size_t begin, size_t end) const {
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
  int count = 0;
  for (size_t k = begin; k < end && k < interaction->points.size(); ++k) {
    const Point& point = interaction->points[k];
    if (!point.fitted) continue;
    const common::Wrench free = FreeHandReading(point);
    force += point.reading.force_S - free.force_S;
    torque += point.reading.torque_S - free.torque_S;
    ++count;
  }
  if (count == 0) return false;
  interaction->force_offset_S = force / count;
  interaction->torque_offset_S = torque / count;
  interaction->offset_known = true;
  return true;
}

void FrictionEstimator::Compensate(Interaction* interaction, size_t index) const {
  // What the hand exerts on the object is what the sensor carries beyond the free hand.
  auto take_out_free_hand = [&](Point* point) {
    const common::Wrench free = FreeHandReading(*point);
    point->force_W =
        point->X_WS.R * (free.force_S - (point->reading.force_S - interaction->force_offset_S));
    point->torque_W =
        point->X_WS.R * (free.torque_S - (point->reading.torque_S - interaction->torque_offset_S));
    point->compensated = true;
  };
  Point& point = interaction->points[index];
  if (!point.fitted) return;
  take_out_free_hand(&point);
  if (interaction->first_contact != static_cast<size_t>(-1)) return;
  interaction->above_contact_force =
      point.force_W.norm() > options_.contact_force ? interaction->above_contact_force + 1 : 0;
  if (interaction->above_contact_force < options_.contact_samples) return;
  const size_t contact_samples = static_cast<size_t>(options_.contact_samples);
  interaction->first_contact = index + 1 - contact_samples;
  // Every free sample before the touch tells the offset, not only the first ones; the last
  // contact_samples before it may already feel the object.
  const size_t free_end = interaction->first_contact > contact_samples
                              ? interaction->first_contact - contact_samples
                              : 0;
  const size_t provisional_end =
      static_cast<size_t>(options_.motion_fit_half_window + options_.offset_samples);
  if (free_end <= provisional_end || !EstimateOffset(interaction, 0, free_end)) return;
  for (size_t k = 0; k < interaction->fitted_count; ++k)
    if (interaction->points[k].compensated) take_out_free_hand(&interaction->points[k]);
}

FrictionEstimator::Part FrictionEstimator::EstimateInteraction(
    const Interaction& interaction, const common::JointModel& joint) const {
  Part part;
  const bool revolute = joint.type == common::JointType::kRevolute;
  const Eigen::Vector3d u = joint.axis_W.normalized();
  // The wrench on the object, the hand's weight and inertia taken out, projected on the joint.
  std::vector<JointSample> samples;
  samples.reserve(interaction.points.size());
  for (size_t k = interaction.first_contact; k < interaction.points.size(); ++k) {
    const Point& point = interaction.points[k];
    if (!point.compensated) continue;
    const Eigen::Vector3d& force = point.force_W;
    JointSample s;
    s.time = point.time;
    if (revolute) {
      const Eigen::Vector3d r = point.X_WS.p - joint.point_W;
      const Eigen::Vector3d r_perp = r - r.dot(u) * u;
      s.lever = std::max(r_perp.norm(), 1e-3);
      s.tau = u.dot(point.torque_W + r.cross(force));
      s.speed = u.dot(r_perp.cross(point.v_WS)) / (s.lever * s.lever);
      s.accel = u.dot(r_perp.cross(point.a_WS)) / (s.lever * s.lever);
    } else {
      s.tau = u.dot(force);
      s.speed = u.dot(point.v_WS);
      s.accel = u.dot(point.a_WS);
    }
    samples.push_back(s);
  }
  part.samples = static_cast<int>(samples.size());
  const int min_samples = 3 * options_.correlated_samples;
  if (part.samples < min_samples) {
    part.note = "too few wrist samples";
    return part;
  }
  // The direction the hand moved the joint in, and the working force in that direction.
  double travel = 0.0;
  for (size_t k = 1; k < samples.size(); ++k)
    travel += samples[k].speed * (samples[k].time - samples[k - 1].time);
  const double direction = travel >= 0.0 ? 1.0 : -1.0;
  // A moving mean takes out the arm's vibration. No median before it: a grasp's contact can ring
  // with a period of a few control ticks, its load in one sample of three (a slow pull: 0.5,
  // 0.5, 2.3 N), and a median of three would keep the low samples and read a load of 1 N as
  // 0.5 N; a linear filter keeps the mean, and the fit's robust weights take care of spikes.
  const int smoothing = options_.force_smoothing_samples;
  std::vector<double> tau(samples.size());
  for (size_t k = 0; k < samples.size(); ++k) {
    const size_t lo = k >= static_cast<size_t>(smoothing / 2) ? k - smoothing / 2 : 0;
    const size_t hi = std::min(samples.size() - 1, k + smoothing / 2);
    double sum = 0.0;
    for (size_t j = lo; j <= hi; ++j) sum += samples[j].tau;
    tau[k] = direction * sum / static_cast<double>(hi - lo + 1);
  }
  double lever_typical = 1.0;
  if (revolute) {
    std::vector<double> levers;
    for (const JointSample& s : samples) levers.push_back(s.lever);
    lever_typical = Median(levers);
  }
  // The noise of one smoothed working force.
  const double noise =
      (revolute ? std::hypot(options_.force_noise_std * lever_typical, options_.torque_noise_std)
                : options_.force_noise_std) /
      std::sqrt(static_cast<double>(smoothing));

  // Kinetic friction (and damping, and the inertia moved) over the sliding samples.
  std::vector<size_t> sliding;
  for (size_t k = 0; k < samples.size(); ++k) {
    const double speed = direction * samples[k].speed * samples[k].lever;
    if (speed > options_.sliding_speed &&
        std::abs(samples[k].accel) * samples[k].lever <= options_.max_sliding_acceleration)
      sliding.push_back(k);
  }
  if (static_cast<int>(sliding.size()) < min_samples) {
    part.note = "the joint did not slide";
  } else {
    std::vector<double> speeds;
    for (size_t k : sliding) speeds.push_back(direction * samples[k].speed);
    double mean_speed = 0.0, speed_var = 0.0;
    for (double v : speeds) mean_speed += v / speeds.size();
    for (double v : speeds) speed_var += (v - mean_speed) * (v - mean_speed) / speeds.size();
    // Damping is told from kinetic friction only by speeds that differ.
    const bool with_damping = std::sqrt(speed_var) > 0.25 * mean_speed;
    const int columns = with_damping ? 3 : 2;
    Eigen::MatrixXd A(sliding.size(), columns);
    Eigen::VectorXd b(sliding.size());
    for (size_t i = 0; i < sliding.size(); ++i) {
      const JointSample& s = samples[sliding[i]];
      A(i, 0) = 1.0;
      A(i, 1) = direction * s.accel;
      if (with_damping) A(i, 2) = direction * s.speed;
      b(i) = tau[sliding[i]];
    }
    Eigen::VectorXd weights = Eigen::VectorXd::Ones(sliding.size());
    Eigen::VectorXd x = Eigen::VectorXd::Zero(columns);
    double sigma = noise;
    for (int iteration = 0; iteration < 6; ++iteration) {
      const Eigen::MatrixXd AtW = A.transpose() * weights.asDiagonal();
      x = (AtW * A).ldlt().solve(AtW * b);
      const Eigen::VectorXd residual = b - A * x;
      std::vector<double> magnitudes;
      for (int i = 0; i < residual.size(); ++i) magnitudes.push_back(std::abs(residual(i)));
      sigma = std::max(1.4826 * Median(magnitudes), noise);
      for (int i = 0; i < residual.size(); ++i)
        weights(i) = std::abs(residual(i)) <= options_.outlier_sigma * sigma ? 1.0 : 0.0;
    }
    const double used = weights.sum();
    if (used < min_samples) {
      part.note = "the sliding samples disagree";
    } else {
      const Eigen::MatrixXd covariance = sigma * sigma * options_.correlated_samples *
                                         (A.transpose() * weights.asDiagonal() * A).inverse();
      part.kinetic = {x(0), std::sqrt(covariance(0, 0)), true};
      part.inertia = x(1);
      if (with_damping) part.damping = {x(2), std::sqrt(covariance(2, 2)), true};
    }
  }

  // Stiction: a part at rest that the hand loads breaks away when the working force reaches
  // it. Break-aways are looked for after each rest of the hand (rest_samples in a row slower than
  // creep_speed) under its pull, up to where the hand slides (sliding_speed): the largest smoothed
  // working force there, if it rises above the kinetic level.
  const double level = (part.kinetic.measured ? part.kinetic.mean : 0.0) + 3.0 * noise;
  const double inertia = part.kinetic.measured ? std::max(part.inertia, 0.0) : 0.0;
  std::vector<double> peaks, steps;
  size_t k = 0;
  while (k < samples.size()) {
    // The next rest.
    size_t rest_begin = k;
    while (rest_begin < samples.size() &&
           std::abs(samples[rest_begin].speed * samples[rest_begin].lever) >= options_.creep_speed)
      ++rest_begin;
    size_t rest_end = rest_begin;
    while (rest_end < samples.size() &&
           std::abs(samples[rest_end].speed * samples[rest_end].lever) < options_.creep_speed)
      ++rest_end;
    if (rest_begin >= samples.size()) break;
    k = rest_end;
    if (static_cast<int>(rest_end - rest_begin) < options_.rest_samples) continue;
    // Only a part held against the hand's pull rests on its stiction alone: one the hand presses
    // (against its stop, say) shares the load with what holds it.
    std::vector<double> resting(tau.begin() + (rest_begin + rest_end) / 2, tau.begin() + rest_end);
    if (!(Median(resting) > 0.0)) continue;
    // The hand held by a part at rest hardly moves, however its command runs on: the window
    // ends where the hand slides at full speed, not where it rests again.
    size_t end = rest_end;
    while (end < samples.size() &&
           direction * samples[end].speed * samples[end].lever <= options_.sliding_speed)
      ++end;
    k = std::max(k, end);
    // The load less what accelerates the part: a part at rest does not accelerate, and one that
    // has broken away is loaded by its kinetic friction only.
    auto held = [&](size_t j) { return tau[j] - inertia * direction * samples[j].accel; };
    size_t peak = rest_begin;
    for (size_t j = rest_begin; j < end; ++j)
      if (held(j) > held(peak)) peak = j;
    if (!(held(peak) > level)) continue;
    peaks.push_back(held(peak));
    // The peak may fall between two samples: half the last rise is the sampling's share.
    steps.push_back(peak > 0 ? 0.5 * std::abs(held(peak) - held(peak - 1)) : 0.0);
  }
  if (peaks.empty()) {
    if (part.note.empty()) part.note = "no break-away from rest seen";
  } else {
    double mean = 0.0, spread = 0.0, step = 0.0;
    for (size_t i = 0; i < peaks.size(); ++i) {
      mean += peaks[i] / peaks.size();
      step = std::max(step, steps[i]);
    }
    for (double p : peaks) spread += (p - mean) * (p - mean) / peaks.size();
    // The largest of noisy samples lies some two standard deviations of the noise above the
    // load it measures: that bias counts as spread.
    part.stiction = {mean, std::sqrt(4.0 * noise * noise + step * step + spread), true};
  }
  return part;
}

FrictionEstimate FrictionEstimator::Estimate(const common::JointModel& joint, double axis_std,
                                             const Eigen::Vector3d& point_std) const {
  FrictionEstimate estimate;
  const bool revolute = joint.type == common::JointType::kRevolute;
  const double prior = revolute ? options_.prior_std_revolute : options_.prior_std;
  estimate.stiction.std = estimate.kinetic.std = estimate.damping.std = prior;
  if (joint.type != common::JointType::kPrismatic && !revolute) {
    estimate.note = "not a prismatic or revolute joint";
    return estimate;
  }
  if (!joint.axis_W.allFinite() || joint.axis_W.norm() < 1e-9 || !joint.point_W.allFinite()) {
    estimate.note = "the joint's axis is not defined";
    return estimate;
  }
  // The joints the axis and point uncertainty allow: one standard deviation's step about each of
  // two normals of the axis (and along each axis for the point). One-sided: the estimate is
  // smooth in them, and each step costs a whole estimate.
  const Eigen::Vector3d u = joint.axis_W.normalized();
  const Eigen::Vector3d n1 = u.unitOrthogonal(), n2 = u.cross(n1);
  std::vector<common::JointModel> perturbed;
  if (axis_std > 0.0)
    for (const Eigen::Vector3d& n : {n1, n2}) {
      common::JointModel turned = joint;
      turned.axis_W = Turned(u, n, axis_std);
      perturbed.push_back(turned);
    }
  if (revolute)
    for (int i = 0; i < 3; ++i)
      if (point_std(i) > 0.0) {
        common::JointModel shifted = joint;
        shifted.point_W(i) += point_std(i);
        perturbed.push_back(shifted);
      }

  std::vector<FrictionGaussian> stictions, kinetics, dampings;
  double inertia_weighted = 0.0, inertia_weight = 0.0;
  std::vector<std::string> notes;
  for (const Interaction& interaction : interactions_) {
    Part part = EstimateInteraction(interaction, joint);
    estimate.samples += part.samples;
    // The geometry's share of the spread: the change that each step makes.
    const Part nominal = part;
    for (const common::JointModel& other : perturbed) {
      const Part p = EstimateInteraction(interaction, other);
      auto widen = [](FrictionGaussian* g, const FrictionGaussian& at,
                      const FrictionGaussian& step) {
        if (g->measured && step.measured) g->std = std::hypot(g->std, step.mean - at.mean);
      };
      widen(&part.stiction, nominal.stiction, p.stiction);
      widen(&part.kinetic, nominal.kinetic, p.kinetic);
      widen(&part.damping, nominal.damping, p.damping);
    }
    if (part.kinetic.measured || part.stiction.measured) ++estimate.interactions;
    stictions.push_back(part.stiction);
    kinetics.push_back(part.kinetic);
    dampings.push_back(part.damping);
    if (part.kinetic.measured) {
      const double w = 1.0 / (part.kinetic.std * part.kinetic.std);
      inertia_weighted += w * part.inertia;
      inertia_weight += w;
    }
    if (!part.note.empty() && std::find(notes.begin(), notes.end(), part.note) == notes.end())
      notes.push_back(part.note);
  }
  estimate.stiction = Fuse(stictions, prior);
  estimate.kinetic = Fuse(kinetics, prior);
  estimate.damping = Fuse(dampings, prior);
  estimate.inertia = inertia_weight > 0.0 ? inertia_weighted / inertia_weight : 0.0;
  if (interactions_.empty()) notes.push_back("no wrist samples");
  for (const std::string& note : notes) estimate.note += (estimate.note.empty() ? "" : "; ") + note;
  if (estimate.stiction.measured && estimate.kinetic.measured) estimate.note.clear();
  return estimate;
}

}  // namespace ipsim::estimator
