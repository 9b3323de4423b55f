#pragma once
// Policy files: the actor only (what evaluation and dataset collection need), as an HDF5 model file
// with provenance attributes. A new actor type joins by naming its policy_class in saveActor() and
// adding one branch to loadPolicyFile().

#include <cstdint>
#include <memory>
#include <string>

#include "corimp/data/transitions.h"
#include "corimp/rl/policy.h"
#include "corimp/rl/state_normalizer.h"

namespace corimp {

/// \brief Where a policy came from; written as root attributes of the file.
struct PolicyInfo {
  std::string algorithm;           ///< "sac", "td3bc", "iql"
  std::string env;                 ///< task it was trained on, e.g. "hopper"
  std::int64_t training_step = 0;  ///< env steps (online) or updates (offline) when saved
  std::string source;              ///< free text: command, run directory, dataset
  StateNormalizer normalizer;      ///< applied to env observations before the actor; empty = none
  Metadata notes;                  ///< more provenance (e.g. eval scores), attributes "note/<key>"
  // filled by loadPolicyFile from the actor:
  int observation_dim = 0;
  int action_dim = 0;
  std::string hidden_sizes;  ///< e.g. "256,256"
  std::string policy_class;  ///< e.g. "tanh_gaussian"
};

/// Writes the actor of `policy` with `info` atomically to `path`.
void savePolicyFile(const std::string& path, const Policy& policy, const PolicyInfo& info);

/// \brief A policy read back from a file, with its provenance.
struct LoadedPolicy {
  std::unique_ptr<Policy> policy;  ///< normalises observations itself when info.normalizer is set
  PolicyInfo info;
};

/// Reads a file written by savePolicyFile; throws Error naming the file if it is missing, is not a
/// policy file or has an unknown policy_class.
LoadedPolicy loadPolicyFile(const std::string& path);

/// Throws Error naming `path` unless the policy acts in an env with these dims (and, when the file
/// records one, the same env name).
void checkPolicyFitsEnv(const LoadedPolicy& loaded, const std::string& path, const std::string& envName,
                        int observationDim, int actionDim);

}  // namespace corimp
