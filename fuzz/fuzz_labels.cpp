// libFuzzer target: the label file reader (Princeton .seg and vertex label files).
#include "fuzz_inputs.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  meshseg_fuzz::run_labels(data, size);
  return 0;
}
