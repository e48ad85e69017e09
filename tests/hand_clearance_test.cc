// HandClearance: the open hand's penetration at an action's start, without a simulation.

#include "world/hand_clearance.h"

#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "world/distance_grid.h"
#include "world/hand_object_stepper.h"

namespace ipsim::world {
namespace {

/// A cabinet-like object: a fixed board (box), a bar (cylinder) in front of it, and a solid
/// block sampled on a distance grid beside them, as the selector's sampled models carry.
ArticulatedObject BoardBarAndBlock() {
  Link board;
  board.name = "board";
  board.shapes.push_back(
      Shape{Box{Eigen::Vector3d(0.02, 0.4, 0.3)},
            common::Pose{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.01, 0.0, 0.0)}});
  const Eigen::Matrix3d R_vertical_to_y =
      Eigen::AngleAxisd(M_PI / 2.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  board.shapes.push_back(
      Shape{Cylinder{0.006, 0.2}, common::Pose{R_vertical_to_y, Eigen::Vector3d(-0.03, 0.0, 0.0)}});
  const double cell = 0.004;
  const Eigen::Vector3i dims(30, 30, 30);
  std::vector<std::uint8_t> solid(30 * 30 * 30, 0);
  for (int k = 5; k < 25; ++k)
    for (int j = 5; j < 25; ++j)
      for (int i = 5; i < 25; ++i) solid[i + 30 * (j + 30 * k)] = 1;
  Mesh block;
  block.file = "block";
  block.data = std::make_shared<const TriangleMesh>(
      TriangleMesh{{{0, 0, 0}, {0.01, 0, 0}, {0, 0.01, 0}}, {{0, 1, 2}}});
  block.solid = std::make_shared<const SignedDistanceGrid>(
      SignedDistanceGrid::FromOccupancy(Eigen::Vector3d::Zero(), cell, dims, solid));
  board.shapes.push_back(
      Shape{block, common::Pose{Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.12, 0.1, 0.1)}});
  ArticulatedObject object;
  object.name = "board_bar_block";
  object.links = {board};
  return object;
}

/// The hand still at X_WH, open.
HandCommand HeldAt(const common::Pose& X_WH) {
  HandCommand command;
  command.times = {0.0};
  command.X_WH = {X_WH};
  command.pressure.times = {0.0};
  command.pressure.values = {0.0};
  return command;
}

/// Hand poses in front of the board, some in it, some clear, turned several ways.
std::vector<common::Pose> PosesAroundTheBoard() {
  std::vector<common::Pose> poses;
  for (double x : {-0.15, -0.09, -0.06, -0.03, -0.01})
    for (double y : {-0.1, 0.05, 0.15})
      for (double z : {-0.05, 0.1, 0.16})
        for (double tilt : {0.0, 0.4, 1.2}) {
          common::Pose X_WH;
          // z_H into the board (+x), turned about the world's z by `tilt`.
          X_WH.R = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                   (Eigen::Matrix3d() << 0, 0, 1, 1, 0, 0, 0, 1, 0).finished();
          X_WH.p = Eigen::Vector3d(x, y, z);
          poses.push_back(X_WH);
        }
  return poses;
}

TEST(HandClearance, GivesTheSteppersPenetrationAtTheStartOfTheCommand) {
  const ArticulatedObject object = BoardBarAndBlock();
  const SoftHandDescription hand;
  const HandClearance clearance(object, hand);
  int inside = 0, clear = 0;
  for (const common::Pose& X_WH : PosesAroundTheBoard()) {
    const HandObjectStepper stepper(object, hand, HeldAt(X_WH), Eigen::Vector3d(0, 0, -9.81), 1e-3);
    const double expected = stepper.DeepestPenetration();
    EXPECT_NEAR(clearance.Penetration(X_WH), expected, 1e-12) << X_WH.p.transpose();
    (expected > 0.0 ? inside : clear) += 1;
  }
  // Both kinds of pose are among them.
  EXPECT_GT(inside, 20);
  EXPECT_GT(clear, 20);
}

TEST(HandClearance, FitsWhereThePenetrationIsWithinTheTolerance) {
  const HandClearance clearance(BoardBarAndBlock(), SoftHandDescription{});
  for (const common::Pose& X_WH : PosesAroundTheBoard())
    for (double tolerance : {0.0, 0.002, 0.01})
      EXPECT_EQ(clearance.Fits(X_WH, tolerance), clearance.Penetration(X_WH) <= tolerance);
}

TEST(HandClearance, AnObjectWithoutShapesIsClearEverywhere) {
  ArticulatedObject object;
  object.name = "nothing";
  Link link;
  link.name = "base";
  object.links = {link};
  const HandClearance clearance(object, SoftHandDescription{});
  EXPECT_EQ(clearance.Penetration(common::Pose{}), 0.0);
  EXPECT_TRUE(clearance.Fits(common::Pose{}, 0.0));
}

}  // namespace
}  // namespace ipsim::world
