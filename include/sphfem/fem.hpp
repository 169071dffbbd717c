#pragma once
/// \file
/// The fem module (filled in as it lands).
#include <sphfem/core.hpp>
