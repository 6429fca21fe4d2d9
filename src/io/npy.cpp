#include "mogras/io/npy.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <string_view>

#include "mogras/core/error.hpp"
#include "mogras/io/mesh_io.hpp"

namespace mogras::io {

namespace {

constexpr bool kHostLittle = std::endian::native == std::endian::little;
constexpr std::uint8_t kMagic[6] = {0x93, 'N', 'U', 'M', 'P', 'Y'};
/// NumPy's own reader refuses headers longer than this (np.load's max_header_size); only
/// structured dtypes, which are refused anyway, come near it. A bound keeps a hostile header
/// (a shape of millions of extents) from costing memory and time before it is refused.
constexpr std::size_t kMaxHeaderBytes = 10000;
/// NumPy arrays have at most 32 dimensions (64 since NumPy 2.0).
constexpr std::size_t kMaxDims = 64;

std::string where_of(const std::string& key) {
  return key.empty() ? std::string() : "array '" + key + "'";
}

[[noreturn]] void fail_at(const std::string& file, const std::string& key,
                          const std::string& what) {
  throw InputError(file, where_of(key), what);
}

std::string pickled_message(const std::string& key) {
  return "unsupported array encoding (object/pickled array): " + key;
}

// ---- the header: a Python dict literal ---------------------------------------------------

struct PyValue {
  enum class Type { str, integer, boolean, none, tuple, list, dict } type = Type::none;
  std::string str;
  std::int64_t integer = 0;
  bool boolean = false;
  std::vector<PyValue> items;  ///< tuple/list items; dict: key, value, key, value, ...
};

class LiteralParser {
 public:
  LiteralParser(std::string_view text, const std::string& file, const std::string& key)
      : s_(text), file_(file), key_(key) {}

  PyValue parse_all() {
    PyValue v = value(0);
    skip_ws();
    if (p_ != s_.size()) error("unexpected text after the header dictionary");
    return v;
  }

 private:
  [[noreturn]] void error(const std::string& what) const {
    std::ostringstream os;
    os << "malformed .npy header at character " << p_ << ": " << what << " (header: \""
       << s_.substr(0, 200) << "\")";
    fail_at(file_, key_, os.str());
  }
  void skip_ws() {
    while (p_ < s_.size() && (s_[p_] == ' ' || s_[p_] == '\t' || s_[p_] == '\n' || s_[p_] == '\r' ||
                              s_[p_] == '\f' || s_[p_] == '\v'))
      ++p_;
  }
  bool eat(char c) {
    skip_ws();
    if (p_ < s_.size() && s_[p_] == c) {
      ++p_;
      return true;
    }
    return false;
  }
  bool word(std::string_view w) {
    if (s_.substr(p_, w.size()) != w) return false;
    const std::size_t e = p_ + w.size();
    if (e < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[e])) || s_[e] == '_'))
      return false;
    p_ = e;
    return true;
  }

  PyValue value(int depth) {
    if (depth > 16) error("nesting too deep");
    skip_ws();
    if (p_ >= s_.size()) error("unexpected end of header");
    const char c = s_[p_];
    PyValue v;
    if (c == '\'' || c == '"') {
      v.type = PyValue::Type::str;
      v.str = string_literal();
    } else if (c == '{') {
      ++p_;
      v.type = PyValue::Type::dict;
      while (!eat('}')) {
        v.items.push_back(value(depth + 1));
        if (!eat(':')) error("expected ':' after a dictionary key");
        v.items.push_back(value(depth + 1));
        if (!eat(',')) {
          if (!eat('}')) error("expected ',' or '}' in the dictionary");
          break;
        }
      }
    } else if (c == '(' || c == '[') {
      const char close = c == '(' ? ')' : ']';
      ++p_;
      v.type = c == '(' ? PyValue::Type::tuple : PyValue::Type::list;
      bool comma = false;
      while (!eat(close)) {
        v.items.push_back(value(depth + 1));
        if (!eat(',')) {
          if (!eat(close)) error(std::string("expected ',' or '") + close + "'");
          break;
        }
        comma = true;
      }
      // Python: "(x)" is x itself, not a tuple; "(x,)" and "()" are tuples.
      if (c == '(' && v.items.size() == 1 && !comma) return v.items[0];
    } else if (c == '-' || c == '+' || std::isdigit(static_cast<unsigned char>(c))) {
      v.type = PyValue::Type::integer;
      v.integer = integer_literal();
    } else if (word("True")) {
      v.type = PyValue::Type::boolean;
      v.boolean = true;
    } else if (word("False")) {
      v.type = PyValue::Type::boolean;
    } else if (word("None")) {
      v.type = PyValue::Type::none;
    } else {
      error(std::string("unexpected character '") + c + "'");
    }
    return v;
  }

  std::string string_literal() {
    const char q = s_[p_++];
    std::string out;
    for (;;) {
      if (p_ >= s_.size() || s_[p_] == '\n') error("unterminated string");
      const char c = s_[p_++];
      if (c == q) break;
      if (c != '\\') {
        out.push_back(c);
        continue;
      }
      if (p_ >= s_.size()) error("unterminated string");
      const char e = s_[p_++];
      switch (e) {
        case '\\':
          out.push_back('\\');
          break;
        case '\'':
          out.push_back('\'');
          break;
        case '"':
          out.push_back('"');
          break;
        case 'n':
          out.push_back('\n');
          break;
        case 't':
          out.push_back('\t');
          break;
        case 'r':
          out.push_back('\r');
          break;
        case '0':
          out.push_back('\0');
          break;
        default:
          error(std::string("unsupported escape '\\") + e + "' in a string");
      }
    }
    return out;
  }

  std::int64_t integer_literal() {
    bool neg = false;
    if (s_[p_] == '+' || s_[p_] == '-') neg = s_[p_++] == '-';
    skip_ws();
    if (p_ >= s_.size() || !std::isdigit(static_cast<unsigned char>(s_[p_])))
      error("expected digits");
    std::uint64_t v = 0;
    while (p_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[p_]))) {
      const auto d = static_cast<std::uint64_t>(s_[p_++] - '0');
      if (v > (static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()) - d) / 10)
        error("integer out of range");
      v = v * 10 + d;
    }
    if (p_ < s_.size() && (s_[p_] == 'L' || s_[p_] == 'l')) ++p_;  // Python 2 long suffix
    const auto i = static_cast<std::int64_t>(v);
    return neg ? -i : i;
  }

  std::string_view s_;
  std::size_t p_ = 0;
  const std::string& file_;
  const std::string& key_;
};

// ---- dtypes ------------------------------------------------------------------------------

struct Dtype {
  NpyKind kind;
  std::size_t itemsize;
  bool swap;  ///< stored in the non-native byte order
};

Dtype parse_descr(const std::string& d, const std::string& file, const std::string& key) {
  auto bad = [&](const std::string& why) -> Dtype {
    fail_at(file, key, "unsupported dtype '" + d + "': " + why);
  };
  std::size_t p = 0;
  char order = '=';
  if (!d.empty() && (d[0] == '<' || d[0] == '>' || d[0] == '|' || d[0] == '=')) order = d[p++];
  if (p >= d.size()) return bad("no type code");
  const char code = d[p++];
  if (code == 'O') fail_at(file, key, pickled_message(key));
  std::size_t n = 0;
  if (p >= d.size()) return bad("no item size");
  for (; p < d.size(); ++p) {
    if (!std::isdigit(static_cast<unsigned char>(d[p]))) return bad("expected <order><code><size>");
    n = n * 10 + static_cast<std::size_t>(d[p] - '0');
    if (n > (std::size_t{1} << 30)) return bad("item size too large");
  }
  Dtype t{NpyKind::floating, n, false};
  switch (code) {
    case 'b':
      if (n != 1) return bad("bool must be 1 byte");
      t.kind = NpyKind::boolean;
      break;
    case 'i':
    case 'u':
      if (n != 1 && n != 2 && n != 4 && n != 8) return bad("integers must be 1, 2, 4 or 8 bytes");
      t.kind = code == 'i' ? NpyKind::signed_int : NpyKind::unsigned_int;
      break;
    case 'f':
      if (n != 4 && n != 8) return bad("only float32 and float64 are supported");
      t.kind = NpyKind::floating;
      break;
    case 'S':
    case 'a':
      if (n == 0) return bad("zero-width strings");
      t.kind = NpyKind::bytes;
      break;
    case 'U':
      if (n == 0) return bad("zero-width strings");
      t.kind = NpyKind::unicode;
      t.itemsize = 4 * n;
      break;
    default:
      return bad("expected bool (b1), integer (i/u), float (f4/f8) or string (S/U)");
  }
  const std::size_t unit = t.kind == NpyKind::unicode ? 4 : (t.kind == NpyKind::bytes ? 1 : n);
  if (unit > 1) {
    if (order == '|') return bad("'|' byte order on a multi-byte type");
    t.swap = (order == '<' && !kHostLittle) || (order == '>' && kHostLittle);
  }
  return t;
}

std::size_t swap_unit(NpyKind kind, std::size_t itemsize) {
  if (kind == NpyKind::unicode) return 4;
  if (kind == NpyKind::bytes) return 1;
  return itemsize;
}

void byte_swap(std::uint8_t* p, std::size_t bytes, std::size_t unit) {
  if (unit <= 1) return;
  for (std::size_t i = 0; i + unit <= bytes; i += unit) std::reverse(p + i, p + i + unit);
}

std::uint32_t load_le32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
         std::uint32_t(p[3]) << 24;
}

// Converts an N-d Fortran-order buffer into C order.
std::vector<std::uint8_t> fortran_to_c(const std::uint8_t* src,
                                       const std::vector<std::int64_t>& shape, std::size_t count,
                                       std::size_t itemsize) {
  std::vector<std::uint8_t> out(count * itemsize);
  if (count == 0) return out;
  const std::size_t nd = shape.size();
  std::vector<std::size_t> fstride(nd);  // Fortran strides in elements
  std::size_t s = 1;
  for (std::size_t k = 0; k < nd; ++k) {
    fstride[k] = s;
    s *= static_cast<std::size_t>(shape[k]);
  }
  std::vector<std::size_t> idx(nd, 0);
  for (std::size_t c = 0; c < count; ++c) {
    std::size_t f = 0;
    for (std::size_t k = 0; k < nd; ++k) f += idx[k] * fstride[k];
    std::memcpy(out.data() + c * itemsize, src + f * itemsize, itemsize);
    for (std::size_t k = nd; k-- > 0;) {  // advance the C-order index (last axis fastest)
      if (++idx[k] < static_cast<std::size_t>(shape[k])) break;
      idx[k] = 0;
    }
  }
  return out;
}

// ---- UTF-8 / UTF-32 ----------------------------------------------------------------------

void append_utf8(std::string& out, std::uint32_t cp) {
  if (cp < 0x80) {
    out.push_back(static_cast<char>(cp));
  } else if (cp < 0x800) {
    out.push_back(static_cast<char>(0xC0 | (cp >> 6)));
    out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else if (cp < 0x10000) {
    out.push_back(static_cast<char>(0xE0 | (cp >> 12)));
    out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else {
    out.push_back(static_cast<char>(0xF0 | (cp >> 18)));
    out.push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  }
}

std::vector<std::uint32_t> decode_utf8(const std::string& s) {
  std::vector<std::uint32_t> cps;
  std::size_t i = 0;
  while (i < s.size()) {
    const auto b = static_cast<unsigned char>(s[i]);
    std::size_t n;
    std::uint32_t cp;
    if (b < 0x80) {
      n = 1, cp = b;
    } else if ((b & 0xE0) == 0xC0) {
      n = 2, cp = b & 0x1F;
    } else if ((b & 0xF0) == 0xE0) {
      n = 3, cp = b & 0x0F;
    } else if ((b & 0xF8) == 0xF0) {
      n = 4, cp = b & 0x07;
    } else {
      throw Error("make_npy_string: invalid UTF-8 at byte " + std::to_string(i));
    }
    MOGRAS_CHECK(i + n <= s.size(), "make_npy_string: truncated UTF-8 sequence at byte " << i);
    for (std::size_t k = 1; k < n; ++k) {
      const auto c = static_cast<unsigned char>(s[i + k]);
      MOGRAS_CHECK((c & 0xC0) == 0x80, "make_npy_string: invalid UTF-8 at byte " << i + k);
      cp = (cp << 6) | (c & 0x3F);
    }
    cps.push_back(cp);
    i += n;
  }
  return cps;
}

template <class T>
T load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

void check_layout(const NpyArray& a) {
  MOGRAS_CHECK(a.raw.size() == a.size() * a.itemsize,
               "NpyArray: " << a.raw.size() << " data bytes for " << a.size() << " elements of "
                            << a.itemsize << " bytes");
}

// Calls f(value) for every element, with value of the stored C++ type.
template <class F>
void visit_numeric(const NpyArray& a, F&& f) {
  check_layout(a);
  const std::size_t n = a.size();
  const std::uint8_t* p = a.raw.data();
  auto each = [&](auto tag) {
    using T = decltype(tag);
    for (std::size_t i = 0; i < n; ++i) f(load<T>(p + i * sizeof(T)));
  };
  switch (a.kind) {
    case NpyKind::boolean:
      return each(std::uint8_t{});
    case NpyKind::signed_int:
      switch (a.itemsize) {
        case 1:
          return each(std::int8_t{});
        case 2:
          return each(std::int16_t{});
        case 4:
          return each(std::int32_t{});
        default:
          return each(std::int64_t{});
      }
    case NpyKind::unsigned_int:
      switch (a.itemsize) {
        case 1:
          return each(std::uint8_t{});
        case 2:
          return each(std::uint16_t{});
        case 4:
          return each(std::uint32_t{});
        default:
          return each(std::uint64_t{});
      }
    case NpyKind::floating:
      if (a.itemsize == 4) return each(float{});
      return each(double{});
    default:
      a.fail("expected a numeric array, got dtype '" + a.descr() + "'");
  }
}

std::vector<std::int64_t> checked_shape(std::vector<std::int64_t> shape, std::size_t count) {
  std::size_t n = 1;
  for (auto d : shape) {
    MOGRAS_CHECK(d >= 0, "make_npy: negative extent " << d);
    n *= static_cast<std::size_t>(d);
  }
  MOGRAS_CHECK(n == count,
               "make_npy: shape holds " << n << " elements, got " << count << " values");
  return shape;
}

template <class T>
NpyArray make_typed(std::span<const T> v, std::vector<std::int64_t> shape, NpyKind kind) {
  NpyArray a;
  a.kind = kind;
  a.itemsize = sizeof(T);
  a.shape = checked_shape(std::move(shape), v.size());
  a.raw.resize(v.size() * sizeof(T));
  if (!v.empty()) std::memcpy(a.raw.data(), v.data(), a.raw.size());
  return a;
}

}  // namespace

// ---- NpyArray ----------------------------------------------------------------------------

void NpyArray::fail(const std::string& what) const {
  fail_at(file, key, what);
}

std::string NpyArray::descr() const {
  std::string d;
  const bool single = kind == NpyKind::bytes || (kind != NpyKind::unicode && itemsize == 1);
  d.push_back(single ? '|' : (kHostLittle ? '<' : '>'));
  switch (kind) {
    case NpyKind::boolean:
      d.push_back('b');
      break;
    case NpyKind::signed_int:
      d.push_back('i');
      break;
    case NpyKind::unsigned_int:
      d.push_back('u');
      break;
    case NpyKind::floating:
      d.push_back('f');
      break;
    case NpyKind::bytes:
      d.push_back('S');
      break;
    case NpyKind::unicode:
      d.push_back('U');
      break;
  }
  d += std::to_string(kind == NpyKind::unicode ? itemsize / 4 : itemsize);
  return d;
}

std::size_t NpyArray::size() const {
  std::size_t n = 1;
  for (auto d : shape) n *= static_cast<std::size_t>(d);
  return n;
}

std::vector<double> NpyArray::as_double() const {
  std::vector<double> out;
  if (kind == NpyKind::floating && itemsize == 8) {  // already the target type
    check_layout(*this);
    out.resize(size());
    if (!raw.empty()) std::memcpy(out.data(), raw.data(), raw.size());
    return out;
  }
  out.reserve(size());
  visit_numeric(*this, [&](auto v) { out.push_back(static_cast<double>(v)); });
  return out;
}

std::vector<float> NpyArray::as_float() const {
  std::vector<float> out;
  if (kind == NpyKind::floating && itemsize == 4) {
    check_layout(*this);
    out.resize(size());
    if (!raw.empty()) std::memcpy(out.data(), raw.data(), raw.size());
    return out;
  }
  out.reserve(size());
  visit_numeric(*this, [&](auto v) { out.push_back(static_cast<float>(v)); });
  return out;
}

std::vector<std::int64_t> NpyArray::as_int64() const {
  std::vector<std::int64_t> out;
  if (kind == NpyKind::signed_int && itemsize == 8) {
    check_layout(*this);
    out.resize(size());
    if (!raw.empty()) std::memcpy(out.data(), raw.data(), raw.size());
    return out;
  }
  out.reserve(size());
  visit_numeric(*this, [&](auto v) {
    using T = decltype(v);
    if constexpr (std::is_floating_point_v<T>) {
      // 2^63 is exactly representable; values in [-2^63, 2^63) convert without overflow.
      if (!(std::floor(v) == v && v >= T(-9223372036854775808.0) && v < T(9223372036854775808.0)))
        fail("expected integer values, element " + std::to_string(out.size()) + " is " +
             std::to_string(v));
      out.push_back(static_cast<std::int64_t>(v));
    } else if constexpr (std::is_same_v<T, std::uint64_t>) {
      if (v > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
        fail("element " + std::to_string(out.size()) + " = " + std::to_string(v) +
             " does not fit in int64");
      out.push_back(static_cast<std::int64_t>(v));
    } else {
      out.push_back(static_cast<std::int64_t>(v));
    }
  });
  return out;
}

double NpyArray::scalar_double() const {
  if (size() != 1) fail("expected a single value, got shape " + shape_string());
  return as_double()[0];
}

std::vector<std::string> NpyArray::as_strings() const {
  if (kind != NpyKind::bytes && kind != NpyKind::unicode)
    fail("expected a string array (S or U), got dtype '" + descr() + "'");
  check_layout(*this);
  const std::size_t n = size();
  std::vector<std::string> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = raw.data() + i * itemsize;
    if (kind == NpyKind::bytes) {
      std::size_t len = itemsize;
      while (len > 0 && p[len - 1] == 0) --len;
      out[i].assign(reinterpret_cast<const char*>(p), len);
    } else {
      std::size_t len = itemsize / 4;
      while (len > 0 && load<std::uint32_t>(p + 4 * (len - 1)) == 0) --len;
      for (std::size_t k = 0; k < len; ++k) {
        const auto cp = load<std::uint32_t>(p + 4 * k);
        if (cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF))
          fail("element " + std::to_string(i) + " holds the invalid code point " +
               std::to_string(cp));
        append_utf8(out[i], cp);
      }
    }
  }
  return out;
}

std::string NpyArray::as_string() const {
  if (kind != NpyKind::bytes && kind != NpyKind::unicode)
    fail("expected a string (S or U), got dtype '" + descr() + "'");
  if (size() != 1) fail("expected a single string, got shape " + shape_string());
  return as_strings()[0];
}

std::string NpyArray::shape_string() const {
  std::string s = "(";
  for (std::size_t k = 0; k < shape.size(); ++k) {
    if (k) s += ", ";
    s += std::to_string(shape[k]);
  }
  if (shape.size() == 1) s += ",";
  return s + ")";
}

void NpyArray::expect_shape(std::initializer_list<std::int64_t> want) const {
  expect_shape(std::span<const std::int64_t>(want.begin(), want.size()));
}

void NpyArray::expect_shape(std::span<const std::int64_t> want) const {
  bool ok = want.size() == shape.size();
  for (std::size_t k = 0; ok && k < want.size(); ++k) ok = want[k] < 0 || want[k] == shape[k];
  if (ok) return;
  std::string w = "(";
  for (std::size_t k = 0; k < want.size(); ++k) {
    if (k) w += ", ";
    w += want[k] < 0 ? std::string("any") : std::to_string(want[k]);
  }
  if (want.size() == 1) w += ",";
  fail("expected shape " + w + "), got " + shape_string());
}

Eigen::MatrixXd NpyArray::as_matrix() const {
  if (shape.size() != 1 && shape.size() != 2)
    fail("expected a 1-D or 2-D array, got shape " + shape_string());
  const auto rows = static_cast<Eigen::Index>(shape[0]);
  const auto cols = shape.size() == 2 ? static_cast<Eigen::Index>(shape[1]) : Eigen::Index{1};
  const std::vector<double> v = as_double();
  Eigen::MatrixXd m(rows, cols);
  if (m.size() == 0) return m;  // a zero extent; the other may be huge, e.g. shape (2^62, 0)
  for (Eigen::Index r = 0; r < rows; ++r)
    for (Eigen::Index c = 0; c < cols; ++c) m(r, c) = v[static_cast<std::size_t>(r * cols + c)];
  return m;
}

// ---- construction ------------------------------------------------------------------------

NpyArray make_npy(std::span<const double> v, std::vector<std::int64_t> shape) {
  return make_typed(v, std::move(shape), NpyKind::floating);
}
NpyArray make_npy(std::span<const float> v, std::vector<std::int64_t> shape) {
  return make_typed(v, std::move(shape), NpyKind::floating);
}
NpyArray make_npy(std::span<const std::int64_t> v, std::vector<std::int64_t> shape) {
  return make_typed(v, std::move(shape), NpyKind::signed_int);
}
NpyArray make_npy(std::span<const std::int32_t> v, std::vector<std::int64_t> shape) {
  return make_typed(v, std::move(shape), NpyKind::signed_int);
}
NpyArray make_npy(std::span<const std::uint32_t> v, std::vector<std::int64_t> shape) {
  return make_typed(v, std::move(shape), NpyKind::unsigned_int);
}
NpyArray make_npy(std::span<const std::uint8_t> v, std::vector<std::int64_t> shape) {
  return make_typed(v, std::move(shape), NpyKind::unsigned_int);
}
NpyArray make_npy_bool(const std::vector<bool>& v, std::vector<std::int64_t> shape) {
  NpyArray a;
  a.kind = NpyKind::boolean;
  a.itemsize = 1;
  a.shape = checked_shape(std::move(shape), v.size());
  a.raw.resize(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) a.raw[i] = v[i] ? 1 : 0;
  return a;
}
NpyArray make_npy_scalar(double value) {
  return make_typed(std::span<const double>(&value, 1), {}, NpyKind::floating);
}
NpyArray make_npy_scalar(std::int64_t value) {
  return make_typed(std::span<const std::int64_t>(&value, 1), {}, NpyKind::signed_int);
}
NpyArray make_npy_string(const std::string& utf8, bool as_bytes) {
  NpyArray a;
  if (as_bytes) {
    a.kind = NpyKind::bytes;
    a.itemsize = std::max<std::size_t>(1, utf8.size());
    a.raw.assign(a.itemsize, 0);
    std::memcpy(a.raw.data(), utf8.data(), utf8.size());
  } else {
    const auto cps = decode_utf8(utf8);
    a.kind = NpyKind::unicode;
    a.itemsize = 4 * std::max<std::size_t>(1, cps.size());
    a.raw.assign(a.itemsize, 0);
    if (!cps.empty()) std::memcpy(a.raw.data(), cps.data(), 4 * cps.size());
  }
  return a;
}

// ---- decoding and encoding ---------------------------------------------------------------

NpyArray parse_npy(std::span<const std::uint8_t> b, const std::string& file,
                   const std::string& key) {
  if (!b.empty() && b[0] == 0x80) fail_at(file, key, pickled_message(key));  // pickle PROTO
  if (b.size() < 10 || std::memcmp(b.data(), kMagic, 6) != 0)
    fail_at(file, key, "not a .npy array (missing the \\x93NUMPY magic)");
  const int major = b[6];
  const int minor = b[7];
  if ((major != 1 && major != 2 && major != 3) || minor != 0)
    fail_at(file, key,
            "unsupported .npy format version " + std::to_string(major) + "." +
                std::to_string(minor) + " (expected 1.0, 2.0 or 3.0)");
  std::size_t hlen, hstart;
  if (major == 1) {
    hlen = std::size_t(b[8]) | std::size_t(b[9]) << 8;
    hstart = 10;
  } else {
    if (b.size() < 12) fail_at(file, key, "truncated .npy header");
    hlen = load_le32(b.data() + 8);
    hstart = 12;
  }
  if (hlen > b.size() - hstart)
    fail_at(file, key,
            "truncated .npy header: " + std::to_string(hlen) + " header bytes announced, " +
                std::to_string(b.size() - hstart) + " present");
  if (hlen > kMaxHeaderBytes)
    fail_at(file, key,
            "implausible .npy header of " + std::to_string(hlen) + " bytes (NumPy reads at most " +
                std::to_string(kMaxHeaderBytes) + ")");
  const std::string_view text(reinterpret_cast<const char*>(b.data() + hstart), hlen);
  const PyValue h = LiteralParser(text, file, key).parse_all();
  if (h.type != PyValue::Type::dict) fail_at(file, key, "the .npy header is not a dictionary");

  const PyValue *descr = nullptr, *fortran = nullptr, *shape = nullptr;
  for (std::size_t i = 0; i + 1 < h.items.size(); i += 2) {
    const PyValue& k = h.items[i];
    const PyValue* v = &h.items[i + 1];
    if (k.type != PyValue::Type::str) fail_at(file, key, "a .npy header key is not a string");
    if (k.str == "descr")
      descr = v;
    else if (k.str == "fortran_order")
      fortran = v;
    else if (k.str == "shape")
      shape = v;
    else
      fail_at(file, key, "unexpected key '" + k.str + "' in the .npy header");
  }
  if (!descr || !fortran || !shape)
    fail_at(file, key, "the .npy header must hold 'descr', 'fortran_order' and 'shape'");
  if (descr->type == PyValue::Type::list)
    fail_at(file, key, "unsupported array encoding (structured dtype): " + key);
  if (descr->type != PyValue::Type::str) fail_at(file, key, "'descr' must be a string");
  if (fortran->type != PyValue::Type::boolean)
    fail_at(file, key, "'fortran_order' must be True or False");
  if (shape->type != PyValue::Type::tuple)
    fail_at(file, key, "'shape' must be a tuple of integers");
  // Also bounds the Fortran-order conversion, whose cost is elements x dimensions.
  if (shape->items.size() > kMaxDims)
    fail_at(file, key,
            "'shape' has " + std::to_string(shape->items.size()) +
                " dimensions; NumPy arrays have at most " + std::to_string(kMaxDims));

  const Dtype dt = parse_descr(descr->str, file, key);
  NpyArray a;
  a.file = file;
  a.key = key;
  a.kind = dt.kind;
  a.itemsize = dt.itemsize;
  a.was_fortran_order = fortran->boolean;
  std::size_t count = 1;
  bool zero = false;
  for (const PyValue& d : shape->items) {
    if (d.type != PyValue::Type::integer || d.integer < 0)
      fail_at(file, key, "'shape' must hold non-negative integers");
    a.shape.push_back(d.integer);
    if (d.integer == 0) zero = true;
  }
  if (zero) {
    count = 0;
  } else {
    for (auto d : a.shape) {
      const auto u = static_cast<std::size_t>(d);
      if (count > std::numeric_limits<std::size_t>::max() / u / a.itemsize)
        fail_at(file, key, "shape " + a.shape_string() + " is too large");
      count *= u;
    }
  }
  const std::size_t data_start = hstart + hlen;
  const std::size_t have = b.size() - data_start;
  const std::size_t need = count * a.itemsize;
  if (have != need)
    fail_at(file, key,
            (have < need ? "truncated data: " : "unexpected trailing data: ") +
                std::to_string(need) + " bytes expected for shape " + a.shape_string() + " of '" +
                descr->str + "', " + std::to_string(have) + " present");
  const std::uint8_t* src = b.data() + data_start;
  if (a.was_fortran_order && a.shape.size() > 1)
    a.raw = fortran_to_c(src, a.shape, count, a.itemsize);
  else
    a.raw.assign(src, src + need);
  if (dt.swap) byte_swap(a.raw.data(), a.raw.size(), swap_unit(a.kind, a.itemsize));
  if (a.kind == NpyKind::boolean)
    for (std::size_t i = 0; i < count; ++i)
      if (a.raw[i] > 1)
        fail_at(file, key,
                "bool element " + std::to_string(i) + " holds " + std::to_string(a.raw[i]) +
                    " (expected 0 or 1)");
  return a;
}

std::vector<std::uint8_t> encode_npy(const NpyArray& a) {
  check_layout(a);
  std::string h =
      "{'descr': '" + a.descr() + "', 'fortran_order': False, 'shape': " + a.shape_string() + ", }";
  // Pad with spaces and end with '\n' so that the data starts at a multiple of 64.
  std::size_t prefix = 10;
  if ((h.size() + 1 + prefix + 63) / 64 * 64 - prefix > 65535) prefix = 12;
  const std::size_t total = (prefix + h.size() + 1 + 63) / 64 * 64;
  h.append(total - prefix - h.size() - 1, ' ');
  h.push_back('\n');
  std::string head(reinterpret_cast<const char*>(kMagic), 6);
  head.push_back(static_cast<char>(prefix == 10 ? 1 : 2));
  head.push_back('\0');
  const std::size_t n = h.size();
  for (std::size_t i = 0; i + 8 < prefix; ++i) head.push_back(static_cast<char>(n >> (8 * i)));
  head += h;
  std::vector<std::uint8_t> out(total + a.raw.size());
  std::copy(head.begin(), head.end(), out.begin());
  std::copy(a.raw.begin(), a.raw.end(), out.begin() + static_cast<std::ptrdiff_t>(total));
  return out;
}

NpyArray read_npy(const std::filesystem::path& path) {
  const FileBytes fb = read_file_bytes(path);
  const auto v = fb.view();
  return parse_npy(std::span(reinterpret_cast<const std::uint8_t*>(v.data()), v.size()),
                   path.string(), path.stem().string());
}

void write_npy(const std::filesystem::path& path, const NpyArray& array) {
  const auto bytes = encode_npy(array);
  write_file_atomic(path,
                    std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace mogras::io
