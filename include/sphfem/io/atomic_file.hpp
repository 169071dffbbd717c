#pragma once
/// \file
/// Output files are complete or absent: write to `<path>.tmp-<pid>`, flush, then
/// rename onto `path` (rename is atomic on POSIX file systems).

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>
#include <system_error>

#include <unistd.h>

#include <sphfem/core/error.hpp>

namespace sphfem::io {

namespace atomic_detail {
/// The temporary beside `path` that a write fills before the rename.
[[nodiscard]] inline std::filesystem::path temporary_for(const std::filesystem::path& path) {
  return path.string() + ".tmp-" + std::to_string(::getpid());
}

/// Opens `tmp` with `mode`, lets `write` fill it, closes it, renames it onto `path`;
/// `prepare(tmp)` runs first. On any failure `tmp` is removed, `path` is left as it
/// was, and the error names `path`.
template <class Prepare, class Writer>
void replace_atomically(const std::filesystem::path& path, Prepare&& prepare, Writer&& write,
                        std::ios::openmode mode) {
  namespace fs = std::filesystem;
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  const fs::path tmp = temporary_for(path);
  try {
    prepare(tmp);
    {
      std::ofstream os(tmp, mode);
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
    throw std::runtime_error(sphfem::detail::cat("sphfem::io: cannot write ", path.string(), ": ", e.what()));
  }
}
}  // namespace atomic_detail

/// Writes a file atomically: `write(stream)` fills a temporary file beside `path`,
/// which is renamed onto `path` only when writing succeeded. Throws
/// `std::runtime_error` naming the path when the file cannot be written; the
/// temporary is removed and `path` is left as it was.
template <class Writer>
void write_atomically(const std::filesystem::path& path, Writer&& write,
                      std::ios::openmode mode = std::ios::out) {
  atomic_detail::replace_atomically(path, [](const std::filesystem::path&) {}, std::forward<Writer>(write),
                             mode | std::ios::trunc);
}

/// Appends to `path` atomically: the file is copied beside itself (a kernel-side
/// copy, no user memory), `write(stream)` appends to the copy, and the copy is
/// renamed onto `path`. `path` must hold exactly `expected_bytes` (what its writer
/// put there), so that nothing another program did to it is silently kept or lost.
/// Throws `std::runtime_error` naming the path (a failed write, a missing or changed
/// file); `path` is then left as it was.
template <class Writer>
void append_atomically(const std::filesystem::path& path, std::uintmax_t expected_bytes, Writer&& write,
                       std::ios::openmode mode = std::ios::out) {
  namespace fs = std::filesystem;
  auto copy = [&](const fs::path& tmp) {
    std::error_code ec;
    const std::uintmax_t size = fs::file_size(path, ec);
    if (ec) throw std::runtime_error(sphfem::detail::cat("it cannot be read back to append to (", ec.message(), ")"));
    if (size != expected_bytes)
      throw std::runtime_error(sphfem::detail::cat("it holds ", size, " bytes where ", expected_bytes,
                                                   " were written (changed by another program?)"));
    fs::copy_file(path, tmp, fs::copy_options::overwrite_existing);
  };
  atomic_detail::replace_atomically(path, copy, std::forward<Writer>(write), mode | std::ios::app);
}

}  // namespace sphfem::io
