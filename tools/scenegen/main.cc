// fs_scenegen: evaluation clips with ground truth (see README.md).
#include <iostream>
#include <string>
#include <vector>

#include "fs/scenegen/scenegen.h"

int main(int argc, char** argv) {
  return fs::scenegen::Main(std::vector<std::string>(argv, argv + argc), std::cout, std::cerr);
}
