#pragma once

/// @file
/// A recorded episode (the estimator's input with its ground truth) as a gzip-compressed file, so
/// that benchmarks compare estimator options on the same frames without simulating and rendering
/// them again. The format is private to this build: a file of another format version, or damaged,
/// reads as absent and is recorded anew.

#include <filesystem>
#include <optional>

#include "app/estimate.h"

namespace ipsim::app {

/// Writes `recording` to `path` (replacing it, through a temporary file so that an interrupted
/// write leaves no partial recording). Throws std::runtime_error naming the path on an I/O error.
void WriteRecordedEpisode(const std::filesystem::path& path, const RecordedEpisode& recording);

/// The recording at `path`, or nothing if there is none, it is of another format version, or it
/// is damaged.
std::optional<RecordedEpisode> ReadRecordedEpisode(const std::filesystem::path& path);

}  // namespace ipsim::app
