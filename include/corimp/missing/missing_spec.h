#pragma once
// How action channels go missing: the paper's protocol and the patterns real actuator links show.

#include <cstdint>
#include <string>
#include <vector>

namespace corimp {

/// \brief The shape of missingness over rows.
enum class MissingPattern {
  Block,  ///< paper: each row loses all chosen dims together with probability `rate`
  Entry,  ///< each chosen (row, dim) entry is lost independently with probability `rate`
  Burst,  ///< each chosen dim drops for runs of consecutive rows (mean length `mean_burst`), `rate` of the time
};

/// Parses "block" | "entry" | "burst"; throws Error otherwise.
MissingPattern parseMissingPattern(const std::string& text);
std::string toString(MissingPattern pattern);

/// \brief A reproducible recipe for a missing-data mask; stored in the dataset's metadata.
struct MissingSpec {
  MissingPattern pattern = MissingPattern::Block;
  int dim_count = 0;          ///< c: how many dims to drop, chosen once from `seed` (used if dim_list is empty)
  std::vector<int> dim_list;  ///< the dims to drop, given explicitly
  double rate = 0.5;          ///< p: probability a chosen entry is missing (the long-run fraction for bursts)
  double mean_burst = 10.0;   ///< burst pattern: mean length of a drop-out, in rows
  std::uint64_t seed = 0;

  /// Throws Error unless the spec is usable for `action_dim` action dims.
  void validate(int action_dim) const;
  /// The dims this spec drops for `action_dim` dims, ascending (dim_list, or c chosen from the seed).
  std::vector<int> chosenDims(int action_dim) const;
  /// JSON text of the spec (with the chosen dims resolved), as written to `metadata/missing_spec`.
  std::string toJson(int action_dim) const;
};

}  // namespace corimp
