#include "corimp/data/json_file.h"

#include "corimp/data/atomic_file.h"

namespace corimp {

void writeJsonFile(const std::string& path, const nlohmann::json& json, int indent) {
  writeFileAtomically(path, json.dump(indent) + "\n");
}

}  // namespace corimp
