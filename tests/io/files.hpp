#pragma once
/// \file
/// What the io tests share: reading a written file back whole.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace sphfem_test {

/// The bytes of file `p` ("" when it cannot be opened).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream is(p, std::ios::binary);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

}  // namespace sphfem_test
