#pragma once
/// \file
/// The contact module (filled in as it lands).
#include <sphfem/core.hpp>
