// libFuzzer target: segment(), then merge / split / kinematic_skeleton / fit_rig on 1-3 frames.
#include "fuzz_inputs.h"

#include <tbb/global_control.h>

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // One thread: the machine is shared, and libFuzzer measures one input at a time anyway.
  static tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  meshseg_fuzz::run_skeleton(data, size);
  return 0;
}
