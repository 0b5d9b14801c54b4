// `idvo`: the light binary (common + evaluate + the CLI, no OpenCV, HDF5, TBB, librsvg or
// LibTorch), so that `idvo evaluate pose` starts in milliseconds; every other command is
// handed over to idvo-data or idvo-model next to it (cli/handover.h).
#include "cli/cli.h"
#include "common/heap.h"

#include <iostream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  idvo::PrepareHeap();
  std::vector<std::string> args(argv + 1, argv + argc);
  return idvo::cli::RunCliWith(args, std::cout, std::cerr, nullptr);
}
