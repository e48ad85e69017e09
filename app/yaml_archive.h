#pragma once

/// @file
/// The YAML archives of common/name_value.h: a strict reader (unknown keys, wrong types and
/// values outside a field's bounds are ScenarioErrors naming file:line:column and the key path)
/// and a writer that prints every field at full precision, so that what it writes reads back to
/// the same bits. Scenario files are read and written with these; see app/scenario.cc.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>

#include "app/scenario.h"
#include "common/name_value.h"
#include "world/articulated_object.h"

namespace ipsim::app {

/// `value` as the shortest text that reads back to the same double ("0.1", "1e-06").
std::string ShortestNumber(double value);

/// A node of a YAML document with the key path that leads to it, so that every error can name
/// file:line:column and the key.
class Cursor {
 public:
  /// `file` names the document in messages; it must outlive the cursor.
  Cursor(YAML::Node node, std::string path, const std::string* file)
      : node_(std::move(node)), path_(std::move(path)), file_(file) {}

  const std::string& path() const { return path_; }
  const YAML::Node& node() const { return node_; }
  const std::string& file() const { return *file_; }

  /// Throws ScenarioError at this node: "file:line:column: path: message".
  [[noreturn]] void Fail(const std::string& message) const;

  /// Requires a mapping whose keys are all in `allowed`; an unknown key is an error at the key.
  void ExpectMap(const std::vector<std::string>& allowed) const;

  bool Has(const std::string& key) const { return node_.IsMap() && node_[key]; }
  /// The value at `key`; a missing key is an error at this node.
  Cursor Child(const std::string& key) const;
  /// The items of a sequence, with paths "path[i]".
  std::vector<Cursor> Items() const;
  /// The entries of a mapping in file order.
  std::vector<std::pair<std::string, Cursor>> Entries() const;

  double Double() const;
  std::int64_t Integer() const;
  std::uint64_t Unsigned() const;
  std::string String() const;
  bool Bool() const;
  std::vector<double> Doubles() const;
  Eigen::Vector3d Vec3() const;
  double Positive() const;
  double NonNegative() const;

 private:
  std::string Join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  YAML::Node node_;
  std::string path_;
  const std::string* file_;
};

/// `{xyz: [m], rpy: [rad]}`, `{xyz, rpy_deg: [deg]}` or `{xyz, rotation: [[3], [3], [3]]}` (a
/// rotation matrix, rows; resolved scenarios use it where roll-pitch-yaw would not give back the
/// same bits).
common::Pose ReadPose(const Cursor& cursor);

/// Writes `X` as ReadPose() reads it back to the same bits.
void EmitPose(YAML::Emitter& out, const common::Pose& X);

/// Writes `values` as a flow sequence of ShortestNumber()s.
void EmitNumbers(YAML::Emitter& out, const double* values, std::size_t count);

namespace internal {
template <typename T>
struct IsStdVector : std::false_type {};
template <typename T>
struct IsStdVector<std::vector<T>> : std::true_type {};
template <typename T>
struct IsStdArray : std::false_type {};
template <typename T, std::size_t N>
struct IsStdArray<std::array<T, N>> : std::true_type {};
template <typename T>
constexpr bool kIsEigen = std::is_base_of_v<Eigen::MatrixBase<T>, T>;
}  // namespace internal

/// Reads the fields of a struct from one YAML mapping, strictly: Finish() rejects keys that no
/// field (and no Allow()) declared, then evaluates the struct's Checks. A key that is absent
/// leaves its field at the value it had (the struct's default).
class YamlReadArchive {
 public:
  /// Reads the mapping at `cursor` (an error if it is none); relative Path() fields are resolved
  /// against `base_dir`.
  YamlReadArchive(Cursor cursor, std::filesystem::path base_dir)
      : cursor_(std::move(cursor)), base_dir_(std::move(base_dir)) {
    if (!cursor_.node().IsMap()) cursor_.Fail("expected a mapping");
  }

  template <typename T>
  void Visit(const common::Field<T>& field) {
    known_.push_back(field.name());
    if (!cursor_.Has(field.name())) {
      if (field.required()) cursor_.Fail("missing required key '" + field.name() + "'");
      return;
    }
    const Cursor child = cursor_.Child(field.name());
    ReadValue(child, field, field.value());
  }

  template <typename Predicate>
  void Check(const char* key, Predicate ok, const char* message) {
    checks_.push_back({key, std::function<bool()>(ok), message});
  }

  /// Declares keys that the caller reads by hand from the same mapping.
  void Allow(const std::vector<std::string>& keys) {
    known_.insert(known_.end(), keys.begin(), keys.end());
  }

  /// Rejects unknown keys, then evaluates the deferred Checks (the error sits at the check's
  /// key when the mapping has it, else at the mapping). Throws ScenarioError.
  void Finish() const {
    cursor_.ExpectMap(known_);
    for (const DeferredCheck& check : checks_)
      if (!check.ok())
        (cursor_.Has(check.key) ? cursor_.Child(check.key) : cursor_).Fail(check.message);
  }

  const Cursor& cursor() const { return cursor_; }

 private:
  struct DeferredCheck {
    std::string key;
    std::function<bool()> ok;
    std::string message;
  };

  template <typename T>
  void ReadValue(const Cursor& child, const common::Field<T>& field, T* value) const {
    if constexpr (common::IsSerializable<T>::value) {
      ReadStruct(child, value);
    } else if constexpr (common::IsOptional<T>::value) {
      if (child.node().IsNull()) {
        value->reset();
        return;
      }
      if (!child.node().IsMap()) child.Fail("expected a mapping, or null for none");
      if (!value->has_value()) value->emplace();
      ReadStruct(child, &**value);
    } else {
      ReadLeaf(child, field, value);
      if (const std::string error = field.Violation(*value); !error.empty()) child.Fail(error);
    }
  }

  template <typename T>
  void ReadStruct(const Cursor& child, T* value) const {
    YamlReadArchive nested(child, base_dir_);
    value->Serialize(&nested);
    nested.Finish();
  }

  template <typename T>
  void ReadLeaf(const Cursor& child, const common::Field<T>& field, T* value) const {
    if constexpr (std::is_same_v<T, bool>) {
      *value = child.Bool();
    } else if constexpr (std::is_same_v<T, std::string>) {
      *value = child.String();
      if (field.path()) {
        std::filesystem::path path(*value);
        if (path.empty()) child.Fail("must name a file");
        if (path.is_relative()) path = base_dir_ / path;
        *value = path.lexically_normal().string();
      }
    } else if constexpr (std::is_enum_v<T>) {
      const std::string name = child.String();
      for (const auto& [choice_name, choice] : field.choices())
        if (choice_name == name) {
          *value = choice;
          return;
        }
      std::string names;
      for (const auto& choice : field.choices())
        names += (names.empty() ? "" : ", ") + choice.first;
      child.Fail("unknown " + field.noun() + " '" + name + "' (" + names + ")");
    } else if constexpr (std::is_same_v<T, std::uint64_t>) {
      *value = child.Unsigned();
    } else if constexpr (std::is_integral_v<T>) {
      const std::int64_t number = child.Integer();
      if (number < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
          number > static_cast<std::int64_t>(std::numeric_limits<T>::max()))
        child.Fail("integer out of range");
      *value = static_cast<T>(number);
    } else if constexpr (std::is_floating_point_v<T>) {
      *value = static_cast<T>(child.Double());
    } else if constexpr (std::is_same_v<T, common::Pose>) {
      *value = ReadPose(child);
    } else if constexpr (internal::kIsEigen<T>) {
      const std::vector<double> numbers = child.Doubles();
      if (T::SizeAtCompileTime != Eigen::Dynamic &&
          static_cast<Eigen::Index>(numbers.size()) != T::SizeAtCompileTime)
        child.Fail("expected " + std::to_string(T::SizeAtCompileTime) + " numbers, got " +
                   std::to_string(numbers.size()));
      value->resize(static_cast<Eigen::Index>(numbers.size()), 1);
      for (std::size_t i = 0; i < numbers.size(); ++i)
        (*value)(static_cast<Eigen::Index>(i)) = static_cast<typename T::Scalar>(numbers[i]);
    } else if constexpr (internal::IsStdVector<T>::value) {
      static_assert(std::is_same_v<typename T::value_type, double>, "numbers only");
      *value = child.Doubles();
    } else if constexpr (internal::IsStdArray<T>::value) {
      static_assert(std::is_same_v<typename T::value_type, double>, "numbers only");
      const std::vector<double> numbers = child.Doubles();
      if (numbers.size() != value->size())
        child.Fail("expected " + std::to_string(value->size()) + " numbers, got " +
                   std::to_string(numbers.size()));
      for (std::size_t i = 0; i < numbers.size(); ++i) (*value)[i] = numbers[i];
    } else {
      static_assert(std::is_void_v<T>, "YamlReadArchive cannot read this field type");
    }
  }

  Cursor cursor_;
  std::filesystem::path base_dir_;
  std::vector<std::string> known_;
  std::vector<DeferredCheck> checks_;
};

/// Reads the struct `config` from the mapping at `cursor` (see YamlReadArchive).
template <typename T>
void ReadConfig(const Cursor& cursor, const std::filesystem::path& base_dir, T* config) {
  YamlReadArchive archive(cursor, base_dir);
  config->Serialize(&archive);
  archive.Finish();
}

/// Writes the fields of a struct as key-value pairs into the mapping the emitter has open:
/// every field, nested structs as block mappings, absent optionals as null.
class YamlWriteArchive {
 public:
  explicit YamlWriteArchive(YAML::Emitter* out) : out_(out) {}

  template <typename T>
  void Visit(const common::Field<T>& field) {
    *out_ << YAML::Key << field.name() << YAML::Value;
    WriteValue(field, *field.value());
  }

  template <typename Predicate>
  void Check(const char*, Predicate, const char*) {}

 private:
  template <typename T>
  void WriteValue(const common::Field<T>& field, const T& value) {
    YAML::Emitter& out = *out_;
    if constexpr (common::IsSerializable<T>::value) {
      out << YAML::BeginMap;
      T copy = value;  // Serialize is non-const; the writer only reads.
      copy.Serialize(this);
      out << YAML::EndMap;
    } else if constexpr (common::IsOptional<T>::value) {
      if (!value) {
        out << YAML::Null;
      } else {
        out << YAML::BeginMap;
        typename T::value_type copy = *value;
        copy.Serialize(this);
        out << YAML::EndMap;
      }
    } else if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, std::string>) {
      out << value;
    } else if constexpr (std::is_enum_v<T>) {
      out << field.ChoiceName(value);
    } else if constexpr (std::is_integral_v<T>) {
      out << value;
    } else if constexpr (std::is_floating_point_v<T>) {
      out << ShortestNumber(value);
    } else if constexpr (std::is_same_v<T, common::Pose>) {
      EmitPose(out, value);
    } else if constexpr (internal::kIsEigen<T>) {
      const Eigen::VectorXd numbers = value.template cast<double>();
      EmitNumbers(out, numbers.data(), static_cast<std::size_t>(numbers.size()));
    } else {
      EmitNumbers(out, value.data(), value.size());
    }
  }

  YAML::Emitter* out_;
};

/// Writes `config` as a block mapping (see YamlWriteArchive).
template <typename T>
void EmitConfig(YAML::Emitter& out, T config) {
  out << YAML::BeginMap;
  YamlWriteArchive archive(&out);
  config.Serialize(&archive);
  out << YAML::EndMap;
}

}  // namespace ipsim::app
