#pragma once

/// @file
/// Number formatting shared by every human-readable output.

#include <string>

namespace ipsim::common {

/// The shortest decimal text that reads back as exactly `value` ("0.1", "1e-07", "nan", "inf").
std::string FormatShortest(double value);

}  // namespace ipsim::common
