#include "mogras/io/ply.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <unordered_set>

#ifdef __linux__
#include <sys/mman.h>
#endif

#include "mogras/core/error.hpp"
#include "mogras/io/mesh_io.hpp"
#include "text_scan.hpp"

namespace mogras::io {

namespace {

using uchar = unsigned char;

enum class Format { ascii, binary_le, binary_be };

// ---------------------------------------------------------------------------------------------
// Types

struct TypeSpec {
  std::string_view name, alias;
  PlyType type;
  std::size_t size;
  double lo, hi;  // representable range (integers); +-max for floats
};

constexpr TypeSpec kTypes[] = {
    {"char", "int8", PlyType::int8, 1, -128.0, 127.0},
    {"uchar", "uint8", PlyType::uint8, 1, 0.0, 255.0},
    {"short", "int16", PlyType::int16, 2, -32768.0, 32767.0},
    {"ushort", "uint16", PlyType::uint16, 2, 0.0, 65535.0},
    {"int", "int32", PlyType::int32, 4, -2147483648.0, 2147483647.0},
    {"uint", "uint32", PlyType::uint32, 4, 0.0, 4294967295.0},
    {"float", "float32", PlyType::float32, 4, -std::numeric_limits<float>::max(),
     std::numeric_limits<float>::max()},
    {"double", "float64", PlyType::float64, 8, -std::numeric_limits<double>::max(),
     std::numeric_limits<double>::max()},
};

const TypeSpec& spec(PlyType t) {
  return kTypes[static_cast<int>(t)];
}

bool parse_type(std::string_view s, PlyType& t) {
  for (const auto& k : kTypes)
    if (s == k.name || s == k.alias) {
      t = k.type;
      return true;
    }
  return false;
}

bool is_integer(PlyType t) {
  return t != PlyType::float32 && t != PlyType::float64;
}

// Calls f(T{}) with the C++ type of t.
template <class F>
decltype(auto) visit_type(PlyType t, F&& f) {
  switch (t) {
    case PlyType::int8:
      return f(std::int8_t{});
    case PlyType::uint8:
      return f(std::uint8_t{});
    case PlyType::int16:
      return f(std::int16_t{});
    case PlyType::uint16:
      return f(std::uint16_t{});
    case PlyType::int32:
      return f(std::int32_t{});
    case PlyType::uint32:
      return f(std::uint32_t{});
    case PlyType::float32:
      return f(float{});
    case PlyType::float64:
      break;
  }
  return f(double{});
}

// ---------------------------------------------------------------------------------------------
// Text helpers

// Shortest round-trip spelling of a number ("7", "0.25", "1e+300").
std::string num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

using detail::is_space;
using detail::quote;
using detail::Tokens;

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  Tokens t(line);
  std::string_view tok;
  while (t.next(tok)) out.push_back(tok);
  return out;
}

enum class Parse { ok, not_a_number, not_integer, out_of_range };

// Parses one ASCII value of type t (rounded to float for float32).
Parse parse_value(std::string_view tok, PlyType t, double& out) {
  if (tok.size() > 1 && tok[0] == '+' && tok[1] != '-') tok.remove_prefix(1);
  const char* b = tok.data();
  const char* e = b + tok.size();
  const TypeSpec& ts = spec(t);
  if (is_integer(t)) {
    std::int64_t v = 0;
    const auto r = std::from_chars(b, e, v);
    if (r.ptr == e && r.ec == std::errc()) {
      if (v < ts.lo || v > ts.hi) return Parse::out_of_range;
      out = static_cast<double>(v);
      return Parse::ok;
    }
    if (r.ptr == e && r.ec == std::errc::result_out_of_range) return Parse::out_of_range;
    // Integral values written with a decimal point ("3.0") are accepted.
    double d = 0;
    const auto rd = std::from_chars(b, e, d);
    if (rd.ptr != e || rd.ec != std::errc()) return Parse::not_a_number;
    if (!std::isfinite(d) || d != std::floor(d)) return Parse::not_integer;
    if (d < ts.lo || d > ts.hi) return Parse::out_of_range;
    out = d;
    return Parse::ok;
  }
  // float32 is parsed as float (one correct rounding, not decimal -> double -> float).
  auto finish = [&](auto v) {
    const auto r = std::from_chars(b, e, v);
    if (r.ptr != e || tok.empty()) return Parse::not_a_number;
    if (r.ec == std::errc::result_out_of_range) {
      // Underflow reads as the tiny value (or 0); overflow is an error.
      const double d = std::strtod(std::string(tok).c_str(), nullptr);
      if (!(std::abs(d) < 1.0)) return Parse::out_of_range;
      out = static_cast<double>(static_cast<decltype(v)>(d));
      return Parse::ok;
    }
    if (r.ec != std::errc()) return Parse::not_a_number;
    out = static_cast<double>(v);
    return Parse::ok;
  };
  return t == PlyType::float32 ? finish(0.0f) : finish(0.0);
}

std::string parse_problem(Parse p, std::string_view tok, PlyType t) {
  const std::string type(spec(t).name);
  switch (p) {
    case Parse::not_a_number:
      return "expected a " + type + " number, found " + quote(tok);
    case Parse::not_integer:
      return "expected an integer (" + type + "), found " + quote(tok);
    case Parse::out_of_range:
      return "value " + quote(tok) + " is out of range for " + type;
    case Parse::ok:
      break;
  }
  return "ok";
}

// ---------------------------------------------------------------------------------------------
// Header

struct Header {
  PlyData data;
  Format format = Format::ascii;
  std::size_t data_offset = 0;  // first byte after the end_header line
  std::size_t lines = 0;        // number of header lines
};

std::string header_where(std::size_t line) {
  return "header line " + std::to_string(line);
}

// Text after the keyword, without the single separator that follows it.
std::string after_keyword(std::string_view line, std::string_view keyword) {
  std::size_t i = line.find(keyword);
  std::string_view rest = line.substr(i + keyword.size());
  if (!rest.empty() && (rest[0] == ' ' || rest[0] == '\t')) rest.remove_prefix(1);
  return std::string(rest);
}

Header parse_header(std::string_view bytes, const std::string& file) {
  Header h;
  if (bytes.empty()) throw InputError(file, header_where(1), "empty file, expected 'ply' magic");
  std::size_t pos = 0, line_no = 0;
  bool have_format = false, ended = false;
  // Names seen so far (elements; properties of the last element): the duplicate checks stay
  // linear in the header (a search of the element list made a 2 MB header of 100,000
  // elements or properties take minutes).
  std::unordered_set<std::string> element_names, property_names;
  while (pos < bytes.size()) {
    const std::size_t nl = bytes.find('\n', pos);
    const std::size_t end = nl == std::string_view::npos ? bytes.size() : nl;
    std::string_view line = bytes.substr(pos, end - pos);
    pos = nl == std::string_view::npos ? bytes.size() : nl + 1;
    ++line_no;
    while (!line.empty() && is_space(line.back())) line.remove_suffix(1);
    const std::string where = header_where(line_no);
    if (line_no == 1) {
      if (line != "ply")
        throw InputError(file, where, "bad magic: expected 'ply', found " + quote(line));
      continue;
    }
    const auto tok = split(line);
    if (tok.empty()) continue;
    const std::string_view kw = tok[0];
    if (kw == "comment") {
      h.data.comments.push_back(after_keyword(line, kw));
    } else if (kw == "obj_info") {
      h.data.obj_info.push_back(after_keyword(line, kw));
    } else if (kw == "format") {
      if (have_format) throw InputError(file, where, "second format line");
      if (tok.size() != 3)
        throw InputError(file, where,
                         "expected 'format <ascii|binary_little_endian|"
                         "binary_big_endian> 1.0'");
      if (tok[1] == "ascii") {
        h.format = Format::ascii;
      } else if (tok[1] == "binary_little_endian") {
        h.format = Format::binary_le;
      } else if (tok[1] == "binary_big_endian") {
        h.format = Format::binary_be;
      } else {
        throw InputError(file, where,
                         "unknown format " + quote(tok[1]) +
                             ", expected ascii, binary_little_endian or binary_big_endian");
      }
      if (tok[2] != "1.0" && tok[2] != "1")
        throw InputError(file, where,
                         "unsupported PLY version " + quote(tok[2]) + ", expected 1.0");
      h.data.format = std::string(tok[1]);
      have_format = true;
    } else if (kw == "element") {
      if (tok.size() != 3) throw InputError(file, where, "expected 'element <name> <count>'");
      std::uint64_t count = 0;
      const auto r = std::from_chars(tok[2].data(), tok[2].data() + tok[2].size(), count);
      if (r.ec != std::errc() || r.ptr != tok[2].data() + tok[2].size())
        throw InputError(file, where,
                         "element count " + quote(tok[2]) + " is not a non-negative integer");
      if (!element_names.emplace(tok[1]).second)
        throw InputError(file, where, "duplicate element " + quote(tok[1]));
      property_names.clear();
      PlyElement e;
      e.name = std::string(tok[1]);
      e.count = count;
      h.data.elements.push_back(std::move(e));
    } else if (kw == "property") {
      if (h.data.elements.empty())
        throw InputError(file, where, "property before the first element line");
      PlyElement& e = h.data.elements.back();
      PlyProperty p;
      if (tok.size() >= 2 && tok[1] == "list") {
        if (tok.size() != 5)
          throw InputError(file, where, "expected 'property list <count type> <item type> <name>'");
        if (!parse_type(tok[2], p.count_type))
          throw InputError(file, where, "unknown list count type " + quote(tok[2]));
        if (!is_integer(p.count_type))
          throw InputError(file, where,
                           "list count type " + quote(tok[2]) + " is not an integer type");
        if (!parse_type(tok[3], p.type))
          throw InputError(file, where, "unknown list item type " + quote(tok[3]));
        p.is_list = true;
        p.name = std::string(tok[4]);
      } else {
        if (tok.size() != 3) throw InputError(file, where, "expected 'property <type> <name>'");
        if (!parse_type(tok[1], p.type))
          throw InputError(file, where, "unknown property type " + quote(tok[1]));
        p.name = std::string(tok[2]);
      }
      if (!property_names.insert(p.name).second)
        throw InputError(file, where,
                         "duplicate property " + quote(p.name) + " in element " + quote(e.name));
      e.properties.push_back(std::move(p));
    } else if (kw == "end_header") {
      if (tok.size() != 1) throw InputError(file, where, "unexpected text after end_header");
      ended = true;
      break;
    } else {
      if (bytes.find("end_header", pos) == std::string_view::npos)
        throw InputError(file, where,
                         "no end_header line: the header ends without one (this line, " +
                             quote(line) + ", is not a header line)");
      throw InputError(file, where,
                       "unknown header keyword " + quote(kw) +
                           ", expected format, comment, obj_info, element, property or "
                           "end_header");
    }
  }
  if (!ended)
    throw InputError(file, "header",
                     "no end_header line (file ends after " + std::to_string(line_no) + " lines)");
  if (!have_format) throw InputError(file, "header", "no format line");
  h.data_offset = pos;
  h.lines = line_no;
  for (auto& e : h.data.elements) {
    e.columns.resize(e.properties.size());
    e.list_offsets.resize(e.properties.size());
    e.list_values.resize(e.properties.size());
  }
  return h;
}

// ---------------------------------------------------------------------------------------------
// Binary data

inline std::uint16_t bswap(std::uint16_t v) {
  return __builtin_bswap16(v);
}
inline std::uint32_t bswap(std::uint32_t v) {
  return __builtin_bswap32(v);
}
inline std::uint64_t bswap(std::uint64_t v) {
  return __builtin_bswap64(v);
}

template <std::size_t N>
struct UintOf;
template <>
struct UintOf<2> {
  using type = std::uint16_t;
};
template <>
struct UintOf<4> {
  using type = std::uint32_t;
};
template <>
struct UintOf<8> {
  using type = std::uint64_t;
};

template <class T, bool Swap>
inline T load(const uchar* p) {
  T v;
  if constexpr (sizeof(T) == 1 || !Swap) {
    std::memcpy(&v, p, sizeof v);
  } else {
    typename UintOf<sizeof(T)>::type u;
    std::memcpy(&u, p, sizeof u);
    u = bswap(u);
    std::memcpy(&v, &u, sizeof v);
  }
  return v;
}

using ColumnFn = void (*)(const uchar* src, std::size_t stride, std::size_t n, double* out);
using ScalarFn = double (*)(const uchar* p);
using CountFn = std::int64_t (*)(const uchar* p);
using ItemsFn = void (*)(const uchar* p, std::size_t n, double* out);

template <class T, bool Swap>
void decode_column(const uchar* src, std::size_t stride, std::size_t n, double* out) {
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<double>(load<T, Swap>(src + i * stride));
}
template <class T, bool Swap>
double decode_scalar(const uchar* p) {
  return static_cast<double>(load<T, Swap>(p));
}
template <class T, bool Swap>
std::int64_t decode_count(const uchar* p) {
  return static_cast<std::int64_t>(load<T, Swap>(p));
}
template <class T, bool Swap>
void decode_items(const uchar* p, std::size_t n, double* out) {
  for (std::size_t i = 0; i < n; ++i)
    out[i] = static_cast<double>(load<T, Swap>(p + i * sizeof(T)));
}

ColumnFn column_fn(PlyType t, bool swap) {
  return visit_type(t, [swap](auto tag) -> ColumnFn {
    using T = decltype(tag);
    return swap ? &decode_column<T, true> : &decode_column<T, false>;
  });
}
ScalarFn scalar_fn(PlyType t, bool swap) {
  return visit_type(t, [swap](auto tag) -> ScalarFn {
    using T = decltype(tag);
    return swap ? &decode_scalar<T, true> : &decode_scalar<T, false>;
  });
}
CountFn count_fn(PlyType t, bool swap) {
  return visit_type(t, [swap](auto tag) -> CountFn {
    using T = decltype(tag);
    return swap ? &decode_count<T, true> : &decode_count<T, false>;
  });
}
ItemsFn items_fn(PlyType t, bool swap) {
  return visit_type(t, [swap](auto tag) -> ItemsFn {
    using T = decltype(tag);
    return swap ? &decode_items<T, true> : &decode_items<T, false>;
  });
}

std::string row_where(const PlyElement& e, std::size_t row) {
  return "element " + quote(e.name) + " row " + std::to_string(row);
}

// Large output arrays are written once right after allocation. Ask Linux for transparent
// huge pages on them, so that first touch costs one page fault per 2 MiB instead of one per
// 4 KiB (page faults dominate the load time of big meshes otherwise). Only a hint.
template <class V>
void reserve_fresh(V& v, std::size_t n) {
  v.reserve(n);
#ifdef __linux__
  constexpr std::uintptr_t kHuge = std::uintptr_t{1} << 21;
  const std::size_t bytes = n * sizeof(typename V::value_type);
  if (bytes >= 2 * kHuge) {
    const auto b = reinterpret_cast<std::uintptr_t>(v.data());
    const auto lo = (b + kHuge - 1) & ~(kHuge - 1);
    const auto hi = (b + bytes) & ~(kHuge - 1);
    if (hi > lo) ::madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
  }
#endif
}
template <class V>
void resize_fresh(V& v, std::size_t n) {
  reserve_fresh(v, n);
  v.resize(n);
}

// The decoding plan of one element of a binary file.
struct PropPlan {
  bool list = false;
  std::size_t size = 0;    // scalar size, or count size for a list
  std::size_t isize = 0;   // list item size
  std::size_t offset = 0;  // byte offset in the row (elements without lists)
  ColumnFn column = nullptr;
  ScalarFn scalar = nullptr;
  CountFn count = nullptr;
  ItemsFn items = nullptr;
};

struct Layout {
  std::vector<PropPlan> props;
  bool fixed = true;        // no list property: every row has `stride` bytes
  std::size_t stride = 0;   // fixed rows
  std::size_t min_row = 0;  // smallest possible row
};

Layout make_layout(const PlyElement& e, bool swap) {
  Layout l;
  for (const auto& p : e.properties) {
    PropPlan q;
    q.list = p.is_list;
    if (p.is_list) {
      q.size = spec(p.count_type).size;
      q.isize = spec(p.type).size;
      q.count = count_fn(p.count_type, swap);
      q.items = items_fn(p.type, swap);
      l.fixed = false;
    } else {
      q.size = spec(p.type).size;
      q.offset = l.stride;
      q.column = column_fn(p.type, swap);
      q.scalar = scalar_fn(p.type, swap);
      l.stride += q.size;
    }
    l.min_row += q.size;
    l.props.push_back(q);
  }
  return l;
}

[[noreturn]] void throw_truncated(const std::string& file, const PlyElement& e, std::size_t row,
                                  std::size_t k, std::size_t need, std::size_t left) {
  throw InputError(file, row_where(e, row),
                   "binary data truncated in property " + quote(e.properties[k].name) + ": need " +
                       std::to_string(need) + " bytes, " + std::to_string(left) +
                       " left (the header declares " + std::to_string(e.count) + " rows)");
}
[[noreturn]] void throw_negative_count(const std::string& file, const PlyElement& e,
                                       std::size_t row, std::size_t k, std::int64_t c) {
  throw InputError(
      file, row_where(e, row),
      "list " + quote(e.properties[k].name) + " has negative count " + std::to_string(c));
}
[[noreturn]] void throw_count_exceeds(const std::string& file, const PlyElement& e, std::size_t row,
                                      std::size_t k, std::uint64_t c, std::size_t left) {
  throw InputError(file, row_where(e, row),
                   "list " + quote(e.properties[k].name) + " count " + std::to_string(c) +
                       " exceeds the remaining file (" + std::to_string(left) +
                       " bytes left): truncated or corrupt data");
}

// Rows of fixed size: all `count` rows must be present.
void check_fixed_fits(const PlyElement& e, std::size_t stride, std::size_t avail,
                      const std::string& file) {
  if (stride == 0 || e.count <= avail / stride) return;
  const std::size_t row = avail / stride;
  throw InputError(file, row_where(e, row),
                   "binary data truncated: the header declares " + std::to_string(e.count) +
                       " rows of " + std::to_string(stride) + " bytes, the file holds " +
                       std::to_string(row) + " complete rows (" + std::to_string(avail) +
                       " bytes left)");
}

// Validating walk over the rows of an element with lists: finds truncation and bad counts,
// optionally records the CSR offsets of every list. Returns the bytes consumed.
std::size_t walk_variable(const PlyElement& e, const Layout& l, const uchar* base,
                          std::size_t avail, const std::string& file,
                          std::vector<std::vector<std::uint64_t>>* offsets) {
  const uchar* p = base;
  const uchar* const end = base + avail;
  const std::size_t np = l.props.size();
  for (std::size_t r = 0; r < e.count; ++r) {
    for (std::size_t k = 0; k < np; ++k) {
      const PropPlan& q = l.props[k];
      const auto left = static_cast<std::size_t>(end - p);
      if (left < q.size) throw_truncated(file, e, r, k, q.size, left);
      if (!q.list) {
        p += q.size;
        continue;
      }
      const std::int64_t c = q.count(p);
      p += q.size;
      if (c < 0) throw_negative_count(file, e, r, k, c);
      const auto rest = static_cast<std::size_t>(end - p);
      if (static_cast<std::uint64_t>(c) > rest / q.isize)
        throw_count_exceeds(file, e, r, k, static_cast<std::uint64_t>(c), rest);
      if (offsets) (*offsets)[k][r + 1] = (*offsets)[k][r] + static_cast<std::uint64_t>(c);
      p += static_cast<std::size_t>(c) * q.isize;
    }
  }
  return static_cast<std::size_t>(p - base);
}

constexpr std::size_t kBlock = 4096;  // rows decoded together (their bytes stay in cache)

// Elements whose properties are all scalars: decoded column by column in blocks of rows.
std::size_t decode_fixed(PlyElement& e, const Layout& l, const uchar* base, std::size_t avail,
                         const std::string& file) {
  if (l.stride == 0 || e.count == 0) return 0;
  check_fixed_fits(e, l.stride, avail, file);
  const std::size_t np = l.props.size();
  for (std::size_t k = 0; k < np; ++k) resize_fresh(e.columns[k], e.count);
  for (std::size_t b = 0; b < e.count; b += kBlock) {
    const std::size_t nb = std::min(kBlock, e.count - b);
    const uchar* src = base + b * l.stride;
    for (std::size_t k = 0; k < np; ++k)
      l.props[k].column(src + l.props[k].offset, l.stride, nb, e.columns[k].data() + b);
  }
  return e.count * l.stride;
}

// Elements with list properties: a validating pass computes the list offsets (and finds
// truncation and bad counts before anything large is allocated), then a decoding pass.
std::size_t decode_variable(PlyElement& e, const Layout& l, const uchar* base, std::size_t avail,
                            const std::string& file) {
  const std::size_t np = l.props.size();
  // Every row holds at least min_row (>= 1) bytes: if the count cannot fit, the walk throws
  // at the first missing row; nothing is allocated for it.
  if (e.count > avail / l.min_row) walk_variable(e, l, base, avail, file, nullptr);
  for (std::size_t k = 0; k < np; ++k)
    if (l.props[k].list) {
      resize_fresh(e.list_offsets[k], e.count + 1);
      e.list_offsets[k][0] = 0;
    }
  const std::size_t used = walk_variable(e, l, base, avail, file, &e.list_offsets);
  for (std::size_t k = 0; k < np; ++k) {
    if (l.props[k].list)
      resize_fresh(e.list_values[k], e.list_offsets[k][e.count]);
    else
      resize_fresh(e.columns[k], e.count);
  }
  const uchar* p = base;
  for (std::size_t r = 0; r < e.count; ++r) {
    for (std::size_t k = 0; k < np; ++k) {
      const PropPlan& q = l.props[k];
      if (!q.list) {
        e.columns[k][r] = q.scalar(p);
        p += q.size;
        continue;
      }
      const auto o = e.list_offsets[k][r];
      const std::size_t c = e.list_offsets[k][r + 1] - o;
      p += q.size;
      q.items(p, c, e.list_values[k].data() + o);
      p += c * q.isize;
    }
  }
  MOGRAS_ASSERT(static_cast<std::size_t>(p - base) == used);
  return used;
}

// Checks an element that is not needed and returns its size in bytes.
std::size_t skip_element(const PlyElement& e, const Layout& l, const uchar* base, std::size_t avail,
                         const std::string& file) {
  if (l.fixed) {
    check_fixed_fits(e, l.stride, avail, file);
    return e.count * l.stride;
  }
  return walk_variable(e, l, base, avail, file, nullptr);
}

bool swap_bytes(Format f) {
  const bool file_le = f == Format::binary_le;
  return file_le != (std::endian::native == std::endian::little);
}

void decode_binary(Header& h, std::string_view bytes, const std::string& file) {
  const bool swap = swap_bytes(h.format);
  const auto* base = reinterpret_cast<const uchar*>(bytes.data());
  std::size_t pos = h.data_offset;
  for (auto& e : h.data.elements) {
    const Layout l = make_layout(e, swap);
    const std::size_t avail = bytes.size() - pos;
    pos += l.fixed ? decode_fixed(e, l, base + pos, avail, file)
                   : decode_variable(e, l, base + pos, avail, file);
  }
}

// ---------------------------------------------------------------------------------------------
// ASCII data

class LineReader {
 public:
  LineReader(std::string_view text, std::size_t pos, std::size_t line_no)
      : text_(text), pos_(pos), line_no_(line_no) {}
  /// Next non-blank line; false at the end of the file.
  bool next(std::string_view& line) {
    while (pos_ < text_.size()) {
      const std::size_t nl = text_.find('\n', pos_);
      const std::size_t end = nl == std::string_view::npos ? text_.size() : nl;
      line = text_.substr(pos_, end - pos_);
      pos_ = nl == std::string_view::npos ? text_.size() : nl + 1;
      ++line_no_;
      for (char c : line)
        if (!is_space(c)) return true;
    }
    return false;
  }
  std::size_t line_no() const { return line_no_; }
  std::size_t bytes_left() const { return text_.size() - pos_; }

 private:
  std::string_view text_;
  std::size_t pos_, line_no_;
};

void decode_ascii(Header& h, std::string_view bytes, const std::string& file) {
  LineReader lines(bytes, h.data_offset, h.lines);
  for (auto& e : h.data.elements) {
    const std::size_t np = e.properties.size();
    if (np == 0) continue;  // rows without values occupy no text
    // Each row takes at least two bytes per property (a value and a blank or newline): bound
    // the reservation of every column by that. (Two bytes per row for each of the columns let
    // a 1.5 MB header of 20,000 properties reserve 80 GB.)
    const std::size_t reserve = std::min<std::size_t>(e.count, lines.bytes_left() / (2 * np) + 1);
    for (std::size_t k = 0; k < np; ++k) {
      if (e.properties[k].is_list) {
        e.list_offsets[k].reserve(reserve + 1);
        e.list_offsets[k].push_back(0);
        e.list_values[k].reserve(reserve * 3);
      } else {
        e.columns[k].reserve(reserve);
      }
    }
    std::string_view line, tok;
    for (std::size_t r = 0; r < e.count; ++r) {
      if (!lines.next(line))
        throw InputError(file, row_where(e, r),
                         "unexpected end of file (line " + std::to_string(lines.line_no()) +
                             "): the header declares " + std::to_string(e.count) + " rows");
      auto where = [&](std::size_t k) {
        return "line " + std::to_string(lines.line_no()) + " (" + row_where(e, r) + ", property " +
               quote(e.properties[k].name) + ")";
      };
      Tokens t(line);
      for (std::size_t k = 0; k < np; ++k) {
        const PlyProperty& p = e.properties[k];
        if (!t.next(tok)) throw InputError(file, where(k), "line ends early: expected a value");
        double v = 0;
        const PlyType first = p.is_list ? p.count_type : p.type;
        if (p.is_list && !tok.empty() && tok[0] == '-')
          throw InputError(file, where(k), "negative list count " + quote(tok));
        if (const Parse s = parse_value(tok, first, v); s != Parse::ok)
          throw InputError(file, where(k), parse_problem(s, tok, first));
        if (!p.is_list) {
          e.columns[k].push_back(v);
          continue;
        }
        const auto c = static_cast<std::uint64_t>(v);
        auto& vals = e.list_values[k];
        for (std::uint64_t i = 0; i < c; ++i) {
          if (!t.next(tok))
            throw InputError(file, where(k),
                             "list count " + std::to_string(c) + " but the line holds only " +
                                 std::to_string(i) + " items");
          if (const Parse s = parse_value(tok, p.type, v); s != Parse::ok)
            throw InputError(file, where(k),
                             "item " + std::to_string(i) + ": " + parse_problem(s, tok, p.type));
          vals.push_back(v);
        }
        e.list_offsets[k].push_back(vals.size());
      }
      if (t.next(tok))
        throw InputError(file,
                         "line " + std::to_string(lines.line_no()) + " (" + row_where(e, r) + ")",
                         "unexpected extra value " + quote(tok) + " after the last property");
    }
  }
  std::string_view line;
  if (lines.next(line))
    throw InputError(file, "line " + std::to_string(lines.line_no()),
                     "unexpected data after the last element: " + quote(line));
}

void decode(Header& h, std::string_view bytes, const std::string& file) {
  if (h.format == Format::ascii)
    decode_ascii(h, bytes, file);
  else
    decode_binary(h, bytes, file);
}

// ---------------------------------------------------------------------------------------------
// Mesh building, shared by mesh_from_ply and the direct binary path (same checks, same
// messages).

std::string where_vertex(std::size_t i) {
  return "vertex " + std::to_string(i);
}

// Property indices of the mesh attributes in the vertex element (-1: absent).
struct VertexProps {
  int xyz[3] = {-1, -1, -1};
  int rgba[4] = {-1, -1, -1, -1};
  bool rgba_float[4] = {false, false, false, false};
  int normal[3] = {-1, -1, -1};
  bool colors() const { return rgba[0] >= 0; }
  bool normals() const { return normal[0] >= 0; }
};

int scalar_prop(const PlyElement& v, const char* name, const std::string& context) {
  const int k = v.find(name);
  if (k >= 0 && v.properties[k].is_list)
    throw InputError(context, std::string("element 'vertex' property '") + name + "'",
                     "is a list, expected a scalar");
  return k;
}

// All of `names` or none of them; fills out[] with property indices.
bool prop_group(const PlyElement& v, std::initializer_list<const char*> names, int* out,
                const std::string& context) {
  std::size_t present = 0, i = 0;
  for (const char* n : names) present += (out[i++] = scalar_prop(v, n, context)) >= 0;
  if (present == 0) return false;
  if (present != names.size()) {
    std::string all, missing;
    i = 0;
    for (const char* n : names) {
      all += (all.empty() ? "" : ", ") + std::string(n);
      if (out[i++] < 0) missing += (missing.empty() ? "" : ", ") + std::string(n);
    }
    throw InputError(context, "element 'vertex'",
                     "missing property " + missing + " (need all of " + all + ")");
  }
  return true;
}

const PlyElement& vertex_element(const PlyData& ply, const std::string& context) {
  const PlyElement* v = ply.find("vertex");
  if (!v) throw InputError(context, "header", "no 'vertex' element");
  if (v->count > std::numeric_limits<std::uint32_t>::max())
    throw InputError(context, "element 'vertex'",
                     "too many vertices (" + std::to_string(v->count) + ") for 32-bit indices");
  return *v;
}

VertexProps vertex_props(const PlyElement& v, const std::string& context) {
  VertexProps vp;
  if (!prop_group(v, {"x", "y", "z"}, vp.xyz, context))
    throw InputError(context, "element 'vertex'", "missing properties x, y, z");
  if (prop_group(v, {"red", "green", "blue"}, vp.rgba, context)) {
    vp.rgba[3] = scalar_prop(v, "alpha", context);
    for (int j = 0; j < 4; ++j)
      vp.rgba_float[j] = vp.rgba[j] >= 0 && !is_integer(v.properties[vp.rgba[j]].type);
  }
  prop_group(v, {"nx", "ny", "nz"}, vp.normal, context);
  return vp;
}

Vec3f make_vertex(double x, double y, double z, std::size_t i, const std::string& context) {
  const Vec3f p(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  if (!p.allFinite())
    throw InputError(context, where_vertex(i),
                     "coordinate (" + num(x) + ", " + num(y) + ", " + num(z) + ") is not finite");
  return p;
}

std::uint8_t color_byte(double x, bool is_float, int channel, std::size_t i,
                        const std::string& context) {
  static const char* const kNames[] = {"red", "green", "blue", "alpha"};
  if (is_float) {
    if (!(x >= 0.0 && x <= 1.0))
      throw InputError(
          context, where_vertex(i),
          std::string("float colour '") + kNames[channel] + "' = " + num(x) + " outside 0..1");
    return static_cast<std::uint8_t>(std::round(x * 255.0));
  }
  if (!(x >= 0.0 && x <= 255.0))
    throw InputError(
        context, where_vertex(i),
        std::string("colour '") + kNames[channel] + "' = " + num(x) + " outside 0..255");
  return static_cast<std::uint8_t>(x);
}

Vec3f make_normal(double x, double y, double z, std::size_t i, const std::string& context) {
  const Vec3f n(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  if (!n.allFinite()) throw InputError(context, where_vertex(i), "normal is not finite");
  return n;
}

// The face index list, or -1 if the element has no rows.
int face_list_prop(const PlyElement& f, const std::string& context) {
  if (f.count == 0) return -1;
  int k = f.find("vertex_indices");
  if (k < 0) k = f.find("vertex_index");
  if (k < 0)
    throw InputError(context, "element 'face'",
                     "no 'vertex_indices' or 'vertex_index' list property");
  if (!f.properties[k].is_list)
    throw InputError(context, "element 'face' property '" + f.properties[k].name + "'",
                     "is a scalar, expected a list of vertex indices");
  return k;
}

[[noreturn]] void throw_face_size(std::size_t f, std::size_t n, const std::string& context) {
  throw InputError(context, "face " + std::to_string(f),
                   "has " + std::to_string(n) + " vertex indices, need at least 3");
}
[[noreturn]] void throw_face_index(std::size_t f, double d, std::size_t nv,
                                   const std::string& context) {
  throw InputError(context, "face " + std::to_string(f),
                   "vertex index " + num(d) + " out of range [0, " + std::to_string(nv) + ")");
}

// Checks one polygon and appends its fan triangulation (0, j, j+1).
void append_face(const double* idx, std::size_t n, std::size_t f, std::size_t nv,
                 const std::string& context, std::vector<Face>& faces) {
  if (n < 3) throw_face_size(f, n, context);
  if (n > kMaxPolygonVertices)
    throw InputError(context, "face " + std::to_string(f),
                     "polygon of " + std::to_string(n) + " vertices; at most " +
                         std::to_string(kMaxPolygonVertices) +
                         " per face are read (triangulate the mesh first)");
  const double limit = static_cast<double>(nv);
  for (std::size_t j = 0; j < n; ++j) {
    const double d = idx[j];
    if (!(d >= 0.0 && d < limit) || d != static_cast<double>(static_cast<std::uint32_t>(d)))
      throw_face_index(f, d, nv, context);
  }
  const auto i0 = static_cast<std::uint32_t>(idx[0]);
  for (std::size_t j = 1; j + 1 < n; ++j)
    faces.push_back(
        {i0, static_cast<std::uint32_t>(idx[j]), static_cast<std::uint32_t>(idx[j + 1])});
}

// ---------------------------------------------------------------------------------------------
// Direct binary path: the vertex and face elements decoded straight into the mesh.

// Vertex element without lists: blocks of rows are decoded into small double buffers (one
// per needed property), then converted and checked.
std::size_t direct_vertices(const PlyElement& v, const Layout& l, const uchar* base,
                            std::size_t avail, const std::string& file, const VertexProps& vp,
                            const std::vector<int>& extra, PlyMesh& out) {
  check_fixed_fits(v, l.stride, avail, file);
  const std::size_t nv = v.count;
  std::vector<int> need(vp.xyz, vp.xyz + 3);
  if (vp.colors()) need.insert(need.end(), vp.rgba, vp.rgba + 4);
  if (vp.normals()) need.insert(need.end(), vp.normal, vp.normal + 3);
  const std::size_t first_extra = need.size();
  need.insert(need.end(), extra.begin(), extra.end());
  std::vector<double> buf(need.size() * kBlock, 255.0);  // absent alpha reads as 255

  geometry::TriMesh& m = out.mesh;
  resize_fresh(m.vertices, nv);
  if (vp.colors()) resize_fresh(m.colors, nv);
  if (vp.normals()) resize_fresh(m.normals, nv);
  out.vertex_columns.resize(extra.size());
  for (auto& c : out.vertex_columns) resize_fresh(c, nv);

  for (std::size_t b = 0; b < nv; b += kBlock) {
    const std::size_t nb = std::min(kBlock, nv - b);
    const uchar* src = base + b * l.stride;
    for (std::size_t j = 0; j < need.size(); ++j)
      if (need[j] >= 0) {
        const PropPlan& q = l.props[need[j]];
        q.column(src + q.offset, l.stride, nb, buf.data() + j * kBlock);
      }
    const double* x = buf.data();
    for (std::size_t i = 0; i < nb; ++i)
      m.vertices[b + i] = make_vertex(x[i], x[kBlock + i], x[2 * kBlock + i], b + i, file);
    std::size_t col = 3;
    if (vp.colors()) {
      for (int c = 0; c < 4; ++c) {
        const double* s = buf.data() + (col + c) * kBlock;
        const bool f = vp.rgba_float[c];
        if (vp.rgba[c] >= 0 && !f && v.properties[vp.rgba[c]].type == PlyType::uint8) {
          for (std::size_t i = 0; i < nb; ++i) m.colors[b + i][c] = static_cast<std::uint8_t>(s[i]);
        } else {
          for (std::size_t i = 0; i < nb; ++i)
            m.colors[b + i][c] = color_byte(s[i], f, c, b + i, file);
        }
      }
      col += 4;
    }
    if (vp.normals()) {
      const double* s = buf.data() + col * kBlock;
      for (std::size_t i = 0; i < nb; ++i)
        m.normals[b + i] = make_normal(s[i], s[kBlock + i], s[2 * kBlock + i], b + i, file);
    }
    for (std::size_t j = 0; j < extra.size(); ++j)
      std::copy_n(buf.data() + (first_extra + j) * kBlock, nb, out.vertex_columns[j].data() + b);
  }
  return nv * l.stride;
}

// Face element holding only the index list with count type C and item type I.
template <class C, class I, bool Swap>
std::size_t direct_faces_only_list(const PlyElement& e, const uchar* base, std::size_t avail,
                                   const std::string& file, std::size_t nv,
                                   std::vector<Face>& faces) {
  reserve_fresh(faces, std::min(e.count, avail / sizeof(C)));
  const uchar* p = base;
  const uchar* const end = base + avail;
  std::uint32_t idx[std::numeric_limits<C>::max() + 1];
  for (std::size_t f = 0; f < e.count; ++f) {
    if (static_cast<std::size_t>(end - p) < sizeof(C))
      throw_truncated(file, e, f, 0, sizeof(C), static_cast<std::size_t>(end - p));
    const C c = load<C, Swap>(p);
    p += sizeof(C);
    if constexpr (std::is_signed_v<C>)
      if (c < 0) throw_negative_count(file, e, f, 0, c);
    const auto n = static_cast<std::size_t>(c);
    const auto rest = static_cast<std::size_t>(end - p);
    if (n > rest / sizeof(I)) throw_count_exceeds(file, e, f, 0, n, rest);
    if (n < 3) throw_face_size(f, n, file);
    for (std::size_t j = 0; j < n; ++j) {
      const I d = load<I, Swap>(p + j * sizeof(I));
      if constexpr (std::is_signed_v<I>)
        if (d < 0) throw_face_index(f, static_cast<double>(d), nv, file);
      if (static_cast<std::uint64_t>(d) >= nv)
        throw_face_index(f, static_cast<double>(d), nv, file);
      idx[j] = static_cast<std::uint32_t>(d);
    }
    for (std::size_t j = 1; j + 1 < n; ++j) faces.push_back({idx[0], idx[j], idx[j + 1]});
    p += n * sizeof(I);
  }
  return static_cast<std::size_t>(p - base);
}

template <bool Swap>
std::size_t direct_faces_fast(const PlyElement& e, const uchar* base, std::size_t avail,
                              const std::string& file, std::size_t nv, std::vector<Face>& faces) {
  const PlyProperty& p = e.properties[0];
  const bool c8 = p.count_type == PlyType::uint8;
  if (p.type == PlyType::int32)
    return c8 ? direct_faces_only_list<std::uint8_t, std::int32_t, Swap>(e, base, avail, file, nv,
                                                                         faces)
              : direct_faces_only_list<std::int8_t, std::int32_t, Swap>(e, base, avail, file, nv,
                                                                        faces);
  return c8 ? direct_faces_only_list<std::uint8_t, std::uint32_t, Swap>(e, base, avail, file, nv,
                                                                        faces)
            : direct_faces_only_list<std::int8_t, std::uint32_t, Swap>(e, base, avail, file, nv,
                                                                       faces);
}

// Any face element: other properties are skipped, the index list is checked and fanned.
std::size_t direct_faces(const PlyElement& e, const Layout& l, int k, const uchar* base,
                         std::size_t avail, const std::string& file, std::size_t nv, bool swap,
                         std::vector<Face>& faces) {
  const PlyProperty& lp = e.properties[k];
  if (e.properties.size() == 1 &&
      (lp.count_type == PlyType::uint8 || lp.count_type == PlyType::int8) &&
      (lp.type == PlyType::int32 || lp.type == PlyType::uint32))
    return swap ? direct_faces_fast<true>(e, base, avail, file, nv, faces)
                : direct_faces_fast<false>(e, base, avail, file, nv, faces);

  reserve_fresh(faces, std::min(e.count, avail / l.min_row));
  std::vector<double> items;
  const uchar* p = base;
  const uchar* const end = base + avail;
  for (std::size_t f = 0; f < e.count; ++f) {
    for (std::size_t j = 0; j < l.props.size(); ++j) {
      const PropPlan& q = l.props[j];
      const auto left = static_cast<std::size_t>(end - p);
      if (left < q.size) throw_truncated(file, e, f, j, q.size, left);
      if (!q.list) {
        p += q.size;
        continue;
      }
      const std::int64_t c = q.count(p);
      p += q.size;
      if (c < 0) throw_negative_count(file, e, f, j, c);
      const auto rest = static_cast<std::size_t>(end - p);
      const auto n = static_cast<std::uint64_t>(c);
      if (n > rest / q.isize) throw_count_exceeds(file, e, f, j, n, rest);
      if (static_cast<int>(j) == k) {
        items.resize(n);
        q.items(p, n, items.data());
        append_face(items.data(), n, f, nv, file, faces);
      }
      p += n * q.isize;
    }
  }
  return static_cast<std::size_t>(p - base);
}

std::vector<int> extra_vertex_props(const PlyElement& v, std::span<const std::string> names,
                                    const std::string& file) {
  std::vector<int> out;
  for (const auto& n : names) {
    const int k = scalar_prop(v, n.c_str(), file);
    if (k < 0) throw InputError(file, "element 'vertex'", "no property " + quote(n));
    out.push_back(k);
  }
  return out;
}

}  // namespace

// -----------------------------------------------------------------------------------------------

std::size_t ply_type_size(PlyType t) {
  return spec(t).size;
}
std::string_view ply_type_name(PlyType t) {
  return spec(t).name;
}

int PlyElement::find(const std::string& property) const {
  for (std::size_t i = 0; i < properties.size(); ++i)
    if (properties[i].name == property) return static_cast<int>(i);
  return -1;
}

const PlyElement* PlyData::find(const std::string& element) const {
  for (const auto& e : elements)
    if (e.name == element) return &e;
  return nullptr;
}

PlyData read_ply(const std::filesystem::path& path) {
  const std::string file = path.string();
  const FileBytes bytes = read_file_bytes(path);
  Header h = parse_header(bytes.view(), file);
  decode(h, bytes.view(), file);
  return std::move(h.data);
}

PlyData read_ply_header(const std::filesystem::path& path) {
  const std::string file = path.string();
  const RegularFile in(path);
  std::string buf;
  char chunk[1 << 16];
  for (std::uint64_t pos = 0; pos < in.size();) {
    const auto got =
        static_cast<std::size_t>(std::min<std::uint64_t>(sizeof chunk, in.size() - pos));
    in.read_at(pos, chunk, got, "header");
    pos += got;
    const std::size_t search_from = buf.size() > 16 ? buf.size() - 16 : 0;
    buf.append(chunk, got);
    if (buf.compare(0, 3, "ply") != 0) break;  // bad magic: parse_header reports it
    const std::size_t at = buf.find("\nend_header", search_from);
    if (at != std::string::npos) {
      const std::size_t nl = buf.find('\n', at + 1);
      if (nl != std::string::npos) {
        buf.resize(nl + 1);
        break;
      }
    }
  }
  return std::move(parse_header(buf, file).data);
}

geometry::TriMesh mesh_from_ply(const PlyData& ply, const std::string& context) {
  const PlyElement& v = vertex_element(ply, context);
  const VertexProps vp = vertex_props(v, context);
  const std::size_t nv = v.count;
  auto column = [&](int k) {
    MOGRAS_CHECK(v.columns.size() == v.properties.size() && v.columns[k].size() == nv,
                 context << ": vertex column '" << v.properties[k].name << "' holds "
                         << v.columns[k].size() << " values for " << nv << " vertices");
    return v.columns[k].data();
  };

  geometry::TriMesh m;
  const double* x = column(vp.xyz[0]);
  const double* y = column(vp.xyz[1]);
  const double* z = column(vp.xyz[2]);
  resize_fresh(m.vertices, nv);
  for (std::size_t i = 0; i < nv; ++i) m.vertices[i] = make_vertex(x[i], y[i], z[i], i, context);

  if (vp.colors()) {
    resize_fresh(m.colors, nv);
    for (int c = 0; c < 4; ++c) {
      if (vp.rgba[c] < 0) {
        for (std::size_t i = 0; i < nv; ++i) m.colors[i][c] = 255;
        continue;
      }
      const double* s = column(vp.rgba[c]);
      for (std::size_t i = 0; i < nv; ++i)
        m.colors[i][c] = color_byte(s[i], vp.rgba_float[c], c, i, context);
    }
  }

  if (vp.normals()) {
    const double* a = column(vp.normal[0]);
    const double* b = column(vp.normal[1]);
    const double* c = column(vp.normal[2]);
    resize_fresh(m.normals, nv);
    for (std::size_t i = 0; i < nv; ++i) m.normals[i] = make_normal(a[i], b[i], c[i], i, context);
  }

  const PlyElement* fe = ply.find("face");
  const int k = fe ? face_list_prop(*fe, context) : -1;
  if (k >= 0) {
    const auto& off = fe->list_offsets[k];
    const auto& idx = fe->list_values[k];
    MOGRAS_CHECK(off.size() == fe->count + 1 && off.back() == idx.size(),
                 context << ": face list layout inconsistent with the face count");
    std::size_t ntri = 0;
    for (std::size_t f = 0; f < fe->count; ++f) {
      const std::size_t n = off[f + 1] - off[f];
      if (n < 3) throw_face_size(f, n, context);
      ntri += n - 2;
    }
    reserve_fresh(m.faces, ntri);
    for (std::size_t f = 0; f < fe->count; ++f)
      append_face(idx.data() + off[f], off[f + 1] - off[f], f, nv, context, m.faces);
  }
  return m;
}

PlyMesh read_ply_mesh(const std::filesystem::path& path,
                      std::span<const std::string> vertex_columns) {
  const std::string file = path.string();
  const FileBytes bytes = read_file_bytes(path);
  Header h = parse_header(bytes.view(), file);
  const PlyElement& v = vertex_element(h.data, file);
  const VertexProps vp = vertex_props(v, file);
  const std::vector<int> extra = extra_vertex_props(v, vertex_columns, file);
  const int iv = static_cast<int>(&v - h.data.elements.data());
  int jf = -1;
  for (std::size_t e = 0; e < h.data.elements.size(); ++e)
    if (h.data.elements[e].name == "face") jf = static_cast<int>(e);
  const bool swap = swap_bytes(h.format);

  PlyMesh out;
  if (h.format == Format::ascii || !make_layout(v, swap).fixed || (jf >= 0 && jf < iv)) {
    // The general path: whole PlyData, then the mesh.
    decode(h, bytes.view(), file);
    out.mesh = mesh_from_ply(h.data, file);
    for (int k : extra) out.vertex_columns.push_back(std::move(h.data.elements[iv].columns[k]));
    return out;
  }
  const auto* base = reinterpret_cast<const uchar*>(bytes.view().data());
  std::size_t pos = h.data_offset;
  for (std::size_t e = 0; e < h.data.elements.size(); ++e) {
    const PlyElement& el = h.data.elements[e];
    const Layout l = make_layout(el, swap);
    const std::size_t avail = bytes.size() - pos;
    if (static_cast<int>(e) == iv) {
      pos += direct_vertices(el, l, base + pos, avail, file, vp, extra, out);
    } else if (static_cast<int>(e) == jf) {
      const int k = face_list_prop(el, file);
      pos += k < 0 ? 0
                   : direct_faces(el, l, k, base + pos, avail, file, v.count, swap, out.mesh.faces);
    } else {
      pos += skip_element(el, l, base + pos, avail, file);
    }
  }
  return out;
}

// -----------------------------------------------------------------------------------------------
// Writer

namespace {

template <class T>
void store_le(char*& p, T v) {
  if constexpr (sizeof(T) > 1 && std::endian::native != std::endian::little) {
    typename UintOf<sizeof(T)>::type u;
    std::memcpy(&u, &v, sizeof u);
    u = bswap(u);
    std::memcpy(p, &u, sizeof u);
  } else {
    std::memcpy(p, &v, sizeof v);
  }
  p += sizeof(T);
}

bool valid_name(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (is_space(c) || c == '\n' || static_cast<unsigned char>(c) < 32) return false;
  return true;
}

}  // namespace

void write_ply(const std::filesystem::path& path, const geometry::TriMesh& mesh,
               std::span<const PlyVertexProperty> extra, std::span<const std::string> comments) {
  const std::string file = path.string();
  mesh.validate("write_ply " + file);
  const std::size_t nv = mesh.num_vertices();
  const std::size_t nf = mesh.num_faces();
  MOGRAS_CHECK(nv <= static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()),
               "write_ply " << file << ": " << nv << " vertices exceed the int32 index range");
  const bool colors = !mesh.colors.empty();
  const bool normals = !mesh.normals.empty();

  std::vector<std::string> names = {"x", "y", "z"};
  if (colors) names.insert(names.end(), {"red", "green", "blue", "alpha"});
  if (normals) names.insert(names.end(), {"nx", "ny", "nz"});
  std::size_t stride = 12 + (colors ? 4 : 0) + (normals ? 12 : 0);
  for (const auto& x : extra) {
    MOGRAS_CHECK(valid_name(x.name),
                 "write_ply " << file << ": invalid property name '" << x.name << "'");
    MOGRAS_CHECK(std::find(names.begin(), names.end(), x.name) == names.end(),
                 "write_ply " << file << ": duplicate vertex property '" << x.name << "'");
    names.push_back(x.name);
    MOGRAS_CHECK(x.values.size() == nv, "write_ply " << file << ": property '" << x.name << "' has "
                                                     << x.values.size() << " values for " << nv
                                                     << " vertices");
    const TypeSpec& ts = spec(x.type);
    for (std::size_t i = 0; i < nv; ++i) {
      const double val = x.values[i];
      if (is_integer(x.type)) {
        MOGRAS_CHECK(val >= ts.lo && val <= ts.hi && val == std::floor(val),
                     "write_ply " << file << ": property '" << x.name << "' vertex " << i
                                  << " value " << val << " is not representable as " << ts.name);
      } else if (x.type == PlyType::float32) {
        MOGRAS_CHECK(!(std::abs(val) > ts.hi) || std::isinf(val),
                     "write_ply " << file << ": property '" << x.name << "' vertex " << i
                                  << " value " << val << " overflows float");
      }
    }
    stride += ts.size;
  }
  for (const auto& c : comments)
    MOGRAS_CHECK(c.find_first_of("\r\n") == std::string::npos,
                 "write_ply " << file << ": comment contains a line break");

  std::string header = "ply\nformat binary_little_endian 1.0\n";
  for (const auto& c : comments) header += "comment " + c + "\n";
  header += "element vertex " + std::to_string(nv) + "\n";
  header += "property float x\nproperty float y\nproperty float z\n";
  if (colors)
    header +=
        "property uchar red\nproperty uchar green\nproperty uchar blue\n"
        "property uchar alpha\n";
  if (normals) header += "property float nx\nproperty float ny\nproperty float nz\n";
  for (const auto& x : extra)
    header += "property " + std::string(ply_type_name(x.type)) + " " + x.name + "\n";
  header += "element face " + std::to_string(nf) + "\n";
  header += "property list uchar int vertex_indices\nend_header\n";

  std::string out;
  out.resize(header.size() + nv * stride + nf * 13);
  std::memcpy(out.data(), header.data(), header.size());
  char* p = out.data() + header.size();
  for (std::size_t i = 0; i < nv; ++i) {
    for (int j = 0; j < 3; ++j) store_le<float>(p, mesh.vertices[i][j]);
    if (colors)
      for (int j = 0; j < 4; ++j) store_le<std::uint8_t>(p, mesh.colors[i][j]);
    if (normals)
      for (int j = 0; j < 3; ++j) store_le<float>(p, mesh.normals[i][j]);
    for (const auto& x : extra) {
      const double val = x.values[i];
      visit_type(x.type, [&](auto tag) {
        using T = decltype(tag);
        store_le<T>(p, static_cast<T>(val));
      });
    }
  }
  for (std::size_t f = 0; f < nf; ++f) {
    store_le<std::uint8_t>(p, 3);
    for (int j = 0; j < 3; ++j)
      store_le<std::int32_t>(p, static_cast<std::int32_t>(mesh.faces[f][j]));
  }
  MOGRAS_ASSERT(p == out.data() + out.size());
  write_file_atomic(path, out);
}

}  // namespace mogras::io
