#pragma once

/// @file
/// Fields of configuration structs, declared once: name, unit, documentation and the values a
/// field may take. A struct lists its fields in one member,
///
///   template <typename Archive>
///   void Serialize(Archive* a) {
///     a->Visit(Field("segment_length", &segment_length).Unit("m").Doc("...").Positive());
///     a->Check("joint_lower", [this] { return joint_lower < joint_upper; },
///              "must lie below joint_upper");
///   }
///
/// and every archive (a YAML reader, a writer, a documentation table, ValidateArchive below)
/// visits that one list, so that loading, writing, documenting and validating cannot disagree.
/// An archive provides `template <typename T> void Visit(const Field<T>&)` and
/// `template <typename Predicate> void Check(const char* key, Predicate ok, const char* message)`;
/// Check states a condition across fields that an archive evaluates once all fields hold their
/// values (a reader after reading the whole mapping).
///
/// This header depends on the standard library only (C++17, since the Simbody translation units
/// that include configuration structs are built as C++17).

#include <cmath>
#include <cstddef>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace ipsim::common {

/// One field of a configuration struct: its key, a pointer to its value, and what is known about
/// it. Built by chaining, e.g. `Field("mass", &mass).Unit("kg").Doc("...").Positive()`.
///
/// Bounds apply to numbers and, element by element, to vectors of numbers (anything with size()
/// and operator[]).
template <typename T>
class Field {
 public:
  /// The field named `name` (a YAML key: lower case with underscores) stored at `*value`.
  Field(const char* name, T* value) : name_(name), value_(value) {}

  /// The unit of the value (e.g. "m", "N m/rad"); empty for dimensionless values.
  Field& Unit(const char* unit) {
    unit_ = unit;
    return *this;
  }
  /// One sentence or a few on what the field means and why it has its default.
  Field& Doc(const char* doc) {
    doc_ = doc;
    return *this;
  }
  /// The value (every element) must be > 0.
  Field& Positive() { return Lower(0.0, true); }
  /// The value (every element) must be >= 0.
  Field& NonNegative() { return Lower(0.0, false); }
  /// The value (every element) must be >= `lower`.
  Field& AtLeast(double lower) { return Lower(lower, false); }
  /// The value (every element) must be <= `upper`.
  Field& AtMost(double upper) { return Upper(upper, false); }
  /// The value (every element) must be < `upper`.
  Field& Below(double upper) { return Upper(upper, true); }
  /// The value (every element) must lie in [lower, upper].
  Field& InRange(double lower, double upper) { return Lower(lower, false).Upper(upper, false); }
  /// The value (every element) must be finite; implied by every bound.
  Field& Finite() {
    finite_ = true;
    return *this;
  }
  /// A vector value must have exactly `size` elements.
  Field& Size(std::size_t size) {
    size_ = size;
    return *this;
  }
  /// The key must be given (a reader fails without it).
  Field& Required() {
    required_ = true;
    return *this;
  }
  /// The value is a file or folder name; a reader resolves a relative one against the folder of
  /// the file it reads.
  Field& Path() {
    path_ = true;
    return *this;
  }
  /// The names of an enumeration's values as they appear in files; `noun` names what the value
  /// is in messages ("unknown integrator 'euler'"), the field's name when empty.
  Field& Choices(std::vector<std::pair<std::string, T>> choices, const char* noun = "") {
    choices_ = std::move(choices);
    noun_ = noun;
    return *this;
  }

  const std::string& name() const { return name_; }
  T* value() const { return value_; }
  const std::string& unit() const { return unit_; }
  const std::string& doc() const { return doc_; }
  bool required() const { return required_; }
  bool path() const { return path_; }
  const std::vector<std::pair<std::string, T>>& choices() const { return choices_; }
  /// What the value is called in messages about an unknown choice.
  const std::string& noun() const { return noun_.empty() ? name_ : noun_; }

  /// The name of `value` among the choices, or "" if it has none.
  std::string ChoiceName(const T& value) const {
    for (const auto& [name, choice] : choices_)
      if (choice == value) return name;
    return "";
  }

  /// The bounds as a reader would state them, e.g. "> 0", "in [0, 1]", "size 7"; "" for none.
  std::string Requirement() const {
    std::string text;
    if (has_lower_ && has_upper_ && !lower_open_ && !upper_open_) {
      text = "in [" + Number(lower_) + ", " + Number(upper_) + "]";
    } else {
      if (has_lower_) text = (lower_open_ ? "> " : ">= ") + Number(lower_);
      if (has_upper_)
        text +=
            (text.empty() ? "" : ", ") + std::string(upper_open_ ? "< " : "<= ") + Number(upper_);
    }
    if (size_) text += (text.empty() ? "" : ", ") + std::string("size ") + std::to_string(*size_);
    return text;
  }

  /// "" if `candidate` satisfies the bounds, else why not, e.g. "must be positive (-2)" or
  /// "[1] must be positive (0)". A non-finite number never satisfies a bound.
  std::string Violation(const T& candidate) const {
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      return NumberViolation(static_cast<double>(candidate));
    } else if constexpr (IsNumberSequence<T>::value && !std::is_same_v<T, std::string>) {
      const auto count = static_cast<std::size_t>(candidate.size());
      if (size_ && count != *size_)
        return "needs " + std::to_string(*size_) + " numbers, got " + std::to_string(count);
      for (std::size_t i = 0; i < count; ++i) {
        const std::string error =
            NumberViolation(static_cast<double>(candidate[static_cast<Index<T>>(i)]));
        if (!error.empty()) return "[" + std::to_string(i) + "] " + error;
      }
      return "";
    } else {
      return "";
    }
  }

 private:
  // Whether T is a sequence of numbers: std::vector<double>, std::array, Eigen vectors.
  template <typename U, typename = void>
  struct IsNumberSequence : std::false_type {};
  template <typename U>
  struct IsNumberSequence<U, std::void_t<decltype(std::declval<const U&>().size()),
                                         decltype(std::declval<const U&>()[0])>>
      : std::is_arithmetic<std::decay_t<decltype(std::declval<const U&>()[0])>> {};
  template <typename U>
  using Index = decltype(std::declval<const U&>().size());

  Field& Lower(double lower, bool open) {
    has_lower_ = true;
    lower_ = lower;
    lower_open_ = open;
    return *this;
  }
  Field& Upper(double upper, bool open) {
    has_upper_ = true;
    upper_ = upper;
    upper_open_ = open;
    return *this;
  }

  static std::string Number(double value) {
    std::ostringstream out;
    out << value;
    return out.str();
  }

  std::string NumberViolation(double value) const {
    if ((finite_ || has_lower_ || has_upper_) && !std::isfinite(value))
      return "must be finite (" + Number(value) + ")";
    if (has_lower_ && (lower_open_ ? !(value > lower_) : !(value >= lower_))) {
      if (lower_ == 0.0 && !has_upper_)
        return std::string(lower_open_ ? "must be positive" : "must not be negative") + " (" +
               Number(value) + ")";
      return "must be " + Requirement() + " (" + Number(value) + ")";
    }
    if (has_upper_ && (upper_open_ ? !(value < upper_) : !(value <= upper_)))
      return "must be " + Requirement() + " (" + Number(value) + ")";
    return "";
  }

  std::string name_;
  T* value_;
  std::string unit_;
  std::string doc_;
  bool has_lower_ = false;
  bool lower_open_ = false;
  double lower_ = 0.0;
  bool has_upper_ = false;
  bool upper_open_ = false;
  double upper_ = 0.0;
  std::optional<std::size_t> size_;
  std::vector<std::pair<std::string, T>> choices_;
  std::string noun_;
  bool required_ = false;
  bool path_ = false;
  bool finite_ = false;
};

namespace internal {

// An archive with the interface's signatures only, to detect Serialize members.
struct ProbeArchive {
  template <typename T>
  void Visit(const Field<T>&);
  template <typename Predicate>
  void Check(const char*, Predicate, const char*);
};

}  // namespace internal

/// Whether T declares its fields with a `template <typename Archive> void Serialize(Archive*)`.
template <typename T, typename = void>
struct IsSerializable : std::false_type {};
template <typename T>
struct IsSerializable<
    T, std::void_t<decltype(std::declval<T&>().Serialize(std::declval<internal::ProbeArchive*>()))>>
    : std::true_type {};

/// Whether T is a std::optional.
template <typename T>
struct IsOptional : std::false_type {};
template <typename T>
struct IsOptional<std::optional<T>> : std::true_type {};

/// An archive that checks every field's bounds and every Check of a struct, recursively through
/// nested and optional (present) structs, and keeps the first violation as "key.path: message".
class ValidateArchive {
 public:
  /// `prefix` is the key path of the struct being checked ("" at the top).
  explicit ValidateArchive(std::string prefix = "") : prefix_(std::move(prefix)) {}

  template <typename T>
  void Visit(const Field<T>& field) {
    if (error_.empty()) VisitValue(field.name(), field, *field.value());
  }

  template <typename Predicate>
  void Check(const char* key, Predicate ok, const char* message) {
    if (error_.empty() && !ok()) error_ = Join(key) + ": " + message;
  }

  /// "" if everything visited so far is valid, else the first violation.
  const std::string& error() const { return error_; }

 private:
  std::string Join(const std::string& key) const {
    return prefix_.empty() ? key : prefix_ + "." + key;
  }

  template <typename T>
  void VisitValue(const std::string& name, const Field<T>& field, T& value) {
    if constexpr (IsSerializable<T>::value) {
      ValidateArchive nested(Join(name));
      value.Serialize(&nested);
      error_ = nested.error_;
    } else if constexpr (IsOptional<T>::value) {
      if (value.has_value()) {
        using Inner = typename T::value_type;
        Field<Inner> inner(field.name().c_str(), &*value);
        VisitValue(name, inner, *value);
      }
    } else {
      const std::string violation = field.Violation(value);
      if (!violation.empty()) error_ = Join(name) + ": " + violation;
    }
  }

  std::string prefix_;
  std::string error_;
};

/// Checks every field of `config` (a struct with Serialize) against its declaration; returns ""
/// or the first violation as "key.path: message". The struct is copied, since Serialize is a
/// non-const member that archives which read also use.
template <typename T>
std::string ValidateFields(const T& config) {
  T copy = config;
  ValidateArchive archive;
  copy.Serialize(&archive);
  return archive.error();
}

}  // namespace ipsim::common
