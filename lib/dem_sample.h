// Quick random loose packings for DEM tests and benchmarks (dem layer). Not the `pack` tool: no
// PSD file, only "linear by mass between dmin and dmax" (mass fraction passing linear in D).
// Random sequential addition without overlap in a cubic periodic cell at the given solid fraction.
#pragma once
#include <cstdint>

#include "state.h"

namespace suff {

// Throws RuntimeFailure if the spheres cannot be placed (solid fraction too high, > ~0.35).
State random_loose_packing(size_t n, double dmin, double dmax, double solid_fraction, uint64_t seed,
                           double density = 2650);

}  // namespace suff
