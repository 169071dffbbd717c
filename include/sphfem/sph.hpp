#pragma once
/// \file
/// The sph module (filled in as it lands).
#include <sphfem/core.hpp>
