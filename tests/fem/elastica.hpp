// The large-deflection elastica of a cantilever under a tip load (Bisshopp &
// Drucker 1945), read from ../shared/data/elastica_tip_load.csv, for the 2-D and
// 3-D statics tests.
#pragma once

#include <array>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace sphfem_test {

/// The table's rows at the loads PL²/EI in `loads`, as {PL²/EI, u/L, v/L}; empty
/// when the file cannot be read.
inline std::vector<std::array<double, 3>> elastica(const std::vector<double>& loads) {
  std::ifstream in(std::string(SPHFEM_DATA_DIR) + "/elastica_tip_load.csv");
  std::vector<std::array<double, 3>> ref;
  std::string line;
  if (!std::getline(in, line)) return ref;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::array<double, 5> v{};
    char comma;
    ss >> v[0] >> comma >> v[1] >> comma >> v[2] >> comma >> v[3] >> comma >> v[4];
    for (const double k : loads)
      if (v[0] == k) ref.push_back({v[0], v[1], v[2]});
  }
  return ref;
}

}  // namespace sphfem_test
