#pragma once
/// \file
/// Output files are complete or absent: write to `<path>.tmp-<pid>`, flush, then
/// rename onto `path` (rename is atomic on POSIX file systems).

#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include <sphfem/core/error.hpp>

namespace sphfem::io {

/// Writes a file atomically: `write(stream)` fills a temporary file beside `path`,
/// which is renamed onto `path` only when writing succeeded. Throws
/// `std::runtime_error` naming the path when the file cannot be written; the
/// temporary is removed and `path` is left as it was.
template <class Writer>
void write_atomically(const std::filesystem::path& path, Writer&& write,
                      std::ios::openmode mode = std::ios::out) {
  namespace fs = std::filesystem;
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  const fs::path tmp = path.string() + ".tmp-" + std::to_string(::getpid());
  try {
    {
      std::ofstream os(tmp, mode | std::ios::trunc);
      if (!os) throw std::runtime_error("cannot open for writing");
      write(os);
      os.flush();
      if (!os) throw std::runtime_error("write failed");
      // A full disk may only show when the buffer reaches the file at close.
      os.close();
      if (os.fail()) throw std::runtime_error("write failed at close");
    }
    fs::rename(tmp, path);
  } catch (const std::exception& e) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw std::runtime_error(detail::cat("sphfem::io: cannot write ", path.string(), ": ", e.what()));
  }
}

}  // namespace sphfem::io
