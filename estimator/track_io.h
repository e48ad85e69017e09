#pragma once

/// @file
/// Reading the track of a moving part from a text file, the input of `ipsim estimate-joint`.

#include <istream>
#include <stdexcept>
#include <string>
#include <vector>

#include "estimator/joint_measurement.h"

namespace ipsim::estimator {

/// A track file that cannot be parsed; what() is "source:line: message".
class TrackFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses a track: lines of `x y z` (metres) or `x y z qx qy qz qw` (a unit quaternion),
/// whitespace separated, one form throughout; '#' starts a comment, blank lines are skipped.
/// The files carry no times: the i-th sample (from 0) gets time i * `period`. The measurements
/// keep JointMeasurement's default sigmas. Throws TrackFormatError naming `source_name`:line on
/// a line with the wrong number of fields, a field that is not a number, a NaN or infinite
/// value, a quaternion far from unit length, or a change of form; and on a track without
/// samples.
std::vector<JointMeasurement> ReadTrack(std::istream& in, const std::string& source_name,
                                        double period = 1.0 / 30);

/// A robust estimate of the standard deviation of the position noise of a track (m per
/// coordinate): the median absolute second difference of the samples, scaled to a standard
/// deviation for white noise (a second difference of white noise has variance 6σ²), so that
/// smooth motion contributes little. 0 for fewer than three samples.
double EstimatePositionNoise(const std::vector<JointMeasurement>& track);

}  // namespace ipsim::estimator
