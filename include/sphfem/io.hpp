#pragma once
/// \file
/// Output: atomic files, checkpoints, CSV series, ParaView VTU/PVD.
#include <sphfem/io/atomic_file.hpp>
#include <sphfem/io/checkpoint.hpp>
#include <sphfem/io/csv.hpp>
#include <sphfem/io/vtk.hpp>
