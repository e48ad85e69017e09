#include "estimator/track_io.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace ipsim::estimator {

namespace {

// Parses one field as a finite double, or says why not.
bool ParseNumber(const std::string& field, double* value, std::string* why) {
  errno = 0;
  char* end = nullptr;
  *value = std::strtod(field.c_str(), &end);
  if (end == field.c_str() || *end != '\0') {
    *why = "'" + field + "' is not a number";
    return false;
  }
  if (!std::isfinite(*value)) {
    *why = "'" + field + "' is not a finite number";
    return false;
  }
  return true;
}

}  // namespace

std::vector<JointMeasurement> ReadTrack(std::istream& in, const std::string& source_name,
                                        double period) {
  std::vector<JointMeasurement> track;
  std::string line;
  int line_number = 0;
  size_t form = 0;  // fields per sample, fixed by the first one
  const auto fail = [&](const std::string& message) {
    throw TrackFormatError(source_name + ":" + std::to_string(line_number) + ": " + message);
  };
  while (std::getline(in, line)) {
    ++line_number;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream fields_in(line);
    std::vector<std::string> fields;
    for (std::string f; fields_in >> f;) fields.push_back(f);
    if (fields.empty()) continue;
    if (fields.size() != 3 && fields.size() != 7)
      fail("expected 3 fields (x y z) or 7 (x y z qx qy qz qw), found " +
           std::to_string(fields.size()));
    if (form == 0) form = fields.size();
    if (fields.size() != form)
      fail("expected " + std::to_string(form) + " fields like the first sample, found " +
           std::to_string(fields.size()));
    double v[7];
    std::string why;
    for (size_t i = 0; i < fields.size(); ++i)
      if (!ParseNumber(fields[i], &v[i], &why)) fail(why);
    JointMeasurement m;
    m.time = static_cast<double>(track.size()) * period;
    m.p_AB = Eigen::Vector3d(v[0], v[1], v[2]);
    if (form == 7) {
      const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
      if (std::abs(q.norm() - 1.0) > 1e-2)
        fail("quaternion (qx qy qz qw) has norm " + std::to_string(q.norm()) + ", expected 1");
      m.R_AB = q.normalized();
    }
    track.push_back(m);
  }
  if (in.bad()) fail("read error");
  if (track.empty()) {
    line_number = std::max(line_number, 1);
    fail("no samples in the track");
  }
  return track;
}

double EstimatePositionNoise(const std::vector<JointMeasurement>& track) {
  if (track.size() < 3) return 0.0;
  std::vector<double> abs_second_differences;
  abs_second_differences.reserve(3 * (track.size() - 2));
  for (size_t i = 2; i < track.size(); ++i) {
    const Eigen::Vector3d d = track[i].p_AB - 2.0 * track[i - 1].p_AB + track[i - 2].p_AB;
    for (int k = 0; k < 3; ++k) abs_second_differences.push_back(std::abs(d(k)));
  }
  const auto mid = abs_second_differences.begin() + abs_second_differences.size() / 2;
  std::nth_element(abs_second_differences.begin(), mid, abs_second_differences.end());
  // median |N(0, 6σ²)| = 0.6745 √6 σ.
  return *mid / (0.6744897501960817 * std::sqrt(6.0));
}

}  // namespace ipsim::estimator
