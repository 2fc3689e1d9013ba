// Regenerates the committed example state files under tests/data/accept and tests/data/reject
// (and tests/data/reject/MANIFEST.tsv). Not built by the Makefile; see tests/data/README.md for the
// build command (g++ ... tests/data/make_examples.cpp build/libsuffusion.a -lhdf5 ...).
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "examples.h"

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "tests/data";
  setenv("USER", "suffusion-tests", 1);  // /h5md/author/@name: reproducible bytes whoever regenerates
  try {
    int n = suff::examples::make_all(dir);
    std::printf("wrote %d example files under %s/accept and %s/reject\n", n, dir.c_str(), dir.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_examples: %s\n", e.what());
    return 1;
  }
  return 0;
}
