#pragma once
/// \file
/// Column time series (probes, tip histories, energies) kept in memory and written
/// atomically as CSV, so a file on disk is always complete.

#include <filesystem>
#include <iomanip>
#include <string>
#include <vector>

#include <sphfem/core/error.hpp>
#include <sphfem/io/atomic_file.hpp>

namespace sphfem::io {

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
            detail::cat("equal the number of columns ", columns_.size()), row.size());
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
      for (std::size_t c = 0; c < columns_.size(); ++c) os << (c ? "," : "") << columns_[c];
      os << '\n' << std::setprecision(10);
      for (std::size_t r = 0; r < rows(); ++r) {
        for (std::size_t c = 0; c < columns_.size(); ++c) os << (c ? "," : "") << at(r, c);
        os << '\n';
      }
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

}  // namespace sphfem::io
