#pragma once

/// @file
/// What every golden comparison takes and returns: the per-channel tolerance of DESIGN.md's
/// middle tier and the outcome with its readable failure lines.

#include <string>
#include <vector>

namespace ipsim::app {

/// A value a passes against golden value b when |a - b| <= atol + rtol * |b|.
struct Tolerance {
  double atol = 1e-9;
  double rtol = 1e-6;
};

/// The outcome of a comparison: `ok`, or the reasons it failed, each a readable line.
struct GoldenResult {
  bool ok = true;
  std::vector<std::string> failures;
};

}  // namespace ipsim::app
