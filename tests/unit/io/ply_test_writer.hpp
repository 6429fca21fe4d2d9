#pragma once
// An independent, plain PLY writer for the tests: writes any element/property layout in ASCII,
// binary little-endian or binary big-endian, assembling every byte by hand (shift-based
// byte order, no memcpy of multi-byte values), so the reader is checked against a second
// implementation of the format.
#include <bit>
#include <charconv>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "mogras/io/ply.hpp"

namespace mogras::test {

struct TProp {
  std::string name;
  io::PlyType type = io::PlyType::float32;
  bool list = false;
  io::PlyType count_type = io::PlyType::uint8;
};

struct TElem {
  std::string name;
  std::vector<TProp> props;
  /// rows[r][k]: the values of property k in row r (one for a scalar, the items for a list).
  std::vector<std::vector<std::vector<double>>> rows;
};

enum class TFormat { ascii, le, be };

inline const char* format_name(TFormat f) {
  return f == TFormat::ascii ? "ascii"
         : f == TFormat::le  ? "binary_little_endian"
                             : "binary_big_endian";
}

inline std::uint64_t raw_bits(io::PlyType t, double v) {
  using io::PlyType;
  switch (t) {
    case PlyType::int8:
      return static_cast<std::uint8_t>(static_cast<std::int8_t>(v));
    case PlyType::uint8:
      return static_cast<std::uint8_t>(v);
    case PlyType::int16:
      return static_cast<std::uint16_t>(static_cast<std::int16_t>(v));
    case PlyType::uint16:
      return static_cast<std::uint16_t>(v);
    case PlyType::int32:
      return static_cast<std::uint32_t>(static_cast<std::int32_t>(v));
    case PlyType::uint32:
      return static_cast<std::uint32_t>(v);
    case PlyType::float32:
      return std::bit_cast<std::uint32_t>(static_cast<float>(v));
    case PlyType::float64:
      return std::bit_cast<std::uint64_t>(v);
  }
  return 0;
}

inline void put_value(std::string& out, io::PlyType t, double v, TFormat f) {
  if (f == TFormat::ascii) {
    if (!out.empty() && out.back() != '\n') out += ' ';
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, r.ptr);
    return;
  }
  const std::size_t n = io::ply_type_size(t);
  const std::uint64_t bits = raw_bits(t, v);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t byte = f == TFormat::le ? i : n - 1 - i;
    out += static_cast<char>((bits >> (8 * byte)) & 0xff);
  }
}

/// The header lines (without "ply" and "format") may be extended with `extra_header`.
inline std::string make_ply(const std::vector<TElem>& elems, TFormat f,
                            const std::string& extra_header = "", const char* eol = "\n") {
  std::string h = std::string("ply") + eol + "format " + format_name(f) + " 1.0" + eol;
  h += extra_header;
  for (const auto& e : elems) {
    h += "element " + e.name + " " + std::to_string(e.rows.size()) + eol;
    for (const auto& p : e.props) {
      h += "property ";
      if (p.list) h += "list " + std::string(io::ply_type_name(p.count_type)) + " ";
      h += std::string(io::ply_type_name(p.type)) + " " + p.name + eol;
    }
  }
  h += std::string("end_header") + eol;
  std::string body;
  for (const auto& e : elems) {
    for (const auto& row : e.rows) {
      for (std::size_t k = 0; k < e.props.size(); ++k) {
        const auto& p = e.props[k];
        if (p.list) put_value(body, p.count_type, static_cast<double>(row[k].size()), f);
        for (double v : row[k]) put_value(body, p.type, v, f);
      }
      if (f == TFormat::ascii) body += eol;
    }
  }
  return h + body;
}

inline void write_bytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace mogras::test
