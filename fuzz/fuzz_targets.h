#pragma once

/// @file
/// The entry points of the fuzz targets (fuzz/*_fuzzer.cc) and of their regression test
/// (tests/fuzz_regression_test.cc), so that a crashing input kept in fuzz/regressions/ is replayed
/// through exactly the code the fuzzer ran.
///
/// Each entry point returns normally when its input is accepted or rejected with the documented
/// error; anything else (another exception, a crash, a sanitizer report) is a bug in ipsim and
/// escapes, which the fuzzer reports as a crash and GoogleTest as a failure.

#include <cstdint>
#include <span>

namespace ipsim::fuzz {

/// Parses `bytes` as the scenario file scenarios/fuzz-input.yaml of the source tree (which does not
/// exist: only the folder matters, so that relative URDF and mesh names find the shipped files).
/// ipsim::app::ScenarioError is the documented rejection. An accepted scenario is written as
/// resolved YAML and parsed again, which must succeed (the resolved file loads as the same run).
/// Nothing here writes, renames or deletes a file: ParseScenario and ToResolvedYaml only read.
void ScenarioTarget(std::span<const std::uint8_t> bytes);

/// Reads `bytes` as an interaction log through sensors::LogReader (from an anonymous in-memory
/// file, so that nothing is written to disk) and plays what it read through robot::ReplayBackend.
/// Before that, the CRC-32 of every chunk whose declared length fits the input is recomputed, so
/// that mutations reach the record decoders instead of stopping at the checksum (the CRC check
/// itself is covered by tests/interaction_log_test.cc). sensors::LogFormatError (from the
/// constructor, or in the read result) and robot::BackendError (replay past the damage, or a
/// getter before a stream's first record) are the documented rejections.
void InteractionLogTarget(std::span<const std::uint8_t> bytes);

}  // namespace ipsim::fuzz
