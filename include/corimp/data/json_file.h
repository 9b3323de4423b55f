#pragma once
// The one JSON file writer: summaries, status and results files, learning curves. Through
// writeFileAtomically, so a reader never sees half a file.

#include <string>

#include <nlohmann/json.hpp>

namespace corimp {

/// Writes `json` to `path` atomically, `indent` spaces per level, with a final newline; Error naming
/// `path` if it cannot be written.
void writeJsonFile(const std::string& path, const nlohmann::json& json, int indent = 2);

}  // namespace corimp
