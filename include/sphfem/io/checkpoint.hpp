#pragma once
/// \file
/// Checkpoints: a small binary archive and the checkpoint file around it.
///
/// A stateful class lists its members once, in a member template
/// `template <class Ar> void serialize(Ar& ar) { ar(a_, b_, c_); }`, which writes
/// them to a `CheckpointWriter` and reads them back from a `CheckpointReader`
/// (`Ar::loading` tells the two apart where a class has to rebuild something after
/// reading). The library's classes do not include this header: their `serialize`
/// members are templates, so `sph`, `fem` and `contact` stay independent of `io`.
///
/// What an archive holds: arithmetic values and enums as their raw bytes (the host's
/// byte order, which must be little-endian: the file records it and a reader on
/// another order refuses it); `std::string` and `std::vector` with their sizes;
/// `std::array`, `std::optional`; dense Eigen matrices with their sizes; compressed
/// Eigen sparse matrices with their pattern; and any class with a `serialize` member.
///
/// The file (`write_checkpoint`, `read_checkpoint`), little-endian:
///
///     offset  size  field
///          0     8  magic "SPHFEMCK"
///          8     4  format version (`checkpoint_format_version`)
///         12     4  byte-order mark 0x01020304 as the writer's uint32
///         16     8  hash of the scene it belongs to (FNV-1a 64, chosen by the caller)
///         24     8  payload size in bytes
///         32     8  FNV-1a 64 checksum of the payload
///         40     …  payload (the archive's bytes)
///
/// It is written atomically (`write_atomically`): a checkpoint on disk is complete or
/// the previous one.

#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <sphfem/core/error.hpp>
#include <sphfem/io/atomic_file.hpp>

namespace sphfem::io {

/// The format version this library writes and reads; any other is refused. Raised
/// whenever a `serialize` member changes what it lists.
inline constexpr std::uint32_t checkpoint_format_version = 8;

/// A checkpoint that cannot be used: the message is `checkpoint <file>: <why>`.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// FNV-1a 64-bit hash of `bytes` (a change of any single byte changes it).
[[nodiscard]] inline std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t h = 14695981039346656037ull) {
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return h;
}

namespace checkpoint_detail {
template <class T>
struct IsStdVector : std::false_type {};
template <class T, class A>
struct IsStdVector<std::vector<T, A>> : std::true_type {};
template <class T>
struct IsStdArray : std::false_type {};
template <class T, std::size_t N>
struct IsStdArray<std::array<T, N>> : std::true_type {};
template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};
template <class T>
struct IsSparse : std::false_type {};
template <class T, int O, class I>
struct IsSparse<Eigen::SparseMatrix<T, O, I>> : std::true_type {};
template <class T>
inline constexpr bool is_raw = std::is_arithmetic_v<T> || std::is_enum_v<T>;
template <class T>
inline constexpr bool is_dense = std::is_base_of_v<Eigen::PlainObjectBase<T>, T>;

/// The one walk over a value's parts, shared by both archives: `ar.raw(p, bytes)`
/// moves bytes, `ar.size(n, elem_bytes)` moves a count (checked against what is left
/// when reading), `ar.fits(n, elem_bytes)` checks a count read as part of a shape.
template <class Ar, class T>
void visit(Ar& ar, T& v) {
  if constexpr (is_raw<T>) {
    ar.raw(&v, sizeof(T));
  } else if constexpr (std::is_same_v<T, std::string>) {
    std::uint64_t n = v.size();
    ar.size(n, 1);
    if constexpr (Ar::loading) v.resize(static_cast<std::size_t>(n));
    ar.raw(v.data(), v.size());
  } else if constexpr (IsStdVector<T>::value) {
    using E = typename T::value_type;
    static_assert(!std::is_same_v<E, bool>, "sphfem::io: std::vector<bool> has no bytes to archive; use std::vector<char>");
    std::uint64_t n = v.size();
    ar.size(n, is_raw<E> ? sizeof(E) : 1);
    if constexpr (Ar::loading) v.resize(static_cast<std::size_t>(n));
    if constexpr (is_raw<E>) ar.raw(v.data(), v.size() * sizeof(E));
    else
      for (E& e : v) visit(ar, e);
  } else if constexpr (IsStdArray<T>::value) {
    for (auto& e : v) visit(ar, e);
  } else if constexpr (IsOptional<T>::value) {
    bool has = v.has_value();
    ar.raw(&has, sizeof has);
    if constexpr (Ar::loading) {
      if (has && !v) v.emplace();
      if (!has) v.reset();
    }
    if (has) visit(ar, *v);
  } else if constexpr (is_dense<T>) {
    using E = typename T::Scalar;
    std::int64_t rows = v.rows(), cols = v.cols();
    ar.raw(&rows, sizeof rows);
    ar.raw(&cols, sizeof cols);
    if constexpr (Ar::loading) {
      if (rows < 0 || cols < 0 || (T::RowsAtCompileTime != Eigen::Dynamic && rows != T::RowsAtCompileTime) ||
          (T::ColsAtCompileTime != Eigen::Dynamic && cols != T::ColsAtCompileTime))
        ar.fail(sphfem::detail::cat("a matrix of ", rows, " x ", cols, " where its type has another size"));
      ar.fits(static_cast<std::uint64_t>(rows) * static_cast<std::uint64_t>(cols), sizeof(E));
      v.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
    }
    ar.raw(v.data(), static_cast<std::size_t>(v.size()) * sizeof(E));
  } else if constexpr (IsSparse<T>::value) {
    using E = typename T::Scalar;
    using I = typename T::StorageIndex;
    if constexpr (!Ar::loading) v.makeCompressed();  // a no-op on the compressed matrices this library keeps
    std::int64_t rows = v.rows(), cols = v.cols(), nnz = v.nonZeros();
    ar.raw(&rows, sizeof rows);
    ar.raw(&cols, sizeof cols);
    ar.raw(&nnz, sizeof nnz);
    if constexpr (Ar::loading) {
      if (rows < 0 || cols < 0 || nnz < 0) ar.fail("a sparse matrix of negative size");
      ar.fits(static_cast<std::uint64_t>(nnz), sizeof(E) + sizeof(I));
      v.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
      v.resizeNonZeros(static_cast<Eigen::Index>(nnz));
    }
    ar.raw(v.outerIndexPtr(), static_cast<std::size_t>(v.outerSize() + 1) * sizeof(I));
    ar.raw(v.innerIndexPtr(), static_cast<std::size_t>(nnz) * sizeof(I));
    ar.raw(v.valuePtr(), static_cast<std::size_t>(nnz) * sizeof(E));
    if constexpr (Ar::loading)
      if (v.outerIndexPtr()[0] != 0 || v.outerIndexPtr()[v.outerSize()] != nnz) ar.fail("a sparse matrix with a broken pattern");
  } else {
    static_assert(requires { v.serialize(ar); },
                  "sphfem::io: this type has no serialize(Ar&) member and is not an archivable standard or Eigen type");
    v.serialize(ar);
  }
}
}  // namespace checkpoint_detail

/// Writes values into a byte string (the payload of a checkpoint).
class CheckpointWriter {
 public:
  /// Writing, not reading.
  static constexpr bool loading = false;
  /// Appends each value (see the file comment for what can be archived).
  template <class... T>
  void operator()(T&... v) {
    (checkpoint_detail::visit(*this, v), ...);
  }
  /// The bytes so far.
  [[nodiscard]] const std::string& bytes() const { return bytes_; }

  /// Appends `n` raw bytes (for `checkpoint_detail::visit`).
  void raw(const void* p, std::size_t n) { bytes_.append(static_cast<const char*>(p), n); }
  /// Appends a count (for `checkpoint_detail::visit`).
  void size(std::uint64_t& n, std::size_t) { raw(&n, sizeof n); }
  /// Nothing to check while writing (for `checkpoint_detail::visit`).
  void fits(std::uint64_t, std::size_t) const {}
  /// Never called while writing (`checkpoint_detail::visit` checks only what it reads).
  [[noreturn]] void fail(const std::string& what) const { throw std::logic_error("sphfem::io::CheckpointWriter: " + what); }

 private:
  std::string bytes_;
};

/// Reads values back from a payload, in the order they were written. Throws
/// `CheckpointError` (`checkpoint <file>: ...`) when the payload ends early or holds a
/// size that does not fit in what is left.
class CheckpointReader {
 public:
  /// Reading.
  static constexpr bool loading = true;
  /// Reads from `bytes` (kept by reference: it must outlive the reader); `file` names
  /// the checkpoint in messages.
  CheckpointReader(std::string_view bytes, std::filesystem::path file) : bytes_(bytes), file_(std::move(file)) {}
  /// Reads each value.
  template <class... T>
  void operator()(T&... v) {
    (checkpoint_detail::visit(*this, v), ...);
  }
  /// Throws `CheckpointError` unless every byte was read (a payload written by
  /// another list of members).
  void finish() const {
    if (at_ != bytes_.size())
      fail(sphfem::detail::cat(bytes_.size() - at_, " bytes are left unread: it was written by another version of the "
                                                    "state (rewrite it with this program)"));
  }

  /// Reads `n` raw bytes (for `checkpoint_detail::visit`).
  void raw(void* p, std::size_t n) {
    if (n > bytes_.size() - at_) fail("its contents end early (written by another version of the state?)");
    if (n) std::memcpy(p, bytes_.data() + at_, n);
    at_ += n;
  }
  /// Reads a count of elements of at least `elem_bytes` bytes each (for `checkpoint_detail::visit`).
  void size(std::uint64_t& n, std::size_t elem_bytes) {
    raw(&n, sizeof n);
    fits(n, elem_bytes);
  }
  /// Throws `CheckpointError` unless `n` elements of `elem_bytes` bytes fit in what is
  /// left (so a corrupted size never allocates; for `checkpoint_detail::visit`).
  void fits(std::uint64_t n, std::size_t elem_bytes) const {
    if (elem_bytes > 0 && n > (bytes_.size() - at_) / elem_bytes)
      fail(sphfem::detail::cat("it holds a size of ", n, " where ", bytes_.size() - at_, " bytes are left"));
  }
  /// Throws `CheckpointError` naming the file.
  [[noreturn]] void fail(const std::string& what) const {
    throw CheckpointError(sphfem::detail::cat("checkpoint ", file_.string(), ": ", what));
  }

 private:
  std::string_view bytes_;
  std::filesystem::path file_;
  std::size_t at_ = 0;
};

namespace checkpoint_detail {
inline constexpr char magic[8] = {'S', 'P', 'H', 'F', 'E', 'M', 'C', 'K'};
inline constexpr std::uint32_t byte_order_mark = 0x01020304u;
inline constexpr std::size_t header_bytes = 40;
}  // namespace checkpoint_detail

/// Writes `payload` as the checkpoint `file` of the scene with hash `scene_hash`
/// (header in the file comment), atomically. Throws `std::runtime_error` naming the
/// file when it cannot be written (the previous checkpoint then stays).
inline void write_checkpoint(const std::filesystem::path& file, std::uint64_t scene_hash, const std::string& payload) {
  static_assert(std::endian::native == std::endian::little,
                "sphfem::io: checkpoints are written in the host's byte order, assumed little-endian");
  std::string head(checkpoint_detail::header_bytes, '\0');
  const std::uint32_t version = checkpoint_format_version, bom = checkpoint_detail::byte_order_mark;
  const std::uint64_t size = payload.size(), sum = fnv1a64(payload);
  std::memcpy(head.data(), checkpoint_detail::magic, 8);
  std::memcpy(head.data() + 8, &version, 4);
  std::memcpy(head.data() + 12, &bom, 4);
  std::memcpy(head.data() + 16, &scene_hash, 8);
  std::memcpy(head.data() + 24, &size, 8);
  std::memcpy(head.data() + 32, &sum, 8);
  write_atomically(
      file, [&](std::ostream& os) { os.write(head.data(), static_cast<std::streamsize>(head.size())).write(payload.data(), static_cast<std::streamsize>(payload.size())); },
      std::ios::out | std::ios::binary);
}

/// Reads the checkpoint `file` and returns its payload, after checking, in this
/// order: it can be read; the magic; the format version (`checkpoint_format_version`);
/// the byte order; the scene hash (`scene_hash`); the payload size; the checksum.
/// Throws `CheckpointError` with `checkpoint <file>: <the rule broken>` on the first
/// that fails.
[[nodiscard]] inline std::string read_checkpoint(const std::filesystem::path& file, std::uint64_t scene_hash) {
  auto fail = [&](const std::string& why) -> void {
    throw CheckpointError(sphfem::detail::cat("checkpoint ", file.string(), ": ", why));
  };
  std::ifstream is(file, std::ios::binary);
  if (!is) fail("cannot be opened for reading (is there a checkpoint in that folder?)");
  std::string all((std::istreambuf_iterator<char>(is)), std::istreambuf_iterator<char>());
  if (is.bad()) fail("read failed");
  if (all.size() < checkpoint_detail::header_bytes || std::memcmp(all.data(), checkpoint_detail::magic, 8) != 0)
    fail("not a sphfem checkpoint (it must start with \"SPHFEMCK\")");
  std::uint32_t version = 0, bom = 0;
  std::uint64_t hash = 0, size = 0, sum = 0;
  std::memcpy(&version, all.data() + 8, 4);
  std::memcpy(&bom, all.data() + 12, 4);
  std::memcpy(&hash, all.data() + 16, 8);
  std::memcpy(&size, all.data() + 24, 8);
  std::memcpy(&sum, all.data() + 32, 8);
  if (version != checkpoint_format_version)
    fail(sphfem::detail::cat("format version ", version, ", but this program reads version ", checkpoint_format_version,
                             " only (rerun the scene with this program)"));
  if (bom != checkpoint_detail::byte_order_mark)
    fail("written on a host of another byte order (checkpoints are read on the byte order that wrote them)");
  if (hash != scene_hash)
    fail(sphfem::detail::cat("written for another scene (scene hash ", hash, ", this run's ", scene_hash,
                             "): a run resumes only with the scene, --quick, --end-time and --perturb it was started with"));
  if (size != all.size() - checkpoint_detail::header_bytes)
    fail(sphfem::detail::cat("the header gives ", size, " bytes of contents, the file holds ",
                             all.size() - checkpoint_detail::header_bytes, " (truncated or corrupted)"));
  all.erase(0, checkpoint_detail::header_bytes);
  if (fnv1a64(all) != sum) fail("its checksum does not match its contents (the file is corrupted)");
  return all;
}

}  // namespace sphfem::io
