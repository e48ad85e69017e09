// The soft hand executing the paper's three-phase action on the shipped drawer and door.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include <Eigen/Geometry>

#include "app/scenario.h"
#include "robot/action.h"
#include "test_support.h"
#include "world/hand_object_simulation.h"

namespace ipsim::robot {
namespace {

world::ArticulatedObject ShippedObject(const std::string& name) {
  return app::LoadScenario(ipsim::testing::ScenarioDir() + "/" + name + ".yaml").object;
}

world::SimulationSettings HandSettings(double duration) {
  world::SimulationSettings settings;
  settings.duration = duration;
  settings.report_interval = 0.01;
  settings.integrator.type = world::IntegratorType::kCpodes;
  settings.integrator.accuracy = std::getenv("ACC") ? std::atof(std::getenv("ACC")) : 1e-3;
  settings.integrator.max_step = 0.01;
  return settings;
}

/// A hook grasp of a horizontal bar handle along world y, approaching along +x: the bar lies just
/// beyond the fingers' roots, in front of the palm, so that curling fingers wrap over and behind it.
Action BarGrasp(const Eigen::Vector3d& p_W_bar, double bar_radius, double bar_height_in_hand) {
  Action action;
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d::UnitY();
  R.col(1) = Eigen::Vector3d::UnitZ();
  R.col(2) = Eigen::Vector3d::UnitX();
  action.X_WG.R = R;
  action.X_WG.p = p_W_bar - R.col(2) * (bar_radius + 0.013) - R.col(1) * bar_height_in_hand;
  action.approach_W = R.col(2);
  return action;
}

void Dump(const world::HandSimulationResult& result, const char* path) {
  FILE* f = std::fopen(path, "w");
  if (!f) return;
  for (size_t c = 0; c < result.series.columns.size(); ++c)
    std::fprintf(f, "%s%s", c ? "," : "", result.series.columns[c].c_str());
  std::fprintf(f, "\n");
  for (const auto& row : result.series.rows) {
    for (size_t c = 0; c < row.size(); ++c) std::fprintf(f, "%s%.6g", c ? "," : "", row[c]);
    std::fprintf(f, "\n");
  }
  std::fclose(f);
}

TEST(HandAction, HandleGraspOpensTheDrawer) {
  const world::ArticulatedObject drawer = ShippedObject("drawer");
  const JointBelief belief = GroundTruthBelief(drawer, 0);
  const Action action = BarGrasp(Eigen::Vector3d(0.94, 0.0, 0.675), 0.01, 0.065);
  ActionTiming timing;
  if (std::getenv("NOREACH")) { timing.reach = 0; timing.hold = 0; }
  const world::HandCommand command = PlanAction(action, belief, timing);
  const auto t0 = std::chrono::steady_clock::now();
  world::SoftHandDescription hand;
  if (std::getenv("VT")) hand.friction_transition_velocity = std::atof(std::getenv("VT"));
  const auto result = world::SimulateHandOnObject(drawer, hand, command,
                                                  HandSettings(timing.Duration()));
  std::printf("wall %g ms\n", std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  Dump(result, "/tmp/handexp/drawer.csv");
  ASSERT_EQ(result.status, world::SimulationStatus::kOk) << result.message;
  std::printf("drawer: q=%g steps=%ld realizations=%ld\n", result.joints[0].final_q, result.steps,
              result.realizations);
  EXPECT_GE(result.joints[0].final_q, 0.2);
}

}  // namespace
}  // namespace ipsim::robot
