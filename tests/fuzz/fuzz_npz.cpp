// libFuzzer target: the NumPy readers (io/npy.hpp, io/npz.hpp). An input that starts like a
// .npy array (the \x93NUMPY magic, or a pickle's 0x80) is one array: parse_npy in memory,
// read_npy from a file, and read_npz of two archives that this harness builds around it (one
// stored, one deflated, with correct CRCs, which a fuzzer could not forge) must all agree.
// Any other input is an .npz archive: the directory is read and every member decoded. Every
// accepted array must be consistent, convert without surprises and survive
// encode_npy + parse_npy. docs/robustness.md, "Fuzzing".
#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_support.hpp"
#include "mogras/io/npy.hpp"
#include "mogras/io/npz.hpp"

namespace {

using mogras::fuzz::accepts;
using namespace mogras;

bool same_array(const io::NpyArray& a, const io::NpyArray& b) {
  return a.kind == b.kind && a.itemsize == b.itemsize && a.shape == b.shape && a.raw == b.raw;
}

void check_array(const io::NpyArray& a) {
  FUZZ_CHECK(a.itemsize > 0);
  for (auto d : a.shape) FUZZ_CHECK(d >= 0);
  FUZZ_CHECK(a.raw.size() == a.size() * a.itemsize);
  if (a.is_numeric()) {
    std::vector<double> d;
    FUZZ_CHECK(accepts([&] { d = a.as_double(); }) && d.size() == a.size());
    std::vector<float> f;
    FUZZ_CHECK(accepts([&] { f = a.as_float(); }) && f.size() == a.size());
    std::vector<std::int64_t> i;
    if (accepts([&] { i = a.as_int64(); })) FUZZ_CHECK(i.size() == a.size());
    if (a.ndim() == 1 || a.ndim() == 2) {
      Eigen::MatrixXd m;
      FUZZ_CHECK(accepts([&] { m = a.as_matrix(); }));
      FUZZ_CHECK(static_cast<std::size_t>(m.size()) == a.size());
    }
    if (a.size() == 1) FUZZ_CHECK(accepts([&] { a.scalar_double(); }));
  } else {
    std::vector<std::string> s;
    if (accepts([&] { s = a.as_strings(); })) FUZZ_CHECK(s.size() == a.size());
  }
  a.descr();
  a.shape_string();
  // The writer's encoding of any accepted array reads back as the same array.
  const std::vector<std::uint8_t> bytes = io::encode_npy(a);
  io::NpyArray back;
  FUZZ_CHECK(accepts([&] { back = io::parse_npy(bytes, "encoded", "k"); }));
  FUZZ_CHECK(same_array(back, a));
}

// ---- a minimal zip writer: one member, correct sizes and CRC ------------------------------

void put16(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 2; ++i) s.push_back(static_cast<char>(v >> (8 * i)));
}
void put32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>(v >> (8 * i)));
}

std::string raw_deflate(std::string_view in) {
  z_stream zs{};
  if (::deflateInit2(&zs, 6, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK) std::abort();
  std::string out(::deflateBound(&zs, static_cast<uLong>(in.size())) + 16, '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  zs.avail_in = static_cast<uInt>(in.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  if (::deflate(&zs, Z_FINISH) != Z_STREAM_END) std::abort();
  out.resize(zs.total_out);
  ::deflateEnd(&zs);
  return out;
}

std::string zip_one(const std::string& name, std::string_view member, bool deflated) {
  const std::string data = deflated ? raw_deflate(member) : std::string(member);
  const auto crc = static_cast<std::uint32_t>(
      ::crc32(0L, reinterpret_cast<const Bytef*>(member.data()), static_cast<uInt>(member.size())));
  const std::uint32_t method = deflated ? 8 : 0;
  std::string z;
  put32(z, 0x04034B50);
  put16(z, 20);
  put16(z, 0);
  put16(z, method);
  put32(z, 0);  // time, date
  put32(z, crc);
  put32(z, static_cast<std::uint32_t>(data.size()));
  put32(z, static_cast<std::uint32_t>(member.size()));
  put16(z, static_cast<std::uint32_t>(name.size()));
  put16(z, 0);
  z += name;
  z += data;
  const auto cd_offset = static_cast<std::uint32_t>(z.size());
  put32(z, 0x02014B50);
  put16(z, 20);
  put16(z, 20);
  put16(z, 0);
  put16(z, method);
  put32(z, 0);
  put32(z, crc);
  put32(z, static_cast<std::uint32_t>(data.size()));
  put32(z, static_cast<std::uint32_t>(member.size()));
  put16(z, static_cast<std::uint32_t>(name.size()));
  put16(z, 0);  // extra
  put16(z, 0);  // comment
  put16(z, 0);  // disk
  put16(z, 0);  // internal attributes
  put32(z, 0);  // external attributes
  put32(z, 0);  // local header offset
  z += name;
  const auto cd_size = static_cast<std::uint32_t>(z.size()) - cd_offset;
  put32(z, 0x06054B50);
  put16(z, 0);
  put16(z, 0);
  put16(z, 1);
  put16(z, 1);
  put32(z, cd_size);
  put32(z, cd_offset);
  put16(z, 0);
  return z;
}

void fuzz_array(std::string_view bytes) {
  const std::span<const std::uint8_t> span(reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                           bytes.size());
  io::NpyArray a;
  const bool ok = accepts([&] { a = io::parse_npy(span, "fuzz.npy", "a"); });
  if (ok) check_array(a);

  io::NpyArray from_file;
  const auto npy = mogras::fuzz::scratch_file("a.npy", bytes);
  FUZZ_CHECK(accepts([&] { from_file = io::read_npy(npy); }) == ok);
  if (ok) FUZZ_CHECK(same_array(from_file, a));

  for (bool deflated : {false, true}) {
    const auto npz = mogras::fuzz::scratch_file("a.npz", zip_one("a.npy", bytes, deflated));
    std::map<std::string, io::NpyArray> all;
    FUZZ_CHECK(accepts([&] { all = io::read_npz(npz); }) == ok);
    if (ok) FUZZ_CHECK(all.size() == 1 && all.count("a") && same_array(all.at("a"), a));
  }
}

void fuzz_archive(std::string_view bytes) {
  const auto path = mogras::fuzz::scratch_file("in.npz", bytes);
  bool all_members = true;
  std::size_t members = 0;
  const bool opened = accepts([&] {
    const io::NpzReader r(path);
    members = r.members().size();
    for (const auto& m : r.members()) {
      FUZZ_CHECK(m.method == 0 || m.method == 8);
      FUZZ_CHECK(m.uncompressed_size <= io::kMaxNpzMemberBytes);
      FUZZ_CHECK(m.local_header_offset + m.compressed_size <= bytes.size());
      FUZZ_CHECK(r.has(m.key));
      io::NpyArray a;
      if (accepts([&] { a = r.get(m.key); }))
        check_array(a);
      else
        all_members = false;
    }
  });
  std::map<std::string, io::NpyArray> all;
  FUZZ_CHECK(accepts([&] { all = io::read_npz(path); }) == (opened && all_members));
  if (opened && all_members) FUZZ_CHECK(all.size() == members);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  if (bytes.starts_with("\x93NUMPY") || (size > 0 && data[0] == 0x80))
    fuzz_array(bytes);
  else
    fuzz_archive(bytes);
  return 0;
}
