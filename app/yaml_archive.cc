#include "app/yaml_archive.h"

#include <charconv>
#include <cmath>
#include <sstream>

namespace ipsim::app {

std::string ShortestNumber(double value) {
  char buffer[32];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

namespace {

std::string Num(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

}  // namespace

void Cursor::Fail(const std::string& message) const {
  const YAML::Mark mark = node_.Mark();
  throw ScenarioError(*file_, mark.line + 1, mark.column + 1, path_, message);
}

void Cursor::ExpectMap(const std::vector<std::string>& allowed) const {
  if (!node_.IsMap()) Fail("expected a mapping");
  for (const auto& entry : node_) {
    const std::string key = entry.first.as<std::string>();
    bool known = false;
    for (const std::string& name : allowed) known = known || name == key;
    if (!known) {
      std::string names;
      for (const std::string& name : allowed) names += (names.empty() ? "" : ", ") + name;
      const YAML::Mark mark = entry.first.Mark();
      throw ScenarioError(*file_, mark.line + 1, mark.column + 1, Join(key),
                          "unknown key (known: " + names + ")");
    }
  }
}

Cursor Cursor::Child(const std::string& key) const {
  if (!Has(key)) Fail("missing required key '" + key + "'");
  return Cursor(node_[key], Join(key), file_);
}

std::vector<Cursor> Cursor::Items() const {
  if (!node_.IsSequence()) Fail("expected a sequence");
  std::vector<Cursor> items;
  for (size_t i = 0; i < node_.size(); ++i)
    items.emplace_back(node_[i], path_ + "[" + std::to_string(i) + "]", file_);
  return items;
}

std::vector<std::pair<std::string, Cursor>> Cursor::Entries() const {
  if (!node_.IsMap()) Fail("expected a mapping");
  std::vector<std::pair<std::string, Cursor>> entries;
  for (const auto& entry : node_) {
    const std::string key = entry.first.as<std::string>();
    entries.emplace_back(key, Cursor(entry.second, Join(key), file_));
  }
  return entries;
}

double Cursor::Double() const {
  if (!node_.IsScalar()) Fail("expected a number");
  double value = 0.0;
  if (!YAML::convert<double>::decode(node_, value) || !std::isfinite(value))
    Fail("expected a finite number, got '" + node_.Scalar() + "'");
  return value;
}

std::int64_t Cursor::Integer() const {
  if (!node_.IsScalar()) Fail("expected an integer");
  std::int64_t value = 0;
  if (!YAML::convert<std::int64_t>::decode(node_, value))
    Fail("expected an integer, got '" + node_.Scalar() + "'");
  return value;
}

std::uint64_t Cursor::Unsigned() const {
  if (!node_.IsScalar()) Fail("expected an integer");
  std::uint64_t value = 0;
  // yaml-cpp would wrap "-1" around to 2^64 - 1.
  if (node_.Scalar().find('-') != std::string::npos ||
      !YAML::convert<std::uint64_t>::decode(node_, value))
    Fail("expected an integer >= 0, got '" + node_.Scalar() + "'");
  return value;
}

std::string Cursor::String() const {
  if (!node_.IsScalar()) Fail("expected a string");
  return node_.Scalar();
}

bool Cursor::Bool() const {
  bool value = false;
  if (!node_.IsScalar() || !YAML::convert<bool>::decode(node_, value))
    Fail("expected true or false");
  return value;
}

std::vector<double> Cursor::Doubles() const {
  std::vector<double> values;
  for (const Cursor& item : Items()) values.push_back(item.Double());
  return values;
}

Eigen::Vector3d Cursor::Vec3() const {
  const std::vector<double> values = Doubles();
  if (values.size() != 3) Fail("expected 3 numbers, got " + std::to_string(values.size()));
  return {values[0], values[1], values[2]};
}

double Cursor::Positive() const {
  const double value = Double();
  if (!(value > 0.0)) Fail("must be positive (" + Num(value) + ")");
  return value;
}

double Cursor::NonNegative() const {
  const double value = Double();
  if (value < 0.0) Fail("must not be negative (" + Num(value) + ")");
  return value;
}

common::Pose ReadPose(const Cursor& cursor) {
  cursor.ExpectMap({"xyz", "rpy", "rpy_deg", "rotation"});
  if (cursor.Has("rpy") + cursor.Has("rpy_deg") + cursor.Has("rotation") > 1)
    cursor.Fail("give one of rpy, rpy_deg or rotation");
  const Eigen::Vector3d xyz =
      cursor.Has("xyz") ? cursor.Child("xyz").Vec3() : Eigen::Vector3d::Zero();
  if (cursor.Has("rotation")) {
    const Cursor rotation = cursor.Child("rotation");
    const std::vector<Cursor> rows = rotation.Items();
    if (rows.size() != 3) rotation.Fail("expected 3 rows of 3 numbers");
    common::Pose X;
    X.p = xyz;
    for (int r = 0; r < 3; ++r) X.R.row(r) = rows[r].Vec3().transpose();
    if ((X.R.transpose() * X.R - Eigen::Matrix3d::Identity()).norm() > 1e-9 ||
        X.R.determinant() < 0.0)
      rotation.Fail("not a rotation matrix (orthonormal, determinant +1)");
    return X;
  }
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  if (cursor.Has("rpy")) rpy = cursor.Child("rpy").Vec3();
  if (cursor.Has("rpy_deg")) rpy = cursor.Child("rpy_deg").Vec3() * (M_PI / 180.0);
  return common::Pose::FromXyzRpy(xyz, rpy);
}

void EmitNumbers(YAML::Emitter& out, const double* values, std::size_t count) {
  out << YAML::Flow << YAML::BeginSeq;
  for (std::size_t i = 0; i < count; ++i) out << ShortestNumber(values[i]);
  out << YAML::EndSeq;
}

void EmitPose(YAML::Emitter& out, const common::Pose& X) {
  out << YAML::Flow << YAML::BeginMap << YAML::Key << "xyz" << YAML::Value;
  EmitNumbers(out, X.p.data(), 3);
  const Eigen::Vector3d rpy = X.rpy();
  if (common::Pose::FromXyzRpy(X.p, rpy).R == X.R) {
    out << YAML::Key << "rpy" << YAML::Value;
    EmitNumbers(out, rpy.data(), 3);
  } else {
    // Roll-pitch-yaw would not give back the same bits: loading must repeat the run exactly.
    out << YAML::Key << "rotation" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int r = 0; r < 3; ++r) {
      const Eigen::Vector3d row = X.R.row(r).transpose();
      EmitNumbers(out, row.data(), 3);
    }
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
}

}  // namespace ipsim::app
