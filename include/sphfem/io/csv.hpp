#pragma once
/// \file
/// Column time series (probes, tip histories, energies) written as CSV, every
/// write atomic, so a file on disk is always complete: `CsvSeries` keeps its rows
/// in memory and writes them whole; `CsvLog` keeps only the rows not yet written
/// and appends them (memory flat however long the run).

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iterator>
#include <ostream>
#include <string>
#include <vector>

#include <sphfem/core/error.hpp>
#include <sphfem/io/atomic_file.hpp>

namespace sphfem::io {

namespace csv_detail {
/// The header line: the column names, comma-separated.
inline void write_csv_header(std::ostream& os, const std::vector<std::string>& columns) {
  for (std::size_t c = 0; c < columns.size(); ++c) os << (c ? "," : "") << columns[c];
  os << '\n';
}
/// `data.size() / cols` rows of `cols` values, 10 significant digits.
inline void write_csv_rows(std::ostream& os, const std::vector<double>& data, std::size_t cols) {
  os << std::setprecision(10);
  for (std::size_t k = 0; k < data.size(); ++k) os << (k % cols ? "," : "") << data[k] << (k % cols == cols - 1 ? "\n" : "");
}
}  // namespace csv_detail

/// A table of named double columns, one row per sample.
class CsvSeries {
 public:
  /// Creates a table with the given column names (at least one).
  explicit CsvSeries(std::vector<std::string> columns) : columns_(std::move(columns)) {
    require(!columns_.empty(), "io::CsvSeries", "columns", "be non-empty", 0);
  }
  /// Appends one row; throws `std::invalid_argument` when its width is wrong.
  void add_row(const std::vector<double>& row) {
    require(row.size() == columns_.size(), "io::CsvSeries", "row size",
            sphfem::detail::cat("equal the number of columns ", columns_.size()), row.size());
    data_.insert(data_.end(), row.begin(), row.end());
  }
  /// Number of rows so far.
  [[nodiscard]] std::size_t rows() const { return data_.size() / columns_.size(); }
  /// Number of columns.
  [[nodiscard]] std::size_t cols() const { return columns_.size(); }
  /// Value at row `r`, column `c`.
  [[nodiscard]] double at(std::size_t r, std::size_t c) const { return data_[r * columns_.size() + c]; }
  /// Column names.
  [[nodiscard]] const std::vector<std::string>& columns() const { return columns_; }
  /// Writes the whole table (header + rows, 10 significant digits) atomically.
  void write(const std::filesystem::path& path) const {
    write_atomically(path, [&](std::ostream& os) {
      csv_detail::write_csv_header(os, columns_);
      csv_detail::write_csv_rows(os, data_, columns_.size());
    });
  }

  /// Writes or reads (`Ar::loading`, sphfem/io/checkpoint.hpp) the columns and rows.
  template <class Ar>
  void serialize(Ar& ar) {
    ar(columns_, data_);
    if constexpr (Ar::loading)
      if (columns_.empty() || data_.size() % columns_.size() != 0) ar.fail("a CSV series with partial rows");
  }

 private:
  std::vector<std::string> columns_;
  std::vector<double> data_;
};

/// A CSV file that grows as rows are added: rows wait in memory until `flush`, which
/// appends them to the file atomically (`append_atomically`). The text is the same
/// as `CsvSeries::write` of the same rows. Meant for series that last as long as a run.
class CsvLog {
 public:
  /// A log of the given columns (at least one) written to `path`; nothing is
  /// written before the first `flush`.
  CsvLog(std::vector<std::string> columns, std::filesystem::path path)
      : columns_(std::move(columns)), path_(std::move(path)) {
    require(!columns_.empty(), "io::CsvLog", "columns", "be non-empty", 0);
  }
  /// Appends one row to the pending ones; throws `std::invalid_argument` when its width is wrong.
  void add_row(const std::vector<double>& row) {
    require(row.size() == columns_.size(), "io::CsvLog", "row size",
            sphfem::detail::cat("equal the number of columns ", columns_.size()), row.size());
    pending_.insert(pending_.end(), row.begin(), row.end());
  }
  /// Rows so far, written and pending.
  [[nodiscard]] std::size_t rows() const { return rows_written_ + pending_rows(); }
  /// Rows added since the last `flush`.
  [[nodiscard]] std::size_t pending_rows() const { return pending_.size() / columns_.size(); }
  /// Number of columns.
  [[nodiscard]] std::size_t cols() const { return columns_.size(); }
  /// The file written.
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

  /// Writes the pending rows: the first flush writes the header and them, later ones
  /// append them; the file on disk is complete before and after. Throws
  /// `std::runtime_error` naming the file when it cannot be written (the rows then
  /// stay pending and the file keeps its previous contents).
  void flush() {
    if (started_ && pending_.empty()) return;
    auto body = [&](std::ostream& os) {
      if (!started_) csv_detail::write_csv_header(os, columns_);
      csv_detail::write_csv_rows(os, pending_, columns_.size());
    };
    if (!started_)
      write_atomically(path_, body, std::ios::binary);
    else
      append_atomically(path_, bytes_, body, std::ios::binary);
    started_ = true;
    rows_written_ += pending_rows();
    pending_.clear();  // keeps its capacity: the next rows reuse it
    bytes_ = std::filesystem::file_size(path_);
  }

  /// Writes or reads (`Ar::loading`, sphfem/io/checkpoint.hpp) the file's contents
  /// and the pending rows. Writing reads the file back; reading rewrites the file
  /// to those contents (atomically), so that a run resumed in the same folder drops
  /// the rows written after the checkpoint. Throws `std::runtime_error` naming the
  /// file when it cannot be read or written.
  template <class Ar>
  void serialize(Ar& ar) {
    std::vector<std::string> columns = columns_;
    std::string text;
    if constexpr (!Ar::loading)
      if (started_) text = read_back();
    ar(columns, started_, rows_written_, text, pending_);
    if constexpr (Ar::loading) {
      if (columns != columns_) ar.fail(sphfem::detail::cat("a CSV log of other columns than ", path_.string(), "'s"));
      if (pending_.size() % columns_.size() != 0) ar.fail("a CSV log with partial rows");
      if (started_) write_atomically(path_, [&](std::ostream& os) { os << text; }, std::ios::binary);
      bytes_ = text.size();
    }
  }

 private:
  [[nodiscard]] std::string read_back() const {
    std::ifstream is(path_, std::ios::binary);
    std::string text;
    if (is) text.assign(std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>());
    if (!is || text.size() != bytes_)
      throw std::runtime_error(sphfem::detail::cat("sphfem::io: cannot read back ", path_.string(), ": it holds ",
                                                   text.size(), " bytes where ", bytes_, " were written"));
    return text;
  }

  std::vector<std::string> columns_;
  std::filesystem::path path_;
  std::vector<double> pending_;
  std::size_t rows_written_ = 0;
  std::uintmax_t bytes_ = 0;
  bool started_ = false;
};

}  // namespace sphfem::io
