// The selector's parts on their own: the action space on a mesh, the Gaussian process, the local
// penalizer and its gradients against finite differences, the samplers' determinism.

#include <cmath>

#include <gtest/gtest.h>

#include "robot/action.h"
#include "robot/arm_impedance.h"
#include "selector/action_space.h"
#include "selector/gaussian_process.h"
#include "selector/hand_fit.h"
#include "selector/local_penalization.h"
#include "selector/reachability.h"
#include "selector/samplers.h"
#include "world/mesh_simplification.h"
#include "world/urdf_import.h"

namespace ipsim::selector {
namespace {

/// A flat 0.4 x 0.2 m plate in the x = 0 plane facing -x (towards a robot at negative x), made of
/// a grid of triangles, as a drawer front seen from the robot.
world::TriangleMesh Plate(int nx = 20, int nz = 10) {
  world::TriangleMesh mesh;
  for (int j = 0; j <= nz; ++j)
    for (int i = 0; i <= nx; ++i)
      mesh.vertices.emplace_back(0.0, -0.2 + 0.4 * i / nx, 0.6 + 0.2 * j / nz);
  for (int j = 0; j < nz; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
      // Counter-clockwise seen from -x: normal -x.
      mesh.triangles.emplace_back(a, c, b);
      mesh.triangles.emplace_back(b, c, d);
    }
  return mesh;
}

/// The WAM of the drawer scenarios, with gains like the simulated arm's.
ArmReach DrawerArm() {
  ArmReach reach{robot::ArmKinematics(world::ReadUrdf(std::string(IPSIM_SOURCE_ROOT) +
                                                      "/scenarios/robots/wam7.urdf"),
                                      "wam_base", "wam_link7"),
                 {},
                 {},
                 Eigen::VectorXd(7),
                 {}};
  reach.X_WA.p = Eigen::Vector3d(0.1, -0.2, 0.4);
  reach.X_TH.p = Eigen::Vector3d(0.0, 0.0, 0.063);
  reach.q_start << 0.0, 0.6, 0.0, 1.6, 0.0, -0.6, 0.0;
  reach.gains.stiffness.resize(7);
  reach.gains.stiffness << 260, 1080, 45, 80, 1.6, 2.1, 0.76;
  reach.gains.damping = 0.07 * reach.gains.stiffness;
  return reach;
}

TEST(ArmImpedanceOnThePath, EveryKnotGetsTheArmsImpedanceWhereTheArmIsThen) {
  ArmReach reach = DrawerArm();
  robot::Action action = robot::HookGrasp(Eigen::Vector3d(0.94, 0.0, 0.675),
                                          Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX(), 0.01);
  common::JointModel drawer;
  drawer.type = common::JointType::kPrismatic;
  drawer.axis_W = -Eigen::Vector3d::UnitX();
  drawer.point_W = Eigen::Vector3d(1.0, 0.0, 0.675);
  drawer.range_upper = 0.3;
  robot::ActionTiming with_reach;
  robot::ActionTiming without_reach = with_reach;
  without_reach.reach = 0.0;
  const ReachCheck path = CheckReach(reach, robot::PlanAction(action, drawer, with_reach));
  ASSERT_TRUE(path.feasible) << path.reason;
  ASSERT_EQ(path.times.size(), path.q.size());
  world::HandCommand command = robot::PlanAction(action, drawer, without_reach);
  AttachArmImpedance(reach, path, with_reach.reach, &command);
  ASSERT_EQ(command.wrist.size(), command.times.size());
  EXPECT_EQ(ValidateCommand(command), "");
  for (size_t k = 0; k < command.times.size(); ++k) {
    const world::WristImpedance expected = robot::HandImpedance(
        reach.arm, reach.X_WA, reach.X_TH,
        path.ConfigurationAt(command.times[k] + with_reach.reach), reach.gains);
    EXPECT_EQ(command.wrist[k].stiffness, expected.stiffness) << "knot " << k;
  }
  // The arm moves along the pull, and so does its compliance.
  EXPECT_GT((command.wrist.front().stiffness - command.wrist.back().stiffness).norm(),
            1e-3 * command.wrist.front().stiffness.norm());
  // Without gains the hand's own wrist spring holds it.
  reach.gains = {};
  world::HandCommand unheld = robot::PlanAction(action, drawer, without_reach);
  AttachArmImpedance(reach, path, with_reach.reach, &unheld);
  EXPECT_FALSE(unheld.ArmHeld());
}

TEST(WithinReach, DropsTheTrianglesNoGraspOfWhichTheArmCanReach) {
  const ArmReach reach = DrawerArm();
  const Eigen::Vector3d p_WJ1 = reach.X_WA * reach.arm.p_BoJ1o_B();
  const double radius = reach.arm.reach() + reach.X_TH.p.norm() + 0.07;
  world::TriangleMesh mesh;
  // A triangle near the arm, one with a corner just inside the sphere, one just outside.
  for (double distance : {0.5, radius - 0.005, radius + 0.005}) {
    const int first = static_cast<int>(mesh.vertices.size());
    const Eigen::Vector3d corner = p_WJ1 + distance * Eigen::Vector3d::UnitX();
    mesh.vertices.push_back(corner);
    mesh.vertices.push_back(corner + Eigen::Vector3d(0.1, 0.1, 0.0));
    mesh.vertices.push_back(corner + Eigen::Vector3d(0.1, 0.0, 0.1));
    mesh.triangles.emplace_back(first, first + 1, first + 2);
  }
  const world::TriangleMesh kept = WithinReach(reach, mesh, 0.07);
  ASSERT_EQ(kept.triangles.size(), 2u);
  EXPECT_EQ(kept.triangles[0], mesh.triangles[0]);
  EXPECT_EQ(kept.triangles[1], mesh.triangles[1]);
}

TEST(WristAdmits, RejectsWhatTheInverseKinematicsCannotReachBeforeSolving) {
  ArmReach reach = DrawerArm();
  reach.wrist = robot::FindWristReach(reach.arm);
  ASSERT_TRUE(reach.wrist.has_value());
  common::JointModel drawer;
  drawer.type = common::JointType::kPrismatic;
  drawer.axis_W = -Eigen::Vector3d::UnitX();
  drawer.point_W = Eigen::Vector3d(1.0, 0.0, 0.675);
  drawer.range_upper = 0.3;
  const robot::ActionTiming timing;
  // The demonstration's hook on the bar is admitted and reached.
  const robot::Action hook = robot::HookGrasp(
      Eigen::Vector3d(0.94, 0.0, 0.675), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX(), 0.01);
  EXPECT_TRUE(WristAdmits(reach, robot::PlanAction(hook, drawer, timing)));
  EXPECT_TRUE(CheckReach(reach, robot::PlanAction(hook, drawer, timing)).feasible);
  // A hook 0.7 m farther away is rejected without a solve, and would not be reached anyway.
  const robot::Action far = robot::HookGrasp(
      Eigen::Vector3d(1.64, 0.0, 0.675), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX(), 0.01);
  double t = -1.0;
  EXPECT_FALSE(WristAdmits(reach, robot::PlanAction(far, drawer, timing), &t));
  EXPECT_GE(t, 0.0);
  const ReachCheck check = CheckReach(reach, robot::PlanAction(far, drawer, timing));
  EXPECT_FALSE(check.feasible);
  EXPECT_EQ(check.solves, 0);
  EXPECT_NE(check.reason.find("wrist centre"), std::string::npos) << check.reason;
  reach.wrist.reset();
  EXPECT_FALSE(CheckReach(reach, robot::PlanAction(far, drawer, timing)).feasible);
}

TEST(ActionSpace, UniformDrawsKeepToTheAdmissibleActions) {
  // Only hand poses over the plate's left part (y < -0.1) are admissible; the grasp point lies
  // within the hand frame's offset from it (ActionSpaceOptions: 0.065 m along the fingers,
  // 0.013 m out of the palm).
  const auto left_part = [](const robot::Action& action) { return action.X_WG.p.y() < -0.1; };
  const ActionSpace space(Plate(), {}, left_part);
  common::SplitMix64 rng(11);
  for (int k = 0; k < 200; ++k) {
    const ActionVector x = space.SampleUniform(rng);
    EXPECT_TRUE(left_part(space.ToAction(x)));
    EXPECT_LT(space.Surface(x).p_W.y(), -0.1 + std::hypot(0.065, 0.013) + 1e-9);
  }
  // Nothing admissible: a draw all the same (the last of the tries).
  const ActionSpace none(Plate(), {}, [](const robot::Action&) { return false; });
  const ActionVector x = none.SampleUniform(rng);
  EXPECT_TRUE((x.array() >= 0.0).all() && (x.array() <= 1.0).all());
}

TEST(ActionSpace, UniformDrawsLieOnTheMeshAndProjectionKeepsThem) {
  const ActionSpace space(Plate());
  common::SplitMix64 rng(7);
  for (int k = 0; k < 200; ++k) {
    const ActionVector x = space.SampleUniform(rng);
    EXPECT_TRUE((x.array() >= 0.0).all() && (x.array() <= 1.0).all());
    const SurfacePoint surface = space.Surface(x);
    EXPECT_NEAR(surface.p_W.x(), 0.0, 1e-12);
    EXPECT_NEAR(surface.normal_W.x(), -1.0, 1e-12);
    EXPECT_LT((space.Project(x) - x).norm(), 1e-9);
  }
}

TEST(ActionSpace, UniformDrawsCoverTheAreaEvenly) {
  // Halves of the plate get half of the draws each (binomial, 2000 draws: 4 sigma is 0.045).
  const ActionSpace space(Plate());
  common::SplitMix64 rng(3);
  int left = 0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) left += space.Surface(space.SampleUniform(rng)).p_W.y() < 0.0;
  EXPECT_NEAR(static_cast<double>(left) / n, 0.5, 0.045);
}

TEST(ActionSpace, TheCentreOfTheApproachDiscGraspsStraightInAtTheSetHeight) {
  const ActionSpace space(Plate());
  ActionVector x;
  x << 0.5, 0.5, 0.5, 0.5, 0.5, 0.5;
  const robot::Action action = space.ToAction(x);
  // Straight in along +x (against the normal), roll 0: x_G horizontal along +y, fingers up.
  EXPECT_LT((action.approach_W - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  EXPECT_LT((action.X_WG.R.col(0) - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  EXPECT_LT((action.X_WG.R.col(1) - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  const Eigen::Vector3d p = space.Surface(x).p_W;
  EXPECT_LT(
      (action.X_WG.p - (p - 0.013 * Eigen::Vector3d::UnitX() - 0.065 * Eigen::Vector3d::UnitZ()))
          .norm(),
      1e-12);
  // The rim of the disc tilts by max_tilt.
  x[3] = 1.0;
  const robot::Action tilted = space.ToAction(x);
  EXPECT_NEAR(std::acos(tilted.approach_W.dot(Eigen::Vector3d::UnitX())), 1.0, 1e-9);
}

TEST(ActionSpace, RefusesAMeshWithoutArea) {
  world::TriangleMesh flat;
  flat.vertices = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                   2.0 * Eigen::Vector3d::UnitX()};
  flat.triangles = {Eigen::Vector3i(0, 1, 2)};
  EXPECT_THROW(ActionSpace{flat}, std::invalid_argument);
}

TEST(MeshClustering, MergesVerticesPerCellAndDropsCollapsedAndRepeatedTriangles) {
  const world::TriangleMesh fine = Plate(40, 20);  // 1-cm grid.
  const world::TriangleMesh coarse = world::ClusterVertices(fine, 0.05);
  EXPECT_LT(coarse.triangles.size(), fine.triangles.size() / 4);
  EXPECT_GT(coarse.triangles.size(), 10u);
  for (const Eigen::Vector3i& t : coarse.triangles) {
    EXPECT_NE(t[0], t[1]);
    EXPECT_NE(t[1], t[2]);
    EXPECT_NE(t[0], t[2]);
  }
  // Every coarse vertex is a mean of plate vertices: still on the plate.
  for (const Eigen::Vector3d& v : coarse.vertices) EXPECT_NEAR(v.x(), 0.0, 1e-12);
  EXPECT_THROW(world::ClusterVertices(fine, 0.0), std::invalid_argument);
}

/// f(x) = sin(3 x0) + x1² on [0, 1]², sampled on a grid.
void GridSamples(std::vector<Eigen::VectorXd>* x, std::vector<double>* y) {
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      Eigen::VectorXd p(2);
      p << i / 5.0, j / 5.0;
      x->push_back(p);
      y->push_back(std::sin(3.0 * p[0]) + p[1] * p[1]);
    }
}

TEST(GaussianProcess, FitRaisesTheMarginalLikelihoodAndInterpolates) {
  std::vector<Eigen::VectorXd> x;
  std::vector<double> y;
  GridSamples(&x, &y);
  GpHyperparameters initial;
  initial.log_length_scales = Eigen::VectorXd::Constant(2, std::log(0.2));
  initial.log_noise_std = std::log(0.1);
  const GaussianProcess start(x, y, initial);
  const GaussianProcess fitted = GaussianProcess::Fit(x, y);
  EXPECT_GT(fitted.LogMarginalLikelihood(), start.LogMarginalLikelihood());
  Eigen::VectorXd p(2);
  p << 0.55, 0.45;
  EXPECT_NEAR(fitted.Mean(p), std::sin(1.65) + 0.2025, 0.05);
  // Certain at the samples, back to the prior's spread far from them (in the targets' units).
  Eigen::VectorXd far(2);
  far << 30.0, 30.0;
  const double prior =
      std::pow(fitted.target_std(), 2) * std::exp(2.0 * fitted.hyperparameters().log_signal_std);
  EXPECT_NEAR(fitted.Variance(far), prior, 1e-9 * prior);
  EXPECT_LT(fitted.Variance(x[7]), 0.01 * prior);
}

TEST(GaussianProcess, MarginalLikelihoodGradientMatchesFiniteDifferences) {
  std::vector<Eigen::VectorXd> x;
  std::vector<double> y;
  GridSamples(&x, &y);
  GpHyperparameters theta;
  theta.log_length_scales = Eigen::Vector2d(std::log(0.3), std::log(0.5));
  theta.log_signal_std = 0.2;
  theta.log_noise_std = std::log(0.05);
  const Eigen::VectorXd gradient = GaussianProcess(x, y, theta).LogMarginalLikelihoodGradient();
  const double h = 1e-6;
  for (int k = 0; k < 4; ++k) {
    GpHyperparameters plus = theta, minus = theta;
    auto bump = [&](GpHyperparameters& t, double d) {
      if (k < 2) t.log_length_scales[k] += d;
      if (k == 2) t.log_signal_std += d;
      if (k == 3) t.log_noise_std += d;
    };
    bump(plus, h);
    bump(minus, -h);
    const double numeric = (GaussianProcess(x, y, plus).LogMarginalLikelihood() -
                            GaussianProcess(x, y, minus).LogMarginalLikelihood()) /
                           (2.0 * h);
    EXPECT_NEAR(gradient[k], numeric, 1e-4 * std::max(1.0, std::abs(numeric))) << k;
  }
}

TEST(GaussianProcess, MeanAndVarianceGradientsMatchFiniteDifferences) {
  std::vector<Eigen::VectorXd> x;
  std::vector<double> y;
  GridSamples(&x, &y);
  const GaussianProcess gp = GaussianProcess::Fit(x, y);
  Eigen::VectorXd p(2);
  p << 0.33, 0.71;
  Eigen::VectorXd mean_gradient, variance_gradient;
  gp.Mean(p, &mean_gradient);
  gp.Variance(p, &variance_gradient);
  const double h = 1e-6;
  for (int k = 0; k < 2; ++k) {
    Eigen::VectorXd plus = p, minus = p;
    plus[k] += h;
    minus[k] -= h;
    EXPECT_NEAR(mean_gradient[k], (gp.Mean(plus) - gp.Mean(minus)) / (2 * h), 1e-5);
    EXPECT_NEAR(variance_gradient[k], (gp.Variance(plus) - gp.Variance(minus)) / (2 * h), 1e-6);
  }
}

TEST(LocalPenalizer, IsHalfErfcOfTheStandardizedDistanceWithTheVarianceUnderTheRoot) {
  PenalizedPoint point{Eigen::Vector2d(0.5, 0.5), 0.8, 0.04};
  const double L = 2.0, M = 1.0;
  const Eigen::Vector2d x(0.6, 0.5);
  // z = (L |x - x_j| - M + mu) / sqrt(2 sigma^2) = (0.2 - 1 + 0.8) / sqrt(0.08) = 0.
  EXPECT_NEAR(std::exp(LogPenalizer(x, point, L, M)), 0.5, 1e-12);
  const Eigen::Vector2d far(0.9, 0.5);
  const double z = (L * 0.4 - M + 0.8) / std::sqrt(2.0 * 0.04);
  EXPECT_NEAR(std::exp(LogPenalizer(far, point, L, M)), 0.5 * std::erfc(-z), 1e-12);
  // With the square root of the standard deviation instead of the variance, z would differ.
  const double wrong = (L * 0.4 - M + 0.8) / std::sqrt(2.0 * 0.2);
  EXPECT_GT(std::abs(std::exp(LogPenalizer(far, point, L, M)) - 0.5 * std::erfc(-wrong)), 1e-3);
  // At the point itself the penalizer is smallest.
  EXPECT_LT(LogPenalizer(point.x, point, L, M), LogPenalizer(x, point, L, M));
}

TEST(LocalPenalizer, GradientMatchesFiniteDifferencesIncludingTheDirectionFactor) {
  const PenalizedPoint point{Eigen::Vector3d(0.4, 0.5, 0.6), 0.3, 0.01};
  const double h = 1e-7;
  for (const Eigen::Vector3d& x :
       {Eigen::Vector3d(0.45, 0.52, 0.58), Eigen::Vector3d(0.9, 0.1, 0.6),
        Eigen::Vector3d(0.401, 0.5, 0.6)}) {
    Eigen::VectorXd gradient;
    LogPenalizer(x, point, 5.0, 1.0, &gradient);
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d plus = x, minus = x;
      plus[k] += h;
      minus[k] -= h;
      const double numeric =
          (LogPenalizer(plus, point, 5.0, 1.0) - LogPenalizer(minus, point, 5.0, 1.0)) / (2 * h);
      EXPECT_NEAR(gradient[k], numeric, 1e-5 * std::max(1.0, std::abs(numeric))) << x.transpose();
    }
  }
}

TEST(LocalPenalizer, StaysFiniteFarInTheTail) {
  const PenalizedPoint point{Eigen::Vector2d(0.5, 0.5), 0.0, 1e-6};
  Eigen::VectorXd gradient;
  const double value = LogPenalizer(Eigen::Vector2d(0.5001, 0.5), point, 1.0, 10.0, &gradient);
  EXPECT_TRUE(std::isfinite(value));
  EXPECT_LT(value, -1e6);
  EXPECT_TRUE(gradient.allFinite());
}

TEST(PenalizedAcquisition, GradientMatchesFiniteDifferences) {
  std::vector<Eigen::VectorXd> x;
  std::vector<double> y;
  GridSamples(&x, &y);
  const GaussianProcess gp = GaussianProcess::Fit(x, y);
  const double L = EstimateLipschitz(gp, x);
  const double best = *std::max_element(y.begin(), y.end());
  std::vector<PenalizedPoint> batch;
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(0.5, 0.9), Eigen::Vector2d(0.6, 1.0)})
    batch.push_back({p, gp.Mean(p), gp.Variance(p)});
  const UpperConfidenceBound ucb{2.0};
  const Eigen::Vector2d p(0.47, 0.83);
  Eigen::VectorXd gradient;
  LogPenalizedAcquisition(gp, p, batch, L, best, ucb, &gradient);
  const double h = 1e-6;
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d plus = p, minus = p;
    plus[k] += h;
    minus[k] -= h;
    const double numeric = (LogPenalizedAcquisition(gp, plus, batch, L, best, ucb) -
                            LogPenalizedAcquisition(gp, minus, batch, L, best, ucb)) /
                           (2 * h);
    EXPECT_NEAR(gradient[k], numeric, 1e-4 * std::max(1.0, std::abs(numeric))) << k;
  }
}

TEST(EstimateLipschitz, IsTheLargestGradientNormOfTheMean) {
  // y = 2 x0 on a line of points: the fitted mean's slope is close to 2.
  std::vector<Eigen::VectorXd> x;
  std::vector<double> y;
  for (int i = 0; i <= 10; ++i) {
    Eigen::VectorXd p(1);
    p << i / 10.0;
    x.push_back(p);
    y.push_back(2.0 * p[0]);
  }
  const GaussianProcess gp = GaussianProcess::Fit(x, y);
  EXPECT_NEAR(EstimateLipschitz(gp, x), 2.0, 0.3);
}

/// A history on the plate whose objective peaks at the plate's centre (y = 0, z = 0.7).
History PeakHistory(const ActionSpace& space, int n) {
  History history;
  common::SplitMix64 rng(11);
  for (int k = 0; k < n; ++k) {
    const ActionVector x = space.SampleUniform(rng);
    const Eigen::Vector3d p = space.Surface(x).p_W;
    history.x.push_back(x);
    history.value.push_back(std::exp(-((p.y() * p.y()) + (p.z() - 0.7) * (p.z() - 0.7)) / 0.005));
  }
  return history;
}

TEST(Samplers, EveryProposalIsInTheSpaceAndTheSameSeedGivesTheSameBatch) {
  const ActionSpace space(Plate());
  const History history = PeakHistory(space, 60);
  SamplerOptions options;
  options.bo_candidates = 300;
  for (SamplerKind kind : {SamplerKind::kRandom, SamplerKind::kEvolutionStrategy,
                           SamplerKind::kBayesianOptimization}) {
    const auto sampler = MakeSampler(kind, space, options);
    const std::vector<ActionVector> a = sampler->ProposeBatch(1, 20, history, 5);
    const std::vector<ActionVector> b = sampler->ProposeBatch(1, 20, history, 5);
    ASSERT_EQ(a.size(), 20u) << ToString(kind);
    for (size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k], b[k]) << ToString(kind);
      EXPECT_LT((space.Project(a[k]) - a[k]).norm(), 1e-9) << ToString(kind);
    }
  }
}

TEST(Samplers, EvolutionStrategyAndBoConcentrateNearTheBestActions) {
  // After 60 random actions on a peaked objective, the next batch of ES and BO lies closer to
  // the peak on average than a random batch.
  const ActionSpace space(Plate());
  const History history = PeakHistory(space, 60);
  SamplerOptions options;
  options.bo_candidates = 300;
  auto mean_distance = [&](SamplerKind kind) {
    const auto sampler = MakeSampler(kind, space, options);
    double sum = 0.0;
    const std::vector<ActionVector> batch = sampler->ProposeBatch(1, 20, history, 9);
    for (const ActionVector& x : batch) {
      const Eigen::Vector3d p = space.Surface(x).p_W;
      sum += std::hypot(p.y(), p.z() - 0.7);
    }
    return sum / batch.size();
  };
  const double random = mean_distance(SamplerKind::kRandom);
  EXPECT_LT(mean_distance(SamplerKind::kEvolutionStrategy), 0.7 * random);
  EXPECT_LT(mean_distance(SamplerKind::kBayesianOptimization), 0.7 * random);
}

TEST(Samplers, BoDrawsUniformlyUntilSomeActionMovedTheJoint) {
  // A GP fitted to zeros says nothing; its variance alone would send the batch to the box's
  // corners. Until something moved, BO proposes what the random sampler does.
  const ActionSpace space(Plate());
  History nothing_moved;
  common::SplitMix64 rng(4);
  for (int i = 0; i < 40; ++i) {
    nothing_moved.x.push_back(space.SampleUniform(rng));
    nothing_moved.value.push_back(0.0);
  }
  SamplerOptions options;
  options.bo_candidates = 300;
  const auto bo = MakeSampler(SamplerKind::kBayesianOptimization, space, options);
  const auto random = MakeSampler(SamplerKind::kRandom, space, options);
  EXPECT_EQ(bo->ProposeBatch(2, 20, nothing_moved, 31),
            random->ProposeBatch(2, 20, nothing_moved, 31));
  // Once one did, the GP takes over.
  nothing_moved.value[7] = 0.2;
  EXPECT_NE(bo->ProposeBatch(2, 20, nothing_moved, 31),
            random->ProposeBatch(2, 20, nothing_moved, 31));
}

TEST(Samplers, NamesRoundTrip) {
  for (SamplerKind kind :
       {SamplerKind::kRandom, SamplerKind::kEvolutionStrategy, SamplerKind::kBayesianOptimization})
    EXPECT_EQ(ParseSamplerKind(ToString(kind)), kind);
  EXPECT_FALSE(ParseSamplerKind("cma").has_value());
}

/// The board the Plate() is the front of: 4 cm deep behind it.
world::ArticulatedObject BoardBehindThePlate(const Eigen::Vector3d& size = {0.04, 0.4, 0.2},
                                             const Eigen::Vector3d& centre = {0.02, 0.0, 0.7}) {
  world::Link board;
  board.name = "board";
  board.shapes.push_back(
      world::Shape{world::Box{size}, common::Pose{Eigen::Matrix3d::Identity(), centre}});
  world::ArticulatedObject object;
  object.name = "board";
  object.links = {board};
  return object;
}

TEST(FitHand, KeepsAnActionWhoseHandFitsAsItIs) {
  const ActionSpace space(Plate());
  const std::vector<world::HandClearance> models{
      world::HandClearance(BoardBehindThePlate(), world::SoftHandDescription{})};
  ActionVector x;
  x << 0.5, 0.5, 0.5, 0.5, 0.5, 0.25;  // Straight in at the middle.
  ASSERT_TRUE(HandFits(space, models, x, 0.002));
  const std::optional<ActionVector> fitted = FitHand(space, models, x);
  ASSERT_TRUE(fitted.has_value());
  EXPECT_LT((*fitted - space.Project(x)).norm(), 1e-12);
}

TEST(FitHand, TurnsAHandThatStartsInsideTheBoardAboutItsGraspPointUntilItFits) {
  const ActionSpace space(Plate());
  const std::vector<world::HandClearance> models{
      world::HandClearance(BoardBehindThePlate(), world::SoftHandDescription{})};
  int fitted_count = 0;
  for (double roll : {0.0, 0.25, 0.6}) {
    ActionVector x;
    x << 0.3, 0.5, 0.6, 1.0, 0.5, roll;  // Tilted by the largest tilt: fingers into the board.
    ASSERT_FALSE(HandFits(space, models, x, 0.002)) << roll;
    const std::optional<ActionVector> fitted = FitHand(space, models, x);
    if (!fitted) continue;
    ++fitted_count;
    EXPECT_TRUE(HandFits(space, models, *fitted, 0.002));
    // The same grasp point, a smaller tilt or another roll.
    EXPECT_LT((fitted->head<3>() - space.Project(x).head<3>()).norm(), 1e-12);
    EXPECT_TRUE((fitted->segment<2>(3) - Eigen::Vector2d(0.5, 0.5)).norm() < 0.5 - 1e-9 ||
                (*fitted)[5] != roll);
  }
  EXPECT_EQ(fitted_count, 3);
}

TEST(FitHand, FindsNothingWhereTheHandCannotBeAnywhereNearTheGraspPoint) {
  const ActionSpace space(Plate());
  // A solid reaching 30 cm in front of the plate: every approach starts in it.
  const std::vector<world::HandClearance> models{world::HandClearance(
      BoardBehindThePlate({0.6, 1.0, 1.0}, {-0.26, 0.0, 0.7}), world::SoftHandDescription{})};
  ActionVector x;
  x << 0.5, 0.5, 0.5, 0.7, 0.4, 0.1;
  EXPECT_FALSE(FitHand(space, models, x).has_value());
  EXPECT_FALSE(HandFits(space, models, x, 0.002));
  // No model at all: nowhere to start.
  EXPECT_FALSE(HandFits(space, {}, x, 0.002));
}

}  // namespace
}  // namespace ipsim::selector
