#pragma once

/// @file
/// What every golden comparison takes and returns: the per-channel tolerance of DESIGN.md's
/// middle tier and the outcome with its readable failure lines.

#include <string>
#include <vector>

#include "common/name_value.h"

namespace ipsim::app {

/// A value a passes against golden value b when |a - b| <= atol + rtol * |b|.
struct Tolerance {
  double atol = 1e-9;  ///< Absolute tolerance, in the value's unit.
  double rtol = 1e-6;  ///< Relative tolerance.

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("atol", &atol)
                 .NonNegative()
                 .Doc("Absolute tolerance: a passes against golden b when abs(a - b) <= atol + "
                      "rtol abs(b)."));
    a->Visit(Field("rtol", &rtol).NonNegative().Doc("Relative tolerance."));
  }
};

/// The outcome of a comparison: `ok`, or the reasons it failed, each a readable line.
struct GoldenResult {
  bool ok = true;
  std::vector<std::string> failures;
};

}  // namespace ipsim::app
