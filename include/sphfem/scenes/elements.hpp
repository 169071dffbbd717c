#pragma once
/// \file
/// The element policy a scene's plates map to when they differ in `element`.

#include <sphfem/core/space.hpp>
#include <sphfem/fem/elements/group_elements.hpp>
#include <sphfem/fem/elements/q4.hpp>
#include <sphfem/fem/elements/q4_eas.hpp>
#include <sphfem/fem/material.hpp>
#include <sphfem/scenes/scene.hpp>

namespace sphfem::scenes {

/// The element policy of a structure whose plates differ in `element`: every
/// `ElementType` as one `fem::GroupElements`, listed in the enum's order, so a
/// plate's formulation index is its `element`'s value.
template <SpaceLike S>
using PlateElements = fem::GroupElements<fem::Q4<S>, fem::Q4Eas<S>, fem::Q4Eas<S, fem::NeoHookeanLaw>>;

static_assert(static_cast<int>(ElementType::q4) == 0 && static_cast<int>(ElementType::q4_eas) == 1 &&
                  static_cast<int>(ElementType::q4_eas_neo_hookean) == 2,
              "PlateElements lists the formulations in ElementType's order");

}  // namespace sphfem::scenes
