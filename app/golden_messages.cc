#include "app/golden_messages.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace ipsim::app::golden_internal {

namespace fs = std::filesystem;

std::string FormatShortest(double value) {
  char buffer[64];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

std::string FormatMagnitude(double value) {
  char buffer[64];
  const std::to_chars_result result =
      std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::scientific, 1);
  return std::string(buffer, result.ptr);
}

std::string Truncate(std::string text) {
  if (text.size() > kMaxQuotedLength) text = text.substr(0, kMaxQuotedLength - 3) + "...";
  return text;
}

double ToleranceRatio(double actual, double golden, const Tolerance& tol) {
  const bool actual_nan = std::isnan(actual);
  const bool golden_nan = std::isnan(golden);
  if (actual_nan || golden_nan)
    return actual_nan && golden_nan ? 0.0 : std::numeric_limits<double>::infinity();
  if (actual == golden) return 0.0;
  const double difference = std::abs(actual - golden);
  const double allowed = tol.atol + tol.rtol * std::abs(golden);
  if (!(allowed > 0)) return std::numeric_limits<double>::infinity();
  return difference / allowed;
}

bool WithinTolerance(double actual, double golden, const Tolerance& tol) {
  return ToleranceRatio(actual, golden, tol) <= 1.0;
}

std::string DescribeNumericMismatch(double actual, double golden, const Tolerance& tol) {
  std::string text = FormatShortest(actual) + " vs golden " + FormatShortest(golden);
  if (!std::isnan(actual) && !std::isnan(golden)) {
    text += " (|diff| " + FormatMagnitude(std::abs(actual - golden)) + " > tol " +
            FormatMagnitude(tol.atol + tol.rtol * std::abs(golden)) + ")";
  }
  return text;
}

std::string ReadWholeFile(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error("cannot open " + path.string());
  std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (file.bad()) throw std::runtime_error("cannot read " + path.string());
  return text;
}

nlohmann::json ReadJsonFile(const fs::path& path) {
  const std::string text = ReadWholeFile(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(path.string() + ": not valid JSON: " + e.what());
  }
}

}  // namespace ipsim::app::golden_internal
