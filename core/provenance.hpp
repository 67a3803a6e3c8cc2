#pragma once
// How an output was made: tool version, git revision, library versions, host, time.
// Every output file carries this record (README, "Outputs").
#include <nlohmann/json.hpp>
#include <string>

namespace sfs {

/// "0.1.0 (git abc123def456)".
[[nodiscard]] std::string version_string();
/// Tool, git revision, compiler, HDF5 version, host name and the current UTC time.
/// Stages add their own entries (seed, VTK version, ...).
[[nodiscard]] nlohmann::json provenance();
/// Current UTC time as ISO 8601 ("2026-12-13T16:10:00Z").
[[nodiscard]] std::string utc_now();

}  // namespace sfs
