// `idvo inspect` on a store: dataset::ValidateStore (DescribeHdf5 of any HDF5 file, then the
// snippet_store schema and the cross-checks).

#include "dataset/store.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  if (fuzz::TooLarge(size)) return 0;
  const std::string path = fuzz::WriteInput("store.h5", data, size);
  fuzz::RunReader([&] { dataset::ValidateStore(path); });
  return 0;
}
