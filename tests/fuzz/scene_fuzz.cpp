// Fuzz target over the scene reader of sphfem-run (examples/sphfem-run/scene_json.hpp)
// and what runs on a scene before anything is built: validation, the memory and
// output estimate and its check. Any byte string must give a Scene or a
// std::invalid_argument; a Scene must survive the round trip through to_json.
//
// Built two ways (tests/fuzz/tests.cmake):
// - with clang and -fsanitize=fuzzer (scripts/fuzz.sh): libFuzzer drives it;
// - with any compiler and SPHFEM_FUZZ_DRIVER: a main() that feeds it the files
//   named on the command line (the seed corpus and tests/fuzz/regressions/ under
//   ctest), so every input that once failed stays a test.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include "../../examples/sphfem-run/budget.hpp"
#include "../../examples/sphfem-run/scene_json.hpp"

namespace {

[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "scene_fuzz: %s: %s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  sphfem::scenes::Scene s;
  try {
    s = sphfem::scenes::parse_scene_text(text, "fuzz.json");
  } catch (const std::invalid_argument& e) {
    // A refusal must say what to fix: the reader's messages start with the prefix.
    if (std::string(e.what()).rfind("sphfem::", 0) != 0) fail("refusal without the sphfem:: prefix", e.what());
    return 0;
  }
  // What was accepted must be written back and read again to the same scene.
  sphfem::scenes::Scene again;
  try {
    again = sphfem::scenes::parse_scene(sphfem::scenes::to_json(s));
  } catch (const std::exception& e) {
    fail("to_json of an accepted scene is refused", e.what());
  }
  if (!(again == s)) fail("round trip changed the scene", sphfem::scenes::to_json(s).dump());
  const sphfem_run::Budget b = sphfem_run::estimate_budget(s);
  if (!(b.memory_bytes > 0) || !(b.output_bytes >= 0)) fail("estimate not positive", sphfem::scenes::to_json(s).dump());
  try {
    sphfem_run::check_budget(b, {.max_memory_bytes = 2e9, .max_output_bytes = 1e10});
  } catch (const std::invalid_argument& e) {
    if (std::string(e.what()).rfind("sphfem-run: ", 0) != 0) fail("budget refusal without its prefix", e.what());
  }
  return 0;
}

#ifdef SPHFEM_FUZZ_DRIVER
/// Runs the target on every file named (directories: every file inside).
int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  long long n = 0;
  auto one = [&](const fs::path& p) {
    std::ifstream is(p, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(is)), std::istreambuf_iterator<char>());
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    ++n;
  };
  for (int i = 1; i < argc; ++i) {
    const fs::path p = argv[i];
    if (fs::is_directory(p)) {
      for (const auto& e : fs::recursive_directory_iterator(p))
        if (e.is_regular_file()) one(e.path());
    } else {
      one(p);
    }
  }
  std::printf("scene_fuzz: %lld inputs, no crash\n", n);
  return n > 0 ? 0 : 1;
}
#endif
