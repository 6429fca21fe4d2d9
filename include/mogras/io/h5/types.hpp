#pragma once
// Element types the HDF5 layer reads and writes. Files store little-endian standard types
// (H5T_STD_I32LE, H5T_IEEE_F64LE, ...) and fixed-length UTF-8 strings.
// The HDF5 layer: docs/architecture.md (io/h5); the file mogras writes: docs/output-format.md.
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <type_traits>

namespace mogras::io::h5 {

enum class DType { i8, u8, i16, u16, i32, u32, i64, u64, f32, f64, string };

/// The numeric element types with a fixed HDF5 mapping.
template <class T>
concept Numeric = std::same_as<T, std::int8_t> || std::same_as<T, std::uint8_t> ||
    std::same_as<T, std::int16_t> || std::same_as<T, std::uint16_t> ||
    std::same_as<T, std::int32_t> || std::same_as<T, std::uint32_t> ||
    std::same_as<T, std::int64_t> || std::same_as<T, std::uint64_t> || std::same_as<T, float> ||
    std::same_as<T, double>;

template <Numeric T>
constexpr DType dtype_of() {
  if constexpr (std::is_same_v<T, std::int8_t>)
    return DType::i8;
  else if constexpr (std::is_same_v<T, std::uint8_t>)
    return DType::u8;
  else if constexpr (std::is_same_v<T, std::int16_t>)
    return DType::i16;
  else if constexpr (std::is_same_v<T, std::uint16_t>)
    return DType::u16;
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return DType::i32;
  else if constexpr (std::is_same_v<T, std::uint32_t>)
    return DType::u32;
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return DType::i64;
  else if constexpr (std::is_same_v<T, std::uint64_t>)
    return DType::u64;
  else if constexpr (std::is_same_v<T, float>)
    return DType::f32;
  else
    return DType::f64;
}

/// "int32", "float64", "string", ...
std::string_view dtype_name(DType t);
/// Bytes per element (0 for strings, whose size is per dataset).
std::size_t dtype_size(DType t);
/// True when every value of `from` is exactly representable in `to` (reads convert only then).
bool converts_losslessly(DType from, DType to);

}  // namespace mogras::io::h5
