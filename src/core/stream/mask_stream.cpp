#include "corimp/stream/mask_stream.h"

#include "corimp/data/error.h"
#include "corimp/missing/mask_generator.h"

namespace corimp {

MaskStream::MaskStream(const MissingSpec& spec, int dims, Eigen::Index horizon) {
  if (horizon < 1) throw Error("mask horizon must be at least 1 step, got " + std::to_string(horizon));
  spec.validate(dims);
  mask_ = generateMask(spec, horizon, dims);
}

}  // namespace corimp
