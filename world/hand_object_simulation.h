#pragma once

/// @file
/// The reduced world the selector simulates actions in: the soft hand, driven at the wrist, and
/// the articulated object. The arm's kinematic feasibility is checked separately, as in the paper.

#include <string>
#include <vector>

#include "world/articulated_object.h"
#include "world/simulation.h"
#include "world/soft_hand.h"
#include "world/time_series.h"

namespace ipsim::world {

/// The outcome of SimulateHandOnObject().
struct HandSimulationResult {
  SimulationStatus status = SimulationStatus::kOk;
  std::string message;
  double end_time = 0.0;
  /// Columns: t; per movable joint q_<name>, qdot_<name>, mode_<name>; palm_x, palm_y, palm_z
  /// (the hand frame's origin); wrench_fx, _fy, _fz, _tx, _ty, _tz (the wrist's wrench on the
  /// palm about the hand origin, world frame: what the wrist F/T sensor measures, up to sign and
  /// frame); pressure; contacts (number of touching hand-object pairs).
  TimeSeries series;
  std::vector<JointOutcome> joints;  ///< Movable joints in declaration order.
  long steps = 0;
  long realizations = 0;
  long events = 0;
};

/// Simulates `hand` following `command` against `object` (from rest at each joint's q0, fingers
/// straight, palm at the first commanded pose). Divergence is recorded, never thrown; invalid
/// inputs throw std::invalid_argument.
HandSimulationResult SimulateHandOnObject(const ArticulatedObject& object,
                                          const SoftHandDescription& hand,
                                          const HandCommand& command,
                                          const SimulationSettings& settings);

}  // namespace ipsim::world
