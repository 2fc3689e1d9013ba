// Each facet of the periodic triangulation once (pore layer): the facets that become the pore
// network's throats (lib/pore_network.h) and the facets whose constriction sizes transport uses
// (lib/constriction.h). Depends only on lib/triangulation.h, so that pore_network and constriction
// do not depend on each other (pore_network uses constriction_radius; both use the facets).
//
// Facet f of real tetrahedron t (the facet opposite its vertex f) is owned by t when its neighbour
// across f has a larger index, or is t itself (through a periodic image) with a lexicographically
// positive neighbour shift. Every periodic facet has exactly one owner.
#pragma once
#include <utility>
#include <vector>

#include "triangulation.h"

namespace suff {

bool is_owned_facet(const PeriodicTriangulation& tri, int tet, int facet);

// The owned facets as (tet, facet) pairs, by tet then facet (the throat order of the pore network).
std::vector<std::pair<int, int>> owned_facets(const PeriodicTriangulation& tri);

}  // namespace suff
