// libFuzzer target: Mesh::from_arrays on small meshes built from the bytes (fuzz_inputs.h).
#include "fuzz_inputs.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  meshseg_fuzz::run_mesh(data, size);
  return 0;
}
