#pragma once

/// @file
/// The collision part of constrain(a): an action whose open hand starts inside the object is
/// turned, about its grasp point, to the nearest approach and roll where the hand fits.

#include <optional>
#include <vector>

#include "selector/action_space.h"
#include "world/hand_clearance.h"

namespace ipsim::selector {

/// Whether x's open hand fits at its grasp pose in at least one of `models` (the action can
/// start there): its penetration at most `tolerance`, metres.
bool HandFits(const ActionSpace& space, const std::vector<world::HandClearance>& models,
              const ActionVector& x, double tolerance);

/// Parameters of FitHand().
struct HandFitOptions {
  double tolerance = 0.002;  ///< The penetration a start may have, metres.
  int roll_steps = 16;       ///< Rolls tried, evenly over the turn.
  /// The approach's tilt: x's own scaled by 1, 2/3, 1/3 and 0 (straight in), and this many
  /// directions on a circle of a third of the largest tilt.
  int tilt_directions = 8;
};

/// x where its hand fits (HandFits()); otherwise the nearest of a set of actions at x's grasp
/// point, with other approaches and rolls (options), where it fits, nearest in the action's
/// parameters (the roll's distance taken around the turn); nullopt where none fits. The
/// reduced world's contact meets the grasp in every one of them.
std::optional<ActionVector> FitHand(const ActionSpace& space,
                                    const std::vector<world::HandClearance>& models,
                                    const ActionVector& x, const HandFitOptions& options = {});

}  // namespace ipsim::selector
