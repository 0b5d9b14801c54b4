// `idvo-model`: the idvo command line with train and infer linked in (LibTorch). `idvo`
// hands those two commands over to this binary; it runs every other command as well.
#include "cli/cli.h"
#include "common/heap.h"

#include <iostream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  idvo::PrepareHeap();
  std::vector<std::string> args(argv + 1, argv + argc);
  return idvo::cli::RunCli(args, std::cout, std::cerr,
                           {&idvo::cli::AddTrainCommand, &idvo::cli::AddInferCommand});
}
