#pragma once
/// \file
/// The contact module: the search of particles against the structure's boundary
/// (segments in 2-D, quadrilateral faces in 3-D), the contact solve (Schur
/// complement of the paper's eq. 22), the coupling policies, the coupled driver
/// and the crossing detector that checks it (particles followed by id through the boundary).
#include <sphfem/core.hpp>
#include <sphfem/contact/segment_search.hpp>
#include <sphfem/contact/face_search.hpp>
#include <sphfem/contact/boundary.hpp>
#include <sphfem/contact/contact_solve.hpp>
#include <sphfem/contact/coupling.hpp>
#include <sphfem/contact/reservation.hpp>
#include <sphfem/contact/contact_mechanics.hpp>
#include <sphfem/contact/coupled.hpp>
#include <sphfem/contact/crossing.hpp>
