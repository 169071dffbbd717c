#pragma once
/// \file
/// Scene descriptions (plain data + validation) for scene-driven programs such as `sphfem-run`.
#include <sphfem/scenes/scene.hpp>
