// `idvo-data`: the idvo command line with the data stages linked in (OpenCV, HDF5, TBB,
// librsvg). `idvo` hands the commands that need them over to this binary; it runs every
// other command as well, and hands train and infer to idvo-model.
#include "cli/cli.h"
#include "common/heap.h"

#include <iostream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  idvo::PrepareHeap();
  std::vector<std::string> args(argv + 1, argv + argc);
  return idvo::cli::RunCli(args, std::cout, std::cerr);
}
