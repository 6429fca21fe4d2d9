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

#include "mogras/core/error.hpp"
#include "mogras/io/mesh_io.hpp"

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

std::string quote(std::string_view s) {
  std::string q = "'";
  const std::size_t n = std::min<std::size_t>(s.size(), 40);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    q += (c >= 32 && c < 127) ? static_cast<char>(c) : '?';
  }
  if (s.size() > n) q += "...";
  return q + "'";
}

// Shortest round-trip spelling of a number ("7", "0.25", "1e+300").
std::string num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

// Splits a line on blanks.
class Tokens {
 public:
  explicit Tokens(std::string_view s) : s_(s) {}
  bool next(std::string_view& tok) {
    while (i_ < s_.size() && is_space(s_[i_])) ++i_;
    if (i_ >= s_.size()) return false;
    const std::size_t b = i_;
    while (i_ < s_.size() && !is_space(s_[i_])) ++i_;
    tok = s_.substr(b, i_ - b);
    return true;
  }
  std::string_view rest() const { return s_.substr(std::min(i_, s_.size())); }

 private:
  std::string_view s_;
  std::size_t i_ = 0;
};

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
      for (const auto& e : h.data.elements)
        if (e.name == tok[1]) throw InputError(file, where, "duplicate element " + quote(tok[1]));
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
      if (e.find(p.name) >= 0)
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

// Elements whose properties are all scalars: fixed row size, decoded column by column in
// blocks of rows that stay in cache.
std::size_t decode_fixed(PlyElement& e, const uchar* base, std::size_t avail, bool swap,
                         const std::string& file) {
  const std::size_t np = e.properties.size();
  std::vector<std::size_t> offset(np);
  std::vector<ColumnFn> fn(np);
  std::size_t stride = 0;
  for (std::size_t k = 0; k < np; ++k) {
    offset[k] = stride;
    stride += spec(e.properties[k].type).size;
    fn[k] = column_fn(e.properties[k].type, swap);
  }
  if (stride == 0 || e.count == 0) return 0;
  if (e.count > avail / stride) {
    const std::size_t row = avail / stride;
    throw InputError(file, row_where(e, row),
                     "binary data truncated: the header declares " + std::to_string(e.count) +
                         " rows of " + std::to_string(stride) + " bytes, the file holds " +
                         std::to_string(row) + " complete rows (" + std::to_string(avail) +
                         " bytes left)");
  }
  for (std::size_t k = 0; k < np; ++k) e.columns[k].resize(e.count);
  constexpr std::size_t kBlock = 4096;
  for (std::size_t b = 0; b < e.count; b += kBlock) {
    const std::size_t nb = std::min(kBlock, e.count - b);
    const uchar* src = base + b * stride;
    for (std::size_t k = 0; k < np; ++k)
      fn[k](src + offset[k], stride, nb, e.columns[k].data() + b);
  }
  return e.count * stride;
}

struct PropPlan {
  bool list = false;
  std::size_t size = 0;   // scalar size, or count size for a list
  std::size_t isize = 0;  // list item size
  ScalarFn scalar = nullptr;
  CountFn count = nullptr;
  ItemsFn items = nullptr;
};

// Elements with list properties: a validating pass computes the list offsets (and finds
// truncation and bad counts before anything large is allocated), then a decoding pass.
std::size_t decode_variable(PlyElement& e, const uchar* base, std::size_t avail, bool swap,
                            const std::string& file) {
  const std::size_t np = e.properties.size();
  std::vector<PropPlan> plan(np);
  std::size_t min_row = 0;
  for (std::size_t k = 0; k < np; ++k) {
    const PlyProperty& p = e.properties[k];
    PropPlan& q = plan[k];
    q.list = p.is_list;
    if (p.is_list) {
      q.size = spec(p.count_type).size;
      q.isize = spec(p.type).size;
      q.count = count_fn(p.count_type, swap);
      q.items = items_fn(p.type, swap);
    } else {
      q.size = spec(p.type).size;
      q.scalar = scalar_fn(p.type, swap);
    }
    min_row += q.size;
  }
  // Every row holds at least min_row (>= 1) bytes: if the count cannot fit, the walk below
  // throws at the first missing row without storing anything.
  const bool store = e.count <= avail / min_row;
  if (store)
    for (std::size_t k = 0; k < np; ++k)
      if (plan[k].list) e.list_offsets[k].assign(e.count + 1, 0);

  const uchar* p = base;
  const uchar* const end = base + avail;
  auto truncated = [&](std::size_t row, std::size_t k, std::size_t need) {
    throw InputError(file, row_where(e, row),
                     "binary data truncated in property " + quote(e.properties[k].name) +
                         ": need " + std::to_string(need) + " bytes, " + std::to_string(end - p) +
                         " left (the header declares " + std::to_string(e.count) + " rows)");
  };
  for (std::size_t r = 0; r < e.count; ++r) {
    for (std::size_t k = 0; k < np; ++k) {
      const PropPlan& q = plan[k];
      if (static_cast<std::size_t>(end - p) < q.size) truncated(r, k, q.size);
      if (!q.list) {
        p += q.size;
        continue;
      }
      const std::int64_t c = q.count(p);
      p += q.size;
      if (c < 0)
        throw InputError(
            file, row_where(e, r),
            "list " + quote(e.properties[k].name) + " has negative count " + std::to_string(c));
      const std::size_t left = static_cast<std::size_t>(end - p);
      if (static_cast<std::uint64_t>(c) > left / q.isize)
        throw InputError(file, row_where(e, r),
                         "list " + quote(e.properties[k].name) + " count " + std::to_string(c) +
                             " exceeds the remaining file (" + std::to_string(left) +
                             " bytes left): truncated or corrupt data");
      if (store) e.list_offsets[k][r + 1] = e.list_offsets[k][r] + static_cast<std::uint64_t>(c);
      p += static_cast<std::size_t>(c) * q.isize;
    }
  }
  MOGRAS_ASSERT(store || e.count == 0);

  for (std::size_t k = 0; k < np; ++k) {
    if (plan[k].list)
      e.list_values[k].resize(e.list_offsets[k][e.count]);
    else
      e.columns[k].resize(e.count);
  }
  p = base;
  for (std::size_t r = 0; r < e.count; ++r) {
    for (std::size_t k = 0; k < np; ++k) {
      const PropPlan& q = plan[k];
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
  return static_cast<std::size_t>(p - base);
}

void decode_binary(Header& h, std::string_view bytes, const std::string& file) {
  const bool file_le = h.format == Format::binary_le;
  const bool host_le = std::endian::native == std::endian::little;
  const bool swap = file_le != host_le;
  const auto* base = reinterpret_cast<const uchar*>(bytes.data());
  std::size_t pos = h.data_offset;
  for (auto& e : h.data.elements) {
    const bool has_list = std::any_of(e.properties.begin(), e.properties.end(),
                                      [](const PlyProperty& p) { return p.is_list; });
    const std::size_t avail = bytes.size() - pos;
    pos += has_list ? decode_variable(e, base + pos, avail, swap, file)
                    : decode_fixed(e, base + pos, avail, swap, file);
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
    // Each row takes at least two bytes (a value and a newline): bound the reservation.
    const std::size_t reserve = std::min<std::size_t>(e.count, lines.bytes_left() / 2 + 1);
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

std::string where_vertex(std::size_t i) {
  return "vertex " + std::to_string(i);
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
  if (h.format == Format::ascii)
    decode_ascii(h, bytes.view(), file);
  else
    decode_binary(h, bytes.view(), file);
  return std::move(h.data);
}

PlyData read_ply_header(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(st)) throw InputError(file, "", "file not found");
  if (std::filesystem::is_directory(st))
    throw InputError(file, "", "is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(file, "", "cannot open");
  std::string buf;
  char chunk[1 << 16];
  for (;;) {
    in.read(chunk, sizeof chunk);
    const auto got = static_cast<std::size_t>(in.gcount());
    if (got == 0) break;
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
  const PlyElement* ve = ply.find("vertex");
  if (!ve) throw InputError(context, "header", "no 'vertex' element");
  const PlyElement& v = *ve;
  const std::size_t nv = v.count;
  if (nv > std::numeric_limits<std::uint32_t>::max())
    throw InputError(context, "element 'vertex'",
                     "too many vertices (" + std::to_string(nv) + ") for 32-bit indices");
  auto column = [&](const char* name) -> const double* {
    const int k = v.find(name);
    if (k < 0) return nullptr;
    if (v.properties[k].is_list)
      throw InputError(context, std::string("element 'vertex' property '") + name + "'",
                       "is a list, expected a scalar");
    MOGRAS_CHECK(v.columns.size() == v.properties.size() && v.columns[k].size() == nv,
                 context << ": vertex column '" << name << "' holds " << v.columns[k].size()
                         << " values for " << nv << " vertices");
    return v.columns[k].data();
  };
  // All of names or none of them.
  auto group = [&](std::initializer_list<const char*> names, std::vector<const double*>& out) {
    out.clear();
    for (const char* n : names) out.push_back(column(n));
    const auto present =
        std::count_if(out.begin(), out.end(), [](auto* c) { return c != nullptr; });
    if (present == 0) return false;
    if (present != static_cast<long>(out.size())) {
      std::string all, missing;
      std::size_t i = 0;
      for (const char* n : names) {
        all += (all.empty() ? "" : ", ") + std::string(n);
        if (!out[i++]) missing += (missing.empty() ? "" : ", ") + std::string(n);
      }
      throw InputError(context, "element 'vertex'",
                       "missing property " + missing + " (need all of " + all + ")");
    }
    return true;
  };

  geometry::TriMesh m;
  std::vector<const double*> c;
  if (!group({"x", "y", "z"}, c))
    throw InputError(context, "element 'vertex'", "missing properties x, y, z");
  m.vertices.resize(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    const Vec3f p(static_cast<float>(c[0][i]), static_cast<float>(c[1][i]),
                  static_cast<float>(c[2][i]));
    if (!p.allFinite())
      throw InputError(context, where_vertex(i),
                       "coordinate (" + num(c[0][i]) + ", " + num(c[1][i]) + ", " + num(c[2][i]) +
                           ") is not finite");
    m.vertices[i] = p;
  }

  if (group({"red", "green", "blue"}, c)) {
    const double* alpha = column("alpha");
    c.push_back(alpha);
    static const char* const kNames[] = {"red", "green", "blue", "alpha"};
    bool is_float[4];
    for (int j = 0; j < 4; ++j)
      is_float[j] = c[j] && !is_integer(v.properties[v.find(kNames[j])].type);
    m.colors.resize(nv);
    for (std::size_t i = 0; i < nv; ++i) {
      for (int j = 0; j < 4; ++j) {
        if (!c[j]) {
          m.colors[i][j] = 255;
          continue;
        }
        double x = c[j][i];
        if (is_float[j]) {
          if (!(x >= 0.0 && x <= 1.0))
            throw InputError(
                context, where_vertex(i),
                std::string("float colour '") + kNames[j] + "' = " + num(x) + " outside 0..1");
          x = std::round(x * 255.0);
        } else if (!(x >= 0.0 && x <= 255.0)) {
          throw InputError(
              context, where_vertex(i),
              std::string("colour '") + kNames[j] + "' = " + num(x) + " outside 0..255");
        }
        m.colors[i][j] = static_cast<std::uint8_t>(x);
      }
    }
  }

  if (group({"nx", "ny", "nz"}, c)) {
    m.normals.resize(nv);
    for (std::size_t i = 0; i < nv; ++i) {
      const Vec3f n(static_cast<float>(c[0][i]), static_cast<float>(c[1][i]),
                    static_cast<float>(c[2][i]));
      if (!n.allFinite()) throw InputError(context, where_vertex(i), "normal is not finite");
      m.normals[i] = n;
    }
  }

  const PlyElement* fe = ply.find("face");
  if (fe && fe->count > 0) {
    int k = fe->find("vertex_indices");
    if (k < 0) k = fe->find("vertex_index");
    if (k < 0)
      throw InputError(context, "element 'face'",
                       "no 'vertex_indices' or 'vertex_index' list property");
    if (!fe->properties[k].is_list)
      throw InputError(context, "element 'face' property '" + fe->properties[k].name + "'",
                       "is a scalar, expected a list of vertex indices");
    const auto& off = fe->list_offsets[k];
    const auto& idx = fe->list_values[k];
    MOGRAS_CHECK(off.size() == fe->count + 1 && off.back() == idx.size(),
                 context << ": face list layout inconsistent with the face count");
    std::size_t ntri = 0;
    for (std::size_t f = 0; f < fe->count; ++f) {
      const std::size_t n = off[f + 1] - off[f];
      if (n < 3)
        throw InputError(context, "face " + std::to_string(f),
                         "has " + std::to_string(n) + " vertex indices, need at least 3");
      ntri += n - 2;
    }
    m.faces.resize(ntri);
    const double limit = static_cast<double>(nv);
    std::size_t t = 0;
    for (std::size_t f = 0; f < fe->count; ++f) {
      const double* p = idx.data() + off[f];
      const std::size_t n = off[f + 1] - off[f];
      for (std::size_t j = 0; j < n; ++j) {
        const double d = p[j];
        if (!(d >= 0.0 && d < limit) || d != static_cast<double>(static_cast<std::uint32_t>(d)))
          throw InputError(
              context, "face " + std::to_string(f),
              "vertex index " + num(d) + " out of range [0, " + std::to_string(nv) + ")");
      }
      const auto i0 = static_cast<std::uint32_t>(p[0]);
      for (std::size_t j = 1; j + 1 < n; ++j)
        m.faces[t++] = {i0, static_cast<std::uint32_t>(p[j]), static_cast<std::uint32_t>(p[j + 1])};
    }
  }
  return m;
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
