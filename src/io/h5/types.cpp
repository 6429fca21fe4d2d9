#include "mogras/io/h5/types.hpp"

#include "h5_detail.hpp"

namespace mogras::io::h5 {

std::string_view dtype_name(DType t) {
  switch (t) {
    case DType::i8:
      return "int8";
    case DType::u8:
      return "uint8";
    case DType::i16:
      return "int16";
    case DType::u16:
      return "uint16";
    case DType::i32:
      return "int32";
    case DType::u32:
      return "uint32";
    case DType::i64:
      return "int64";
    case DType::u64:
      return "uint64";
    case DType::f32:
      return "float32";
    case DType::f64:
      return "float64";
    case DType::string:
      return "string";
  }
  return "?";
}

std::size_t dtype_size(DType t) {
  switch (t) {
    case DType::i8:
    case DType::u8:
      return 1;
    case DType::i16:
    case DType::u16:
      return 2;
    case DType::i32:
    case DType::u32:
    case DType::f32:
      return 4;
    case DType::i64:
    case DType::u64:
    case DType::f64:
      return 8;
    case DType::string:
      return 0;
  }
  return 0;
}

namespace {
bool is_float(DType t) {
  return t == DType::f32 || t == DType::f64;
}
bool is_signed_int(DType t) {
  return t == DType::i8 || t == DType::i16 || t == DType::i32 || t == DType::i64;
}
bool is_unsigned_int(DType t) {
  return t == DType::u8 || t == DType::u16 || t == DType::u32 || t == DType::u64;
}
}  // namespace

bool converts_losslessly(DType from, DType to) {
  if (from == to) return true;
  if (from == DType::string || to == DType::string) return false;
  const std::size_t a = dtype_size(from), b = dtype_size(to);
  if (is_float(from)) return is_float(to) && b >= a;
  if (is_float(to)) return a <= (to == DType::f32 ? 2u : 4u);  // 24- / 53-bit mantissa
  if (is_signed_int(from)) return is_signed_int(to) && b >= a;
  return is_unsigned_int(to) ? b >= a : b > a;  // unsigned into a wider signed type
}

namespace detail {

hid_t memory_type(DType t) {
  switch (t) {
    case DType::i8:
      return H5T_NATIVE_INT8;
    case DType::u8:
      return H5T_NATIVE_UINT8;
    case DType::i16:
      return H5T_NATIVE_INT16;
    case DType::u16:
      return H5T_NATIVE_UINT16;
    case DType::i32:
      return H5T_NATIVE_INT32;
    case DType::u32:
      return H5T_NATIVE_UINT32;
    case DType::i64:
      return H5T_NATIVE_INT64;
    case DType::u64:
      return H5T_NATIVE_UINT64;
    case DType::f32:
      return H5T_NATIVE_FLOAT;
    case DType::f64:
      return H5T_NATIVE_DOUBLE;
    case DType::string:
      break;
  }
  throw Error("map a string type to a numeric memory type", "", "", "");
}

hid_t file_type(DType t) {
  switch (t) {
    case DType::i8:
      return H5T_STD_I8LE;
    case DType::u8:
      return H5T_STD_U8LE;
    case DType::i16:
      return H5T_STD_I16LE;
    case DType::u16:
      return H5T_STD_U16LE;
    case DType::i32:
      return H5T_STD_I32LE;
    case DType::u32:
      return H5T_STD_U32LE;
    case DType::i64:
      return H5T_STD_I64LE;
    case DType::u64:
      return H5T_STD_U64LE;
    case DType::f32:
      return H5T_IEEE_F32LE;
    case DType::f64:
      return H5T_IEEE_F64LE;
    case DType::string:
      break;
  }
  throw Error("map a string type to a numeric file type", "", "", "");
}

Handle string_type(std::size_t size) {
  if (size == 0) fail_plain("make a fixed-length string type of 0 bytes", "", "");
  Handle t(Kind::datatype, check_id(H5Tcopy(H5T_C_S1), "copy string type", "", ""));
  check(H5Tset_size(t.id(), size), "set string size", "", "");
  check(H5Tset_strpad(t.id(), H5T_STR_NULLPAD), "set string padding", "", "");
  check(H5Tset_cset(t.id(), H5T_CSET_UTF8), "set string character set", "", "");
  return t;
}

DType classify(hid_t type, std::size_t* string_size, const Object& obj) {
  const H5T_class_t cls = H5Tget_class(type);
  const std::size_t size = H5Tget_size(type);
  if (string_size) *string_size = 0;
  if (cls == H5T_INTEGER) {
    const bool sign = H5Tget_sign(type) == H5T_SGN_2;
    switch (size) {
      case 1:
        return sign ? DType::i8 : DType::u8;
      case 2:
        return sign ? DType::i16 : DType::u16;
      case 4:
        return sign ? DType::i32 : DType::u32;
      case 8:
        return sign ? DType::i64 : DType::u64;
      default:
        break;
    }
  } else if (cls == H5T_FLOAT) {
    if (size == 4) return DType::f32;
    if (size == 8) return DType::f64;
  } else if (cls == H5T_STRING) {
    const htri_t vlen = H5Tis_variable_str(type);
    check(vlen, "inspect string type", obj);
    if (string_size) *string_size = vlen ? 0 : size;
    return DType::string;
  }
  fail_plain("handle HDF5 type class " + std::to_string(static_cast<int>(cls)) + " of " +
                 std::to_string(size) + " bytes (only integers, floats and strings)",
             obj.path(), obj.file().name);
}

std::string unpad(const char* p, std::size_t n, hid_t type) {
  std::size_t len = 0;
  while (len < n && p[len] != '\0') ++len;  // NULLTERM / NULLPAD end at the first NUL
  if (H5Tget_strpad(type) == H5T_STR_SPACEPAD)
    while (len > 0 && p[len - 1] == ' ') --len;
  return std::string(p, len);
}

}  // namespace detail
}  // namespace mogras::io::h5
