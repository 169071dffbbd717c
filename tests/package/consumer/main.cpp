// A downstream project: one include, one target.
#include <sphfem/sphfem.hpp>

#include <iostream>

int main() {
  sphfem::Space2d::Vector g(0.0, -9.81);
  std::cout << "sphfem consumer: |g| = " << g.norm() << "\n";
  return g.norm() > 9.8 ? 0 : 1;
}
