#include "estimator/joint_filters.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "estimator/lie.h"

namespace ipsim::estimator {

namespace {

constexpr double kLog2Pi = 1.8378770664093453;

double Square(double x) { return x * x; }

// log N(e; 0, S) for a symmetric positive definite S.
double LogGaussian(const Eigen::VectorXd& e, const Eigen::MatrixXd& S) {
  const Eigen::LLT<Eigen::MatrixXd> llt(S);
  const Eigen::VectorXd w = llt.matrixL().solve(e);
  double log_det = 0.0;
  for (int i = 0; i < S.rows(); ++i) log_det += 2.0 * std::log(llt.matrixL()(i, i));
  return -0.5 * (w.squaredNorm() + log_det + S.rows() * kLog2Pi);
}

Eigen::Matrix3d ToMatrix(const JointMeasurement& m) {
  return m.R_AB ? m.R_AB->normalized().toRotationMatrix() : Eigen::Matrix3d::Identity();
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// PoseRandomWalkFilter

PoseRandomWalkFilter::PoseRandomWalkFilter(double speed_sigma, double angular_speed_sigma)
    : speed_sigma_(speed_sigma), angular_speed_sigma_(angular_speed_sigma) {}

double PoseRandomWalkFilter::LogPredictive(const JointMeasurement& m, bool use_rotation) const {
  const double dt = std::max(0.0, m.time - time_);
  const double sp = var_p_ + speed_sigma_ * speed_sigma_ * dt + m.position_sigma * m.position_sigma;
  double log_p = -0.5 * ((m.p_AB - p_).squaredNorm() / sp + 3.0 * (std::log(sp) + kLog2Pi));
  if (use_rotation && m.R_AB) {
    const double sr = var_r_ + angular_speed_sigma_ * angular_speed_sigma_ * dt +
                      m.rotation_sigma * m.rotation_sigma;
    const Eigen::Vector3d e = LogSO3(R_.transpose() * ToMatrix(m));
    log_p += -0.5 * (e.squaredNorm() / sr + 3.0 * (std::log(sr) + kLog2Pi));
  }
  return log_p;
}

void PoseRandomWalkFilter::Update(const JointMeasurement& m, bool use_rotation) {
  const double vp = m.position_sigma * m.position_sigma;
  const double vr = m.rotation_sigma * m.rotation_sigma;
  if (!initialized_) {
    initialized_ = true;
    time_ = m.time;
    p_ = m.p_AB;
    var_p_ = vp;
    R_ = ToMatrix(m);
    var_r_ = use_rotation && m.R_AB ? vr : 1.0;
    return;
  }
  const double dt = std::max(0.0, m.time - time_);
  time_ = std::max(time_, m.time);
  const double prior_p = var_p_ + speed_sigma_ * speed_sigma_ * dt;
  const double kp = prior_p / (prior_p + vp);
  p_ += kp * (m.p_AB - p_);
  var_p_ = (1.0 - kp) * prior_p;
  if (use_rotation && m.R_AB) {
    const double prior_r = var_r_ + angular_speed_sigma_ * angular_speed_sigma_ * dt;
    const double kr = prior_r / (prior_r + vr);
    R_ = R_ * ExpSO3(kr * LogSO3(R_.transpose() * ToMatrix(m)));
    var_r_ = (1.0 - kr) * prior_r;
  }
}

Eigen::Isometry3d PoseRandomWalkFilter::pose() const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R_;
  X.translation() = p_;
  return X;
}

// ---------------------------------------------------------------------------------------------
// ArticulationFit

ArticulationFit::ArticulationFit(ArticulationKind kind, ArticulationFitOptions options)
    : kind_(kind), options_(options) {}

int ArticulationFit::parameter_dimension() const {
  return (kind_ == ArticulationKind::kPrismatic ? 5 : 7) + (use_rotation_ ? 3 : 0);
}

double ArticulationFit::q_prior_sigma() const {
  return kind_ == ArticulationKind::kPrismatic ? options_.prismatic_q_prior_sigma
                                               : options_.revolute_q_prior_sigma;
}

double ArticulationFit::QProcessSigma() const {
  if (kind_ == ArticulationKind::kPrismatic) return options_.speed_sigma;
  const double r = params_.u.norm();
  // The same speed along the arc as along a prismatic axis, so neither joint is favoured by its
  // process noise; capped for small radii where the angle would otherwise be unconstrained.
  return r * options_.angular_speed_sigma > options_.speed_sigma ? options_.speed_sigma / r
                                                                 : options_.angular_speed_sigma;
}

Eigen::Vector3d ArticulationFit::centre() const {
  if (kind_ == ArticulationKind::kPrismatic) return params_.p0;
  return params_.p0 + TangentBasisS2(params_.a) * params_.u;
}

Eigen::MatrixXd ArticulationFit::CentreJacobian() const {
  const int k = parameter_dimension();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3, k);
  const int origin_col = kind_ == ArticulationKind::kPrismatic ? 2 : 4;
  J.block<3, 3>(0, origin_col).setIdentity();
  if (kind_ == ArticulationKind::kRevolute) {
    J.block<3, 2>(0, 2) = TangentBasisS2(params_.a);
    constexpr double h = 1e-6;
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d d = Eigen::Vector2d::Zero();
      d(j) = h;
      const Eigen::Vector3d plus = TangentBasisS2(RetractS2(params_.a, d)) * params_.u;
      const Eigen::Vector3d minus = TangentBasisS2(RetractS2(params_.a, -d)) * params_.u;
      J.col(j) = (plus - minus) / (2.0 * h);
    }
  }
  return J;
}

ArticulationFit::Prediction ArticulationFit::Predict(const Params& params, double q,
                                                     bool with_jacobians) const {
  Prediction out;
  const int k = parameter_dimension();
  if (kind_ == ArticulationKind::kPrismatic) {
    out.p = params.p0 + params.a * q;
    out.R = params.R0;
    if (!with_jacobians) return out;
    out.Jp = Matrix3K::Zero(3, k);
    out.JR = Matrix3K::Zero(3, k);
    out.Jp.block<3, 2>(0, 0) = q * TangentBasisS2(params.a);
    out.Jp.block<3, 3>(0, 2).setIdentity();
    if (use_rotation_) out.JR.block<3, 3>(0, 5).setIdentity();
    out.jq_p = params.a;
    out.jq_R.setZero();
    return out;
  }
  const Eigen::Matrix<double, 3, 2> B = TangentBasisS2(params.a);
  const Eigen::Matrix3d E = ExpSO3(params.a * q);
  const Eigen::Vector3d c = params.p0 + B * params.u;
  out.p = c + E * (params.p0 - c);
  out.R = E * params.R0;
  if (!with_jacobians) return out;
  out.Jp = Matrix3K::Zero(3, k);
  out.JR = Matrix3K::Zero(3, k);
  // The axis columns by central differences: they involve the derivative of both Exp and the
  // tangent basis, and cost only four evaluations.
  constexpr double h = 1e-6;
  for (int j = 0; j < 2; ++j) {
    VectorK d = VectorK::Zero(k);
    d(j) = h;
    const Prediction plus = Predict(Retract(params, d), q, false);
    const Prediction minus = Predict(Retract(params, -d), q, false);
    out.Jp.col(j) = (plus.p - minus.p) / (2.0 * h);
    out.JR.col(j) =
        (LogSO3(out.R.transpose() * plus.R) - LogSO3(out.R.transpose() * minus.R)) / (2.0 * h);
  }
  out.Jp.block<3, 2>(0, 2) = (Eigen::Matrix3d::Identity() - E) * B;
  out.Jp.block<3, 3>(0, 4).setIdentity();
  if (use_rotation_) out.JR.block<3, 3>(0, 7).setIdentity();
  out.jq_p = params.a.cross(out.p - c);
  out.jq_R = params.R0.transpose() * params.a;
  return out;
}

ArticulationFit::Params ArticulationFit::Retract(const Params& params, const VectorK& delta) const {
  Params out = params;
  out.a = RetractS2(params.a, delta.head<2>());
  int i = 2;
  if (kind_ == ArticulationKind::kRevolute) {
    out.u += delta.segment<2>(2);
    i = 4;
  }
  out.p0 += delta.segment<3>(i);
  if (use_rotation_) out.R0 = params.R0 * ExpSO3(delta.segment<3>(i + 3));
  return out;
}

double ArticulationFit::Cost(const Params& params, const std::vector<double>& q) const {
  const double inv_q_prior = 1.0 / (q_prior_sigma() * q_prior_sigma());
  double cost = 0.0;
  for (size_t i = 0; i < keyframes_.size(); ++i) {
    const Keyframe& kf = keyframes_[i];
    const Prediction pred = Predict(params, q[i], false);
    cost += kf.info_p * (kf.p - pred.p).squaredNorm();
    if (use_rotation_ && kf.has_rotation)
      cost += kf.info_r * LogSO3(pred.R.transpose() * kf.R).squaredNorm();
    if (i > 0) cost += q[i] * q[i] * inv_q_prior;
  }
  return 0.5 * cost + OffsetPriorCost(params);
}

double ArticulationFit::SolveQ(const Params& params, const Keyframe& kf, double q) const {
  // A few Gauss-Newton steps on q alone, with θ fixed.
  for (int it = 0; it < 4; ++it) {
    const Prediction pred = Predict(params, q, true);
    double h = kf.info_p * pred.jq_p.squaredNorm();
    double g = -kf.info_p * pred.jq_p.dot(kf.p - pred.p);
    if (use_rotation_ && kf.has_rotation) {
      h += kf.info_r * pred.jq_R.squaredNorm();
      g -= kf.info_r * pred.jq_R.dot(LogSO3(pred.R.transpose() * kf.R));
    }
    if (!(h > 1e-12)) break;
    q -= g / h;
  }
  return std::isfinite(q) ? q : 0.0;
}

ArticulationFit::VectorK ArticulationFit::NormalEquations(const Params& params,
                                                          const std::vector<double>& q, MatrixK* H,
                                                          std::vector<double>* dq, double* hqq_last,
                                                          RowVectorK* hqt_last) const {
  const int k = parameter_dimension();
  const int origin_col = kind_ == ArticulationKind::kPrismatic ? 2 : 4;
  *H = MatrixK::Zero(k, k);
  VectorK g = VectorK::Zero(k);
  // The weak priors, acting at the current estimate.
  const auto add_prior = [&](int start, int n, double sigma) {
    for (int j = start; j < start + n; ++j) (*H)(j, j) += 1.0 / (sigma * sigma);
  };
  add_prior(0, 2, options_.axis_prior_sigma);
  if (kind_ == ArticulationKind::kRevolute) {
    // Until the track bends visibly (or rotates), the centre offset is held where it is (the
    // initial radius, a circle tangent to the motion): fitted to the noise of a short arc it
    // would bend the circle to the noise, whose predictions are worse than a line's. Once it is
    // fitted, its prior is a proper one, centred on p0.
    add_prior(2, 2, OffsetIsFitted() ? options_.offset_prior_sigma : 1e-6);
  }
  add_prior(origin_col, 3, options_.origin_prior_sigma);
  if (use_rotation_) add_prior(origin_col + 3, 3, options_.rotation_prior_sigma);
  if (OffsetIsFitted()) g.segment<2>(2) -= params.u / Square(options_.offset_prior_sigma);
  const double inv_q_prior = 1.0 / (q_prior_sigma() * q_prior_sigma());

  const size_t n = keyframes_.size();
  std::vector<double> hqq(n, 0.0), gq(n, 0.0);
  std::vector<RowVectorK> hqt(n);
  for (size_t i = 0; i < n; ++i) {
    const Keyframe& kf = keyframes_[i];
    const Prediction pred = Predict(params, q[i], true);
    // Residual r = y - ŷ, so the Jacobians of r are minus those of the prediction; the signs
    // cancel in J^T J and in J^T r they are handled by solving H δ = J_ŷ^T r.
    const Eigen::Vector3d rp = kf.p - pred.p;
    MatrixK JtJ = kf.info_p * pred.Jp.transpose() * pred.Jp;
    VectorK Jtr = kf.info_p * pred.Jp.transpose() * rp;
    RowVectorK jqJ = kf.info_p * pred.jq_p.transpose() * pred.Jp;
    double jqjq = kf.info_p * pred.jq_p.squaredNorm();
    double jqr = kf.info_p * pred.jq_p.dot(rp);
    if (use_rotation_ && kf.has_rotation) {
      const Eigen::Vector3d rr = LogSO3(pred.R.transpose() * kf.R);
      JtJ += kf.info_r * pred.JR.transpose() * pred.JR;
      Jtr += kf.info_r * pred.JR.transpose() * rr;
      jqJ += kf.info_r * pred.jq_R.transpose() * pred.JR;
      jqjq += kf.info_r * pred.jq_R.squaredNorm();
      jqr += kf.info_r * pred.jq_R.dot(rr);
    }
    *H += JtJ;
    g += Jtr;
    if (i == 0) continue;  // q = 0 there by definition.
    hqq[i] = jqjq + inv_q_prior;
    gq[i] = jqr - q[i] * inv_q_prior;
    hqt[i] = jqJ;
    // Schur complement: eliminate this keyframe's q.
    *H -= jqJ.transpose() * jqJ / hqq[i];
    g -= jqJ.transpose() * (gq[i] / hqq[i]);
  }
  const VectorK delta = H->ldlt().solve(g);
  dq->assign(n, 0.0);
  for (size_t i = 1; i < n; ++i) (*dq)[i] = (gq[i] - hqt[i].dot(delta)) / hqq[i];
  if (n > 1) {
    *hqq_last = hqq[n - 1];
    *hqt_last = hqt[n - 1];
  } else {
    *hqq_last = 0.0;
    *hqt_last = RowVectorK::Zero(k);
  }
  return delta;
}

double ArticulationFit::Optimize(Params* params, std::vector<double>* q, int iterations) const {
  double cost = Cost(*params, *q);
  for (int it = 0; it < iterations; ++it) {
    MatrixK H;
    std::vector<double> dq;
    double hqq;
    RowVectorK hqt;
    const VectorK delta = NormalEquations(*params, *q, &H, &dq, &hqq, &hqt);
    if (!delta.allFinite()) break;
    // Backtrack along the Gauss-Newton step until the cost does not increase.
    const double before = cost;
    bool accepted = false;
    double scale = 1.0;
    for (int halving = 0; halving < 5 && !accepted; ++halving, scale *= 0.5) {
      const Params trial = Retract(*params, (scale * delta).eval());
      std::vector<double> trial_q = *q;
      for (size_t i = 0; i < trial_q.size(); ++i) trial_q[i] += scale * dq[i];
      const double trial_cost = Cost(trial, trial_q);
      if (trial_cost <= cost) {
        *params = trial;
        *q = trial_q;
        cost = trial_cost;
        accepted = true;
      }
    }
    if (!accepted || before - cost < 1e-10 * (1.0 + cost)) break;
  }
  return cost;
}

Eigen::Matrix3d ArticulationFit::PositionScatter(Eigen::Vector3d* mean) const {
  double w_sum = 0.0;
  *mean = Eigen::Vector3d::Zero();
  for (const Keyframe& kf : keyframes_) {
    w_sum += kf.info_p;
    *mean += kf.info_p * kf.p;
  }
  *mean /= w_sum;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Keyframe& kf : keyframes_)
    scatter += kf.info_p * (kf.p - *mean) * (kf.p - *mean).transpose();
  return scatter / w_sum;
}

bool ArticulationFit::Initialize(Params* params, std::vector<double>* q) const {
  const size_t n = keyframes_.size();
  if (n < 2) return false;
  const Keyframe& first = keyframes_.front();
  const Keyframe& last = keyframes_.back();
  Eigen::Vector3d mean;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(PositionScatter(&mean));
  const Eigen::Vector3d smallest = eig.eigenvectors().col(0);
  const Eigen::Vector3d middle = eig.eigenvectors().col(1);
  const Eigen::Vector3d principal = eig.eigenvectors().col(2);
  // Motion below the noise identifies nothing; keep the warm start.
  if (!MotionIdentifies()) return false;

  Params out = *params;
  out.p0 = first.p;
  out.R0 = first.R;
  std::vector<double> qs(n, 0.0);
  if (kind_ == ArticulationKind::kPrismatic) {
    out.a = principal;
    if (out.a.dot(last.p - first.p) < 0) out.a = -out.a;
    for (size_t i = 0; i < n; ++i) qs[i] = out.a.dot(keyframes_[i].p - first.p);
  } else {
    bool have_axis = false;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    if (use_rotation_ && first.has_rotation) {
      // The rotation of the most-rotated keyframe gives the axis directly.
      Eigen::Vector3d best = Eigen::Vector3d::Zero();
      for (const Keyframe& kf : keyframes_)
        if (kf.has_rotation) {
          const Eigen::Vector3d w = LogSO3(kf.R * first.R.transpose());
          if (w.norm() > best.norm()) best = w;
        }
      if (best.norm() > 3.0 / std::sqrt(first.info_r)) {
        out.a = best.normalized();
        have_axis = true;
        // The centre from p_i - p0 = (I - E_i) B u, linear in u.
        const Eigen::Matrix<double, 3, 2> B = TangentBasisS2(out.a);
        Eigen::Matrix2d AtA = 1e-9 * Eigen::Matrix2d::Identity();
        Eigen::Vector2d Atb = Eigen::Vector2d::Zero();
        for (const Keyframe& kf : keyframes_) {
          const double qi = kf.has_rotation ? out.a.dot(LogSO3(kf.R * first.R.transpose())) : 0.0;
          const Eigen::Matrix<double, 3, 2> A =
              (Eigen::Matrix3d::Identity() - ExpSO3(out.a * qi)) * B;
          AtA += kf.info_p * A.transpose() * A;
          Atb += kf.info_p * A.transpose() * (kf.p - first.p);
        }
        c = first.p + B * AtA.ldlt().solve(Atb);
      }
    }
    if (!have_axis) {
      // Circle through the plane of the track: Kåsa's algebraic fit x² + y² = 2 cx x + 2 cy y + d
      // in the plane's coordinates, well-posed once the track bends out of a line.
      const Eigen::Vector3d ex = principal, ey = middle;
      Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
      Eigen::Vector3d Atb = Eigen::Vector3d::Zero();
      for (const Keyframe& kf : keyframes_) {
        const Eigen::Vector3d d = kf.p - mean;
        const Eigen::Vector3d row(2.0 * d.dot(ex), 2.0 * d.dot(ey), 1.0);
        const double rhs = d.dot(ex) * d.dot(ex) + d.dot(ey) * d.dot(ey);
        AtA += kf.info_p * row * row.transpose();
        Atb += kf.info_p * row * rhs;
      }
      const Eigen::Vector3d sol = AtA.ldlt().solve(Atb);
      const Eigen::Vector3d centre = mean + sol(0) * ex + sol(1) * ey;
      if (sol.allFinite() && curvature_seen_ &&
          (centre - first.p).norm() < 100.0 * std::sqrt(eig.eigenvalues()(2))) {
        out.a = smallest;
        c = centre;
      } else {
        // No curvature seen: a circle of the initial radius tangent to the line of motion.
        out.a = smallest;
        c = first.p + options_.initial_radius * smallest.cross(principal);
      }
    }
    c -= out.a * out.a.dot(c - first.p);  // the axis point closest to p0
    out.u = TangentBasisS2(out.a).transpose() * (c - first.p);
    const auto angle_of = [&](const Eigen::Vector3d& p) {
      const Eigen::Vector3d r0 = first.p - c, r = p - c;
      return std::atan2(out.a.dot(r0.cross(r)), r0.dot(r));
    };
    if (angle_of(last.p) < 0 && !have_axis) {
      out.a = -out.a;
      out.u = TangentBasisS2(out.a).transpose() * (c - first.p);
    }
    for (size_t i = 0; i < n; ++i) {
      const Keyframe& kf = keyframes_[i];
      qs[i] = use_rotation_ && kf.has_rotation && have_axis
                  ? out.a.dot(LogSO3(kf.R * first.R.transpose()))
                  : angle_of(kf.p);
    }
    qs[0] = 0.0;
  }
  if (!out.a.allFinite() || !out.u.allFinite()) return false;
  *params = out;
  *q = qs;
  return true;
}

void ArticulationFit::AddToWindow(const JointMeasurement& m) {
  Keyframe kf;
  kf.p = m.p_AB;
  kf.has_rotation = use_rotation_ && m.R_AB.has_value();
  kf.R = kf.has_rotation ? ToMatrix(m) : Eigen::Matrix3d::Identity();
  kf.info_p = 1.0 / (m.position_sigma * m.position_sigma);
  kf.info_r = kf.has_rotation ? 1.0 / (m.rotation_sigma * m.rotation_sigma) : 0.0;
  kf.time = m.time;

  const auto merge = [](Keyframe& into, const Keyframe& from) {
    const double wp = into.info_p + from.info_p;
    into.p = (into.info_p * into.p + from.info_p * from.p) / wp;
    into.q = (into.info_p * into.q + from.info_p * from.q) / wp;
    into.info_p = wp;
    if (from.has_rotation) {
      if (into.has_rotation) {
        const double f = from.info_r / (into.info_r + from.info_r);
        into.R = into.R * ExpSO3(f * LogSO3(into.R.transpose() * from.R));
      } else {
        into.R = from.R;
        into.has_rotation = true;
      }
      into.info_r += from.info_r;
    }
    into.time = std::max(into.time, from.time);
  };

  if (keyframes_.empty()) {
    keyframes_.push_back(kf);
    return;
  }
  // The latest measurement is always a keyframe of its own, so that the configuration the
  // next prediction starts from does not lag; the previous latest is merged into its
  // predecessor if it lies within keyframe_spacing standard deviations of it.
  kf.q = SolveQ(params_, kf, keyframes_.back().q);
  if (keyframes_.size() >= 2) {
    const Keyframe& latest = keyframes_.back();
    const Keyframe& before = keyframes_[keyframes_.size() - 2];
    const double spacing = options_.keyframe_spacing;
    const bool near_p = (latest.p - before.p).norm() < spacing * m.position_sigma;
    const bool near_r = !latest.has_rotation || !before.has_rotation ||
                        LogSO3(before.R.transpose() * latest.R).norm() < spacing * m.rotation_sigma;
    if (near_p && near_r) {
      const Keyframe moved = latest;
      keyframes_.pop_back();
      merge(keyframes_.back(), moved);
    }
  }
  keyframes_.push_back(kf);
  if (static_cast<int>(keyframes_.size()) > options_.max_keyframes) {
    // Merge neighbours pairwise, keeping the first (q = 0 there) and the latest on their own.
    std::vector<Keyframe> thinned = {keyframes_.front()};
    size_t i = 1;
    for (; i + 2 < keyframes_.size(); i += 2) {
      Keyframe merged = keyframes_[i];
      merge(merged, keyframes_[i + 1]);
      thinned.push_back(merged);
    }
    for (; i < keyframes_.size(); ++i) thinned.push_back(keyframes_[i]);
    keyframes_ = std::move(thinned);
  }
}

void ArticulationFit::Update(const JointMeasurement& m, bool use_rotation) {
  const bool first = keyframes_.empty();
  if (first) {
    use_rotation_ = use_rotation;
    position_sigma_ = m.position_sigma;
    rotation_sigma_ = m.rotation_sigma;
    params_.p0 = m.p_AB;
    params_.R0 = use_rotation && m.R_AB ? ToMatrix(m) : Eigen::Matrix3d::Identity();
    first_p_ = params_.p0;
    first_R_ = params_.R0;
    params_.a = Eigen::Vector3d::UnitZ();
    params_.u = kind_ == ArticulationKind::kRevolute ? Eigen::Vector2d(options_.initial_radius, 0.0)
                                                     : Eigen::Vector2d::Zero();
  }
  AddToWindow(m);
  ++updates_;
  max_displacement_ = std::max(max_displacement_, (m.p_AB - first_p_).norm());
  if (use_rotation_ && m.R_AB)
    max_rotation_ = std::max(max_rotation_, LogSO3(first_R_.transpose() * ToMatrix(m)).norm());

  if (kind_ == ArticulationKind::kRevolute && !curvature_seen_) {
    if (use_rotation_ && max_rotation_ > options_.curvature_rotation_sigmas * rotation_sigma_) {
      // A measured rotation ties the radius to the displacement: no need to wait for a bend.
      curvature_seen_ = true;
    } else if (keyframes_.size() >= 4 && MotionIdentifies()) {
      // The track bends once its spread across the principal line clearly exceeds the spread
      // out of its plane (the noise): an F-like ratio of the scatter's two smaller eigenvalues.
      Eigen::Vector3d mean;
      const Eigen::Vector3d lambda =
          Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(PositionScatter(&mean)).eigenvalues();
      curvature_seen_ = lambda(1) > options_.curvature_ratio * lambda(0);
    }
  }

  std::vector<double> q(keyframes_.size());
  for (size_t i = 0; i < keyframes_.size(); ++i) q[i] = keyframes_[i].q;
  double cost = Optimize(&params_, &q, options_.iterations);
  if (updates_ < 8 || updates_ % std::max(1, options_.reinitialize_every) == 0) {
    Params fresh = params_;
    std::vector<double> fresh_q;
    if (Initialize(&fresh, &fresh_q)) {
      const double fresh_cost = Optimize(&fresh, &fresh_q, options_.iterations);
      if (fresh_cost < cost) {
        params_ = fresh;
        q = fresh_q;
        cost = fresh_cost;
      }
    }
  }
  for (size_t i = 0; i < keyframes_.size(); ++i) keyframes_[i].q = q[i];

  // The covariance at the solution.
  MatrixK H;
  std::vector<double> dq;
  NormalEquations(params_, q, &H, &dq, &hqq_last_, &hqt_last_);
  P_ = H.ldlt().solve(MatrixK::Identity(H.rows(), H.cols()));
  P_ = (0.5 * (P_ + P_.transpose())).eval();
}

double ArticulationFit::PredictQ(double time) const {
  if (keyframes_.empty()) return 0.0;
  // A straight line through the configurations of the last few keyframes (those of the last
  // rate_window seconds, at most eight): smoother than the latest alone, and it extrapolates.
  const double t_last = keyframes_.back().time;
  double sw = 0, st = 0, sq = 0, stt = 0, stq = 0;
  int used = 0;
  for (size_t i = keyframes_.size(); i-- > 0 && used < 8;) {
    const Keyframe& kf = keyframes_[i];
    if (t_last - kf.time > options_.rate_window) break;
    const double t = kf.time - t_last;
    sw += 1;
    st += t;
    sq += kf.q;
    stt += t * t;
    stq += t * kf.q;
    ++used;
  }
  const double var_t = stt / sw - (st / sw) * (st / sw);
  if (used < 3 || !(var_t > 1e-12)) return keyframes_.back().q;
  const double slope = (stq / sw - (st / sw) * (sq / sw)) / var_t;
  return sq / sw + slope * (time - t_last - st / sw);
}

double ArticulationFit::q() const { return keyframes_.empty() ? 0.0 : keyframes_.back().q; }

double ArticulationFit::q_variance() const {
  if (keyframes_.size() < 2 || !(hqq_last_ > 0)) return 0.0;
  const VectorK b = hqt_last_.transpose() / hqq_last_;
  return 1.0 / hqq_last_ + b.dot(P_ * b);
}

Eigen::MatrixXd ArticulationFit::parameter_covariance() const {
  Eigen::MatrixXd P = P_;
  // Only before any identifying motion: afterwards the data's covariance already leaves an
  // undetermined direction of the axis (the tilt of a short arc's plane) at the prior's spread,
  // and inflating the determined one too would blur the predictions.
  if (P.rows() == 0 || MotionIdentifies()) return P;
  const double va = options_.axis_prior_sigma * options_.axis_prior_sigma;
  P.topLeftCorner<2, 2>().diagonal().array() += va;
  return P;
}

double ArticulationFit::q_min() const {
  double v = 0.0;
  for (const Keyframe& kf : keyframes_) v = std::min(v, kf.q);
  return v;
}

double ArticulationFit::q_max() const {
  double v = 0.0;
  for (const Keyframe& kf : keyframes_) v = std::max(v, kf.q);
  return v;
}

Eigen::MatrixXd ArticulationFit::FullCovariance() const {
  const int k = parameter_dimension();
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(k + 1, k + 1);
  if (P_.rows() != k) return C;
  C.topLeftCorner(k, k) = parameter_covariance();
  if (keyframes_.size() >= 2 && hqq_last_ > 0) {
    // q_last = q̂ - (hqθ δθ)/hqq: its covariance with θ follows from the Schur elimination.
    const Eigen::VectorXd b = hqt_last_.transpose() / hqq_last_;
    const Eigen::VectorXd cross = -P_ * b;
    C.block(0, k, k, 1) = cross;
    C.block(k, 0, 1, k) = cross.transpose();
    C(k, k) = q_variance();
  }
  return C;
}

bool ArticulationFit::MotionIdentifies() const {
  // Measured on the data, not on the fit, so that a fit cannot lock itself out by its radius.
  const double k = options_.identified_motion_sigmas;
  return max_displacement_ > k * position_sigma_ ||
         (use_rotation_ && max_rotation_ > k * rotation_sigma_);
}

bool ArticulationFit::identified() const {
  if (P_.rows() < 2 || !MotionIdentifies()) return false;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(P_.topLeftCorner<2, 2>());
  return std::sqrt(std::max(0.0, eig.eigenvalues()(1))) < options_.identified_axis_std;
}

Eigen::Isometry3d ArticulationFit::PoseAt(double q) const {
  const Prediction pred = Predict(params_, q, false);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = pred.R;
  X.translation() = pred.p;
  return X;
}

double ArticulationFit::LogPredictive(const JointMeasurement& m, bool use_rotation) const {
  const bool rot = use_rotation && use_rotation_ && m.R_AB.has_value();
  const int dim = rot ? 6 : 3;
  const double dt = std::max(0.0, m.time - keyframes_.back().time);
  const double sq = QProcessSigma();
  const double s = std::sqrt(q_variance() + sq * sq * dt);
  const double q0 = q();
  // Three-point Gauss-Hermite rule in q (exact to fifth order): nodes q0 ± √3 s.
  const double nodes[3] = {q0 - std::sqrt(3.0) * s, q0, q0 + std::sqrt(3.0) * s};
  const double weights[3] = {1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0};
  Prediction preds[3];
  for (int j = 0; j < 3; ++j) preds[j] = Predict(params_, nodes[j], true);
  const Eigen::Matrix3d& R_c = preds[1].R;
  Eigen::VectorXd z[3];
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(dim);
  for (int j = 0; j < 3; ++j) {
    z[j].resize(dim);
    z[j].head<3>() = preds[j].p;
    if (rot) z[j].tail<3>() = LogSO3(R_c.transpose() * preds[j].R);
    mean += weights[j] * z[j];
  }
  const Eigen::MatrixXd P = parameter_covariance();
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(dim, dim);
  for (int j = 0; j < 3; ++j) {
    Eigen::MatrixXd J(dim, parameter_dimension());
    J.topRows(3) = preds[j].Jp;
    if (rot) J.bottomRows(3) = preds[j].JR;
    S += weights[j] * ((z[j] - mean) * (z[j] - mean).transpose() + J * P * J.transpose());
  }
  S.topLeftCorner<3, 3>().diagonal().array() += m.position_sigma * m.position_sigma;
  if (rot) S.bottomRightCorner<3, 3>().diagonal().array() += m.rotation_sigma * m.rotation_sigma;
  Eigen::VectorXd e(dim);
  e.head<3>() = m.p_AB - mean.head<3>();
  if (rot) e.tail<3>() = LogSO3(R_c.transpose() * ToMatrix(m)) - mean.tail<3>();
  return LogGaussian(e, 0.5 * (S + S.transpose()));
}

double ArticulationFit::OffsetPriorCost(const Params& params) const {
  return OffsetIsFitted() ? 0.5 * params.u.squaredNorm() / Square(options_.offset_prior_sigma)
                          : 0.0;
}

double ArticulationFit::LogOffsetPrior() const { return -OffsetPriorCost(params_); }

}  // namespace ipsim::estimator
