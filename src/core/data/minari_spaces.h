#pragma once
// Gymnasium Box spaces as Minari 0.5's minari/serialization.py writes them into metadata.json: a JSON string
// made by Python's json.dumps({"type": "Box", "dtype", "shape", "low": low.tolist(), "high": ...}). Python
// writes an infinite bound as Infinity / -Infinity (not JSON, but what json.loads reads back), which a JSON
// library cannot produce or parse: the text is built and read here.

#include <string>
#include <vector>

namespace corimp::minari {

/// Python's repr() of `value` (shortest round trip; "1.0", "1e-05", "1e+16", "Infinity", "-Infinity").
std::string pythonFloat(double value);

/// The serialised float32 Box of `dims` entries; empty `low` / `high` = unbounded (-inf, inf).
std::string serializeBox(std::size_t dims, const std::vector<float>& low, const std::vector<float>& high);

/// The one-dimensional size of the Box `text` (the value of `key` in `source`); Error naming both for
/// another space type or shape.
std::size_t boxSize(const std::string& text, const std::string& source, const std::string& key);

}  // namespace corimp::minari
