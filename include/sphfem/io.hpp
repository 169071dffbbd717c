#pragma once
/// \file
/// Output: atomic files, CSV series, ParaView VTU/PVD.
#include <sphfem/io/atomic_file.hpp>
#include <sphfem/io/csv.hpp>
#include <sphfem/io/vtk.hpp>
