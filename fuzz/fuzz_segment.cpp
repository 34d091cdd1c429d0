// libFuzzer target: segment() on small meshes and edge functions built from the bytes.
#include "fuzz_inputs.h"

#include <tbb/global_control.h>

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // One thread: the machine is shared, and libFuzzer measures one input at a time anyway.
  static tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  meshseg_fuzz::run_segment(data, size);
  return 0;
}
