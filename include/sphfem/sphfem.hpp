#pragma once
/// \file
/// Umbrella header: `#include <sphfem/sphfem.hpp>` brings in the whole library.
/// Dependencies point one way: core <- sph, fem <- contact; io depends on core only.
#include <sphfem/core.hpp>
#include <sphfem/io.hpp>
#include <sphfem/sph.hpp>
#include <sphfem/fem.hpp>
#include <sphfem/contact.hpp>
#include <sphfem/scenes.hpp>
// Stability guards and run-time monitors (docs/stability.md).
#include <sphfem/core/guard.hpp>
#include <sphfem/sph/stability.hpp>
#include <sphfem/fem/stability.hpp>
#include <sphfem/contact/stability.hpp>
