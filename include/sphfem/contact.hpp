#pragma once
/// \file
/// The contact module: particle-segment search, the contact solve (Schur
/// complement of the paper's eq. 22) and the coupling policies.
#include <sphfem/core.hpp>
#include <sphfem/contact/segment_search.hpp>
#include <sphfem/contact/contact_solve.hpp>
