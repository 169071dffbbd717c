#pragma once
/// \file
/// The structure's boundary as contact sees it, in either dimension: the search
/// (`BoundarySearch`: segments in 2-D, quadrilateral faces in 3-D) and the facets
/// gathered from a structure (`boundary_facets_into`).

#include <cstddef>
#include <type_traits>
#include <vector>

#include <sphfem/contact/contact_point.hpp>
#include <sphfem/contact/face_search.hpp>
#include <sphfem/contact/segment_search.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem::contact {

/// The boundary search of dimension `S::dim`: `SegmentSearch` (2-D) or `FaceSearch` (3-D).
template <SpaceLike S>
using BoundarySearch = std::conditional_t<S::dim == 2, FacetSearch<S, SegmentGeometry<S>>, FacetSearch<S, FaceGeometry<S>>>;

/// Writes `structure`'s boundary facets of dimension `D` into `out` (its contents
/// replaced, its capacity kept): `boundary_segments()` (2-D) or `boundary_faces()` (3-D).
template <int D, class Structure>
void boundary_facets_into(const Structure& structure, std::vector<Facet<D>>& out) {
  if constexpr (D == 2) {
    const auto& segments = structure.boundary_segments();
    out.resize(segments.size());
    for (std::size_t s = 0; s < segments.size(); ++s) out[s] = Segment{segments[s].a, segments[s].b};
  } else {
    const auto& faces = structure.boundary_faces();
    out.resize(faces.size());
    for (std::size_t f = 0; f < faces.size(); ++f) out[f] = QuadFace{faces[f].nodes};
  }
}

}  // namespace sphfem::contact
