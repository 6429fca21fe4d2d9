#pragma once
// NumPy .npy arrays (format versions 1.0, 2.0 and 3.0): the typed array value, its decoding
// from and encoding to bytes, and single-file reading and writing.
//
// Supported dtypes: bool (b1), signed and unsigned integers of 1, 2, 4 and 8 bytes, float32
// and float64, fixed-width byte strings (S) and UTF-32 strings (U), with any byte order
// ('<', '>', '|', '='). C and Fortran order; Fortran arrays are converted to row-major on
// read. Object arrays ('O') and pickled data are refused and never unpickled; structured,
// complex, half, datetime and void dtypes are refused too.
// Users: SMPL-X body models (docs/body.md) and AMASS clips (docs/motion.md), through npz.hpp.
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace mogras::io {

enum class NpyKind : std::uint8_t { boolean, signed_int, unsigned_int, floating, bytes, unicode };

/// One array: element type, shape and data in native byte order and row-major (C) order.
/// `file` and `key` name where it came from (set by the readers) and appear in every error.
struct NpyArray {
  NpyKind kind = NpyKind::floating;
  std::size_t itemsize = 8;         ///< bytes per element (U: 4 bytes per character)
  std::vector<std::int64_t> shape;  ///< empty: a 0-d scalar (one element)
  std::vector<std::uint8_t> raw;    ///< size() * itemsize bytes
  std::string file, key;            ///< origin, for messages (may be empty)
  bool was_fortran_order = false;   ///< informational: the file stored it in Fortran order

  /// The dtype in NumPy's spelling with native byte order, e.g. "<f8", "|b1", "|S6", "<U4".
  std::string descr() const;
  /// Number of elements (product of the shape; 1 for a 0-d array).
  std::size_t size() const;
  std::size_t ndim() const { return shape.size(); }
  bool is_numeric() const { return kind != NpyKind::bytes && kind != NpyKind::unicode; }

  /// Every element converted (bool -> 0/1). InputError for string arrays.
  std::vector<double> as_double() const;
  std::vector<float> as_float() const;
  /// Integers and bools; floats only if every value is integral and in range; uint64 values
  /// above INT64_MAX are refused. InputError otherwise.
  std::vector<std::int64_t> as_int64() const;
  /// The single element of a numeric array with size() == 1 (0-d or one element).
  double scalar_double() const;
  /// The single string of an S or U array with size() == 1 (trailing NULs removed; U decoded
  /// to UTF-8). InputError for numeric arrays or several elements.
  std::string as_string() const;
  /// Every string of an S or U array, row-major.
  std::vector<std::string> as_strings() const;

  /// InputError unless the shape equals `want`; -1 in `want` matches any extent.
  void expect_shape(std::initializer_list<std::int64_t> want) const;
  void expect_shape(std::span<const std::int64_t> want) const;
  /// The shape as text, e.g. "(10475, 3)", "(3,)", "()".
  std::string shape_string() const;

  /// A 2-D numeric array as a matrix (a 1-D array as one column). InputError otherwise.
  Eigen::MatrixXd as_matrix() const;

  /// Throws InputError(file, "member <key>" or "", what).
  [[noreturn]] void fail(const std::string& what) const;
};

/// Arrays from values and a shape (product of the shape == values.size(), else Error).
NpyArray make_npy(std::span<const double> values, std::vector<std::int64_t> shape);
NpyArray make_npy(std::span<const float> values, std::vector<std::int64_t> shape);
NpyArray make_npy(std::span<const std::int64_t> values, std::vector<std::int64_t> shape);
NpyArray make_npy(std::span<const std::int32_t> values, std::vector<std::int64_t> shape);
NpyArray make_npy(std::span<const std::uint32_t> values, std::vector<std::int64_t> shape);
NpyArray make_npy(std::span<const std::uint8_t> values, std::vector<std::int64_t> shape);
/// A bool array (|b1).
NpyArray make_npy_bool(const std::vector<bool>& values, std::vector<std::int64_t> shape);
/// A 0-d numeric scalar (float64 or int64).
NpyArray make_npy_scalar(double value);
NpyArray make_npy_scalar(std::int64_t value);
/// A 0-d string: UTF-32 (U, as numpy's str) or bytes (S).
NpyArray make_npy_string(const std::string& utf8, bool as_bytes = false);

/// Decodes a complete .npy byte image. `file`/`key` name it in errors and are stored in the
/// result. InputError on a bad magic or version, a malformed header or one longer than NumPy
/// reads (10000 bytes), an unsupported dtype ("unsupported array encoding (object/pickled
/// array): <key>" for object arrays and pickles), negative or overflowing shapes, shapes of
/// more than 64 dimensions, or a data size that does not match the shape.
NpyArray parse_npy(std::span<const std::uint8_t> bytes, const std::string& file,
                   const std::string& key);
/// Encodes as .npy format 1.0 (2.0 if the header needs it), native byte order, C order.
std::vector<std::uint8_t> encode_npy(const NpyArray& array);

/// Reads one .npy file (key in messages: the file stem).
NpyArray read_npy(const std::filesystem::path& path);
/// Writes `<path>.tmp` and renames it to `path`. Throws Error on failure.
void write_npy(const std::filesystem::path& path, const NpyArray& array);

}  // namespace mogras::io
