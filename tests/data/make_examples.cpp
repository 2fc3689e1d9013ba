// Regenerates the committed example state files under tests/data/accept and tests/data/reject
// (and tests/data/reject/MANIFEST.tsv). Not built by the Makefile; see tests/data/README.md:
//   make build/libsuffusion.a
//   g++ -std=c++17 -O1 -Ilib -I/usr/include/eigen3 -I/usr/include/hdf5/serial  (one line)
//       tests/data/make_examples.cpp build/libsuffusion.a
//       -L/usr/lib/x86_64-linux-gnu/hdf5/serial -lhdf5 -fopenmp -o build/make_examples
//   build/make_examples tests/data
#include <cstdio>
#include <exception>

#include "examples.h"

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "tests/data";
  try {
    int n = suff::examples::make_all(dir);
    std::printf("wrote %d example files under %s/accept and %s/reject\n", n, dir.c_str(), dir.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_examples: %s\n", e.what());
    return 1;
  }
  return 0;
}
