#include "app/schema_docs.h"

#include <stdexcept>
#include <type_traits>
#include <vector>

#include "app/scenario.h"
#include "app/yaml_archive.h"

namespace ipsim::app {
namespace {

/// One row of a key table.
struct Row {
  std::string key, type, unit, default_value, doc;
};

/// The table of one struct, at the key path where it sits in a scenario.
struct Table {
  std::string path;
  std::vector<Row> rows;
  std::vector<std::string> notes;  // The struct's Checks.
};

std::string Numbers(const double* values, std::size_t count) {
  std::string text = "[";
  for (std::size_t i = 0; i < count; ++i) text += (i ? ", " : "") + ShortestNumber(values[i]);
  return text + "]";
}

/// An archive that describes fields instead of reading or writing them. Nested structs get a
/// table of their own, appended after their parent's.
class DocArchive {
 public:
  DocArchive(std::string path, std::vector<Table>* tables)
      : tables_(tables), index_(tables->size()) {
    tables->push_back({std::move(path), {}, {}});
  }

  template <typename T>
  void Visit(const common::Field<T>& field) {
    const std::string path = Join(field.name());
    Row row{field.name(), TypeName(field), field.unit(), "", field.doc()};
    const std::string requirement = field.Requirement();
    if (!requirement.empty()) row.type += ", " + requirement;
    if constexpr (common::IsSerializable<T>::value) {
      row.default_value = "see `" + path + "`";
      tables_->at(index_).rows.push_back(row);
      T copy = *field.value();
      DocArchive nested(path, tables_);
      copy.Serialize(&nested);
    } else if constexpr (common::IsOptional<T>::value) {
      row.default_value = field.value()->has_value() ? "see `" + path + "`" : "null";
      tables_->at(index_).rows.push_back(row);
      typename T::value_type copy = field.value()->value_or(typename T::value_type{});
      DocArchive nested(path, tables_);
      copy.Serialize(&nested);
    } else {
      row.default_value = field.required() ? "required" : Default(field, *field.value());
      tables_->at(index_).rows.push_back(row);
    }
  }

  template <typename Predicate>
  void Check(const char* key, Predicate, const char* message) {
    tables_->at(index_).notes.push_back("`" + std::string(key) + "` " + message + ".");
  }

 private:
  std::string Join(const std::string& key) const {
    const std::string& path = tables_->at(index_).path;
    return path.empty() ? key : path + "." + key;
  }

  template <typename T>
  static std::string TypeName(const common::Field<T>& field) {
    if constexpr (common::IsSerializable<T>::value) {
      return "mapping";
    } else if constexpr (common::IsOptional<T>::value) {
      return "mapping or null";
    } else if constexpr (std::is_same_v<T, bool>) {
      return "bool";
    } else if constexpr (std::is_same_v<T, std::string>) {
      return field.path() ? "file" : "string";
    } else if constexpr (std::is_enum_v<T>) {
      std::string names;
      for (const auto& choice : field.choices())
        names += (names.empty() ? "" : ", ") + std::string("`") + choice.first + "`";
      return "one of " + names;
    } else if constexpr (std::is_integral_v<T>) {
      return "integer";
    } else if constexpr (std::is_floating_point_v<T>) {
      return "number";
    } else if constexpr (std::is_same_v<T, common::Pose>) {
      return "pose";
    } else if constexpr (internal::kIsEigen<T>) {
      if constexpr (T::SizeAtCompileTime == Eigen::Dynamic) {
        return "[numbers]";
      } else {
        return "[" + std::to_string(T::SizeAtCompileTime) + " numbers]";
      }
    } else if constexpr (internal::IsStdArray<T>::value) {
      return "[" + std::to_string(std::tuple_size_v<T>) + " numbers]";
    } else {
      return "[numbers]";
    }
  }

  template <typename T>
  static std::string Default(const common::Field<T>& field, const T& value) {
    if constexpr (std::is_same_v<T, bool>) {
      return value ? "true" : "false";
    } else if constexpr (std::is_same_v<T, std::string>) {
      return value.empty() ? "\"\"" : "`" + value + "`";
    } else if constexpr (std::is_enum_v<T>) {
      return "`" + field.ChoiceName(value) + "`";
    } else if constexpr (std::is_integral_v<T>) {
      return std::to_string(value);
    } else if constexpr (std::is_floating_point_v<T>) {
      return ShortestNumber(value);
    } else if constexpr (std::is_same_v<T, common::Pose>) {
      if (value.R == Eigen::Matrix3d::Identity() && value.p.isZero(0.0)) return "identity";
      const Eigen::Vector3d rpy = value.rpy();
      return "{xyz: " + Numbers(value.p.data(), 3) + ", rpy: " + Numbers(rpy.data(), 3) + "}";
    } else if constexpr (internal::kIsEigen<T>) {
      const Eigen::VectorXd numbers = value.template cast<double>();
      return Numbers(numbers.data(), static_cast<std::size_t>(numbers.size()));
    } else {
      return Numbers(value.data(), value.size());
    }
  }

  std::vector<Table>* tables_;
  std::size_t index_;
};

template <typename T>
void Describe(const std::string& path, T config, std::vector<Table>* tables) {
  DocArchive archive(path, tables);
  config.Serialize(&archive);
}

std::string Markdown(const std::vector<Table>& tables) {
  std::string text;
  for (const Table& table : tables) {
    text += "\n#### `" + table.path + "`\n\n";
    text += "| key | type | unit | default | meaning |\n| --- | --- | --- | --- | --- |\n";
    for (const Row& row : table.rows)
      text += "| `" + row.key + "` | " + row.type + " | " + row.unit + " | " + row.default_value +
              " | " + row.doc + " |\n";
    for (const std::string& note : table.notes) text += "\nConstraint: " + note + "\n";
  }
  return text;
}

}  // namespace

std::string SchemaDocsMarkdown() {
  std::vector<Table> tables;
  Describe("world.robot", robot::SimRobotDescription{}, &tables);
  Describe("world.camera", robot::SimCamera{}, &tables);
  Describe("world.object.links[].shapes[].appearance", world::ShapeAppearance{}, &tables);
  Describe("action", RobotAction{}, &tables);
  Describe("simulation", world::SimulationSettings{}, &tables);
  Describe("estimator", estimator::EstimatorOptions{}, &tables);
  Describe("select", SelectSettings{}, &tables);
  Describe("outputs", OutputSettings{}, &tables);
  Describe("golden", GoldenSettings{}, &tables);
  return Markdown(tables);
}

std::string GeneratedPart(const std::string& document) {
  const std::size_t begin = document.find(kSchemaDocsBegin);
  const std::size_t end = document.find(kSchemaDocsEnd);
  if (begin == std::string::npos || end == std::string::npos || end < begin) return "";
  const std::size_t start = document.find('\n', begin);
  if (start == std::string::npos || start + 1 > end) return "";
  return document.substr(start + 1, end - start - 1);
}

std::string WithSchemaDocs(const std::string& document) {
  const std::size_t begin = document.find(kSchemaDocsBegin);
  const std::size_t end = document.find(kSchemaDocsEnd);
  if (begin == std::string::npos || end == std::string::npos || end < begin)
    throw std::invalid_argument(std::string("the document has no '") + kSchemaDocsBegin +
                                "' ... '" + kSchemaDocsEnd + "' lines");
  const std::size_t start = document.find('\n', begin) + 1;
  return document.substr(0, start) + SchemaDocsMarkdown() + "\n" + document.substr(end);
}

}  // namespace ipsim::app
