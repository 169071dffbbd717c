#pragma once
/// \file
/// The fem module: geometrically nonlinear 2-D finite elements (total
/// Lagrangian, St Venant–Kirchhoff), integrators and damping as policies.
#include <sphfem/core.hpp>
#include <sphfem/fem/constraints.hpp>
#include <sphfem/fem/damping.hpp>
#include <sphfem/fem/damping/no_damping.hpp>
#include <sphfem/fem/damping/rayleigh.hpp>
#include <sphfem/fem/element.hpp>
#include <sphfem/fem/elements/group_elements.hpp>
#include <sphfem/fem/elements/hex8.hpp>
#include <sphfem/fem/elements/q4.hpp>
#include <sphfem/fem/elements/q4_eas.hpp>
#include <sphfem/fem/energy.hpp>
#include <sphfem/fem/integrator.hpp>
#include <sphfem/fem/integrators/central_difference.hpp>
#include <sphfem/fem/integrators/newmark.hpp>
#include <sphfem/fem/integrators/wilson_theta.hpp>
#include <sphfem/fem/material.hpp>
#include <sphfem/fem/mesh.hpp>
#include <sphfem/fem/modal.hpp>
#include <sphfem/fem/newton.hpp>
#include <sphfem/fem/solver.hpp>
#include <sphfem/fem/structure.hpp>
