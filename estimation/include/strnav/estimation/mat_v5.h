// A small reader of MATLAB Level 5 MAT-files (The MathWorks, "MAT-File Format",
// version 7 document, chapter 1) for the Victoria Park data set (ACFR). Written by
// hand: no Debian 12 package reads MAT files from C++ here (matio is not installed).
//
// Supported: uncompressed files of either byte order holding real, full numeric
// arrays (double, single and the integer classes, stored with any numeric data type,
// including the "small data element" form), two-dimensional. Other variables (char,
// cell, struct, sparse, complex, more than two dimensions) are listed in `skipped`.
// Compressed elements (miCOMPRESSED, the default of MATLAB 7's -v7 files) are an
// error: save with -v6 to read them here.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace strnav::estimation {

/// A real matrix, column-major as MATLAB stores it.
struct MatMatrix {
  int rows = 0;
  int cols = 0;
  std::vector<double> data;  ///< rows * cols values, column-major
  double operator()(int r, int c) const { return data[static_cast<size_t>(c) * rows + r]; }
  /// All values as one vector (for a row or column vector).
  const std::vector<double>& values() const { return data; }
};

struct MatFile {
  std::string header_text;                    ///< the 116-byte descriptive text
  std::map<std::string, MatMatrix> matrices;  ///< by variable name
  std::vector<std::string> skipped;           ///< variables not read, with the reason
};

/// Reads a MAT v5 file. Throws std::runtime_error naming the file, the byte offset
/// and the variable for a missing or truncated file, a bad header, a compressed
/// element or a malformed array.
MatFile ReadMatV5(const std::string& path);

/// The matrix `name` of `file` read from `path`; std::runtime_error naming both
/// when absent.
const MatMatrix& MatVariable(const MatFile& file, const std::string& name, const std::string& path);

}  // namespace strnav::estimation
