// Parallel HDF5 layer: collective writes of every element type from ranks holding different
// numbers of rows (one rank none), read back serially and in parallel; attributes, strings,
// groups, fill values and errors. Every write must really be collective.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include "mogras/io/h5/attribute.hpp"
#include "mogras/io/h5/dataset.hpp"
#include "mogras/io/h5/error.hpp"
#include "mogras/io/h5/file.hpp"
#include "mogras/io/h5/read.hpp"
#include "mogras/io/h5/write.hpp"
#include "mogras/parallel/comm.hpp"
#include "mpi_test.hpp"

namespace h5 = mogras::io::h5;
using mogras::parallel::Comm;

namespace {

/// A scratch file path every rank agrees on, in a folder of the running test at this rank
/// count (the 1-, 2- and 3-rank runs of a test may run at the same time).
std::string scratch_file(const Comm& comm, const std::string& name) {
  return (mogras::test::mpi_scratch_dir(comm) / name).string();
}

/// Rows held by rank r: rank 1 holds none, the others different counts.
std::int64_t rows_on(int r) {
  return r == 1 ? 0 : 20 + 13 * r;
}
std::int64_t offset_of(int r) {
  std::int64_t o = 0;
  for (int q = 0; q < r; ++q) o += rows_on(q);
  return o;
}
std::int64_t total_rows(int size) {
  return offset_of(size);
}

/// The known value of global row i, column c.
template <class T>
T value(std::int64_t i, std::int64_t c) {
  if constexpr (std::is_floating_point_v<T>) {
    return static_cast<T>(0.25 * static_cast<double>(i) - 0.5 * static_cast<double>(c) + 0.125);
  } else if constexpr (sizeof(T) == 8) {
    const T base = std::is_signed_v<T> ? static_cast<T>(-(std::int64_t{1} << 40))
                                       : static_cast<T>(std::uint64_t{1} << 63);
    return static_cast<T>(base + static_cast<T>(i * 1000003 + c * 7));
  } else {
    const std::int64_t v = (i * 31 + c * 7) % 97 + (std::is_signed_v<T> ? -40 : 100);
    return static_cast<T>(v);
  }
}

template <class T>
std::vector<T> local_values(int rank, std::int64_t per_row) {
  std::vector<T> v;
  for (std::int64_t i = offset_of(rank); i < offset_of(rank) + rows_on(rank); ++i)
    for (std::int64_t c = 0; c < per_row; ++c) v.push_back(value<T>(i, c));
  return v;
}

using AllTypes = std::tuple<std::int8_t, std::uint8_t, std::int16_t, std::uint16_t, std::int32_t,
                            std::uint32_t, std::int64_t, std::uint64_t, float, double>;

template <class F>
void for_each_type(F&& f) {
  std::apply([&](auto... t) { (f(t), ...); }, AllTypes{});
}

struct Variant {
  std::int64_t ncols;  // h5::one_dim or columns
  int deflate;
  std::int64_t chunk_rows;  // 0: automatic (one chunk shared by all ranks here)
};
const Variant kVariants[] = {{h5::one_dim, 0, 8}, {h5::one_dim, 4, 0}, {3, 0, 0}, {3, 6, 8}};

std::string dataset_name(h5::DType t, const Variant& v) {
  return "/data/" + std::string(h5::dtype_name(t)) + "/" + (v.ncols == h5::one_dim ? "d1" : "d2") +
         (v.deflate ? "_z" : "_raw") + (v.chunk_rows ? "_c8" : "_auto");
}

void expect_collective(const h5::WriteReport& r, const std::string& what) {
  EXPECT_TRUE(r.collective()) << what << ": " << r.describe();
  EXPECT_NE(r.mode, h5::IoMode::no_collective) << what;
  EXPECT_EQ(r.local_no_collective_cause, 0u) << what << ": " << r.describe();
  EXPECT_EQ(r.global_no_collective_cause, 0u) << what << ": " << r.describe();
}

template <class T>
void check_dataset(const h5::Group& root, const Variant& v, int nranks) {
  const auto name = dataset_name(h5::dtype_of<T>(), v);
  SCOPED_TRACE(name);
  const auto ds = root.open_dataset(name);
  const std::int64_t per_row = v.ncols == h5::one_dim ? 1 : v.ncols;
  EXPECT_EQ(ds.dtype(), h5::dtype_of<T>());
  EXPECT_EQ(ds.rank(), v.ncols == h5::one_dim ? 1 : 2);
  EXPECT_EQ(ds.deflate_level(), v.deflate);
  if (v.chunk_rows) {
    EXPECT_EQ(ds.chunk_rows(), std::min(v.chunk_rows, total_rows(nranks)));
  }
  const auto a = h5::read_all<T>(ds);
  ASSERT_EQ(a.dims.front(), total_rows(nranks));
  if (v.ncols != h5::one_dim) {
    EXPECT_EQ(a.dims.at(1), v.ncols);
  }
  ASSERT_EQ(a.values.size(), static_cast<std::size_t>(total_rows(nranks) * per_row));
  std::int64_t wrong = 0;
  for (std::int64_t i = 0; i < a.rows(); ++i)
    for (std::int64_t c = 0; c < per_row; ++c) wrong += a.at(i, c) != value<T>(i, c);
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(h5::read_string_attribute(ds, "units"), "m");
  EXPECT_EQ(h5::read_string_attribute(ds, "description"), "test values of " + name);
}

/// Rank 0's serial read of EveryTypeRoundTripsFromUnevenRanks's file (a function of its own:
/// a failed ASSERT returns from here, not from the test, whose other ranks go on to a
/// collective open).
void check_types_file(const std::string& path, int nranks) {
  auto file = h5::File::open_read(path);
  EXPECT_FALSE(file.parallel());
  for_each_type([&](auto tag) {
    for (const auto& v : kVariants) check_dataset<decltype(tag)>(file.root(), v, nranks);
  });
  // Lossless widening on read works; narrowing or float->int is refused with both types named.
  const auto d16 = file.root().open_dataset(dataset_name(h5::DType::i16, kVariants[0]));
  const auto wide = h5::read_all<std::int64_t>(d16);
  ASSERT_FALSE(wide.values.empty());
  EXPECT_EQ(wide.values[5], value<std::int16_t>(5, 0));
  try {
    (void)h5::read_all<std::int8_t>(d16);
    ADD_FAILURE() << "narrowing read accepted";
  } catch (const h5::Error& e) {
    EXPECT_NE(std::string(e.what()).find("int16"), std::string::npos) << e.what();
  }
  const auto df = file.root().open_dataset(dataset_name(h5::DType::f64, kVariants[2]));
  EXPECT_THROW((void)h5::read_all<std::int64_t>(df), h5::Error);
  // Partial reads.
  const auto part = h5::read_rows<double>(df, 3, 2);
  ASSERT_EQ(part.size(), 6u);
  EXPECT_EQ(part[4], value<double>(4, 1));
  EXPECT_THROW((void)h5::read_rows<double>(df, total_rows(nranks) - 1, 2), h5::Error);
}

}  // namespace

TEST(H5Parallel, EveryTypeRoundTripsFromUnevenRanks) {
  const auto comm = Comm::world();
  const auto path = scratch_file(comm, "types.h5");
  {
    auto file = h5::File::create_parallel(path, comm);
    EXPECT_TRUE(file.parallel());
    for_each_type([&](auto tag) {
      using T = decltype(tag);
      for (const auto& v : kVariants) {
        const std::int64_t per_row = v.ncols == h5::one_dim ? 1 : v.ncols;
        const auto local = local_values<T>(comm.rank(), per_row);
        h5::DatasetOptions opt;
        opt.deflate = v.deflate;
        opt.chunk_rows = v.chunk_rows;
        opt.units = "m";
        const auto name = dataset_name(h5::dtype_of<T>(), v);
        opt.description = "test values of " + name;
        const auto w = h5::write_distributed(comm, file.root(), name, local, v.ncols, opt);
        EXPECT_EQ(w.global_rows, total_rows(comm.size()));
        EXPECT_EQ(w.row_offset, offset_of(comm.rank()));
        expect_collective(w.report, name);
        EXPECT_EQ(h5::last_write_report().mode, w.report.mode);
      }
    });
    file.close();
    EXPECT_FALSE(file.is_open());
  }
  comm.barrier();
  if (comm.is_root()) check_types_file(path, comm.size());
  // Every rank reads its own rows from a file opened in parallel.
  {
    auto file = h5::File::open_read_parallel(path, comm);
    const auto ds = file.root().open_dataset(dataset_name(h5::DType::i32, kVariants[3]));
    const auto mine = h5::read_rows<std::int32_t>(ds, offset_of(comm.rank()), rows_on(comm.rank()));
    EXPECT_EQ(mine, local_values<std::int32_t>(comm.rank(), 3));
  }
}

TEST(H5Parallel, WriteRowsWithGapsKeepsFillValue) {
  const auto comm = Comm::world();
  const auto path = scratch_file(comm, "gaps.h5");
  // Rank r writes its rows at offset_of(r) + 2r: two never-written rows before each rank > 0.
  const std::int64_t gap = 2;
  const std::int64_t total = total_rows(comm.size()) + gap * (comm.size() - 1);
  for (int deflate : {0, 3}) {
    const std::string name = deflate ? "z" : "raw";
    {
      auto file = h5::File::create_parallel(path, comm);
      h5::DatasetOptions opt;
      opt.deflate = deflate;
      opt.chunk_rows = 5;
      opt.fill_value = -7.0;
      opt.units = "1";
      auto ds = h5::create_dataset<std::int32_t>(file.root(), name, total, 2, opt);
      const auto local = local_values<std::int32_t>(comm.rank(), 2);
      const auto r = h5::write_rows(comm, ds, local, offset_of(comm.rank()) + gap * comm.rank(),
                                    rows_on(comm.rank()), 2);
      expect_collective(r, name);
      ds.close();
      file.close();
    }
    comm.barrier();
    // On rank 0 only, in a lambda: a failed ASSERT leaves the lambda, not the loop's barrier.
    if (comm.is_root())
      [&] {
        auto file = h5::File::open_read(path);
        const auto a = h5::read_all<std::int32_t>(file.root().open_dataset(name));
        ASSERT_EQ(a.rows(), total);
        std::vector<std::int32_t> expect(static_cast<std::size_t>(total * 2), -7);
        for (int r = 0; r < comm.size(); ++r)
          for (std::int64_t i = offset_of(r); i < offset_of(r) + rows_on(r); ++i)
            for (std::int64_t c = 0; c < 2; ++c)
              expect[static_cast<std::size_t>((i + gap * r) * 2 + c)] = value<std::int32_t>(i, c);
        EXPECT_EQ(a.values, expect) << name;
      }();
    comm.barrier();
  }
}

TEST(H5Parallel, ShapedRowsRoundTrip) {
  // Rows of shape 3 x 4 x 5 (rank-4 dataset), deflated, from ranks with uneven row counts: the
  // file holds every rank's rows in rank order, with the shape HDF5 reports.
  const auto comm = Comm::world();
  const auto path = scratch_file(comm, "shaped.h5");
  const std::vector<std::int64_t> shape = {3, 4, 5};
  const std::int64_t per_row = 60;
  {
    auto file = h5::File::create_parallel(path, comm);
    h5::DatasetOptions opt;
    opt.deflate = 4;
    opt.description = "rank-4 test values";
    const auto local = local_values<std::uint8_t>(comm.rank(), per_row);
    {
      const auto w = h5::write_distributed_shaped(comm, file.root(), "cubes", local, shape, opt);
      EXPECT_EQ(w.global_rows, total_rows(comm.size()));
      EXPECT_EQ(w.row_offset, offset_of(comm.rank()));
      expect_collective(w.report, "cubes");
    }
    // Whole rows only, agreed on by every rank.
    std::vector<float> ragged(comm.is_root() ? 7 : 60, 1.0f);
    EXPECT_THROW(h5::write_distributed_shaped(comm, file.root(), "ragged", ragged, shape),
                 h5::Error);
    file.close();
  }
  comm.barrier();
  if (comm.is_root())
    [&] {
      auto file = h5::File::open_read(path);
      const auto ds = file.root().open_dataset("cubes");
      ASSERT_EQ(ds.rank(), 4);
      EXPECT_EQ(ds.dims(), (std::vector<std::int64_t>{total_rows(comm.size()), 3, 4, 5}));
      EXPECT_EQ(ds.columns(), per_row);
      EXPECT_EQ(ds.deflate_level(), 4);
      const auto a = h5::read_all<std::uint8_t>(ds);
      std::vector<std::uint8_t> expect;
      for (int r = 0; r < comm.size(); ++r) {
        const auto v = local_values<std::uint8_t>(r, per_row);
        expect.insert(expect.end(), v.begin(), v.end());
      }
      EXPECT_EQ(a.values, expect);
      // A middle block of rows.
      const auto rows = h5::read_rows<std::uint8_t>(ds, 5, 3);
      EXPECT_TRUE(std::equal(rows.begin(), rows.end(), expect.begin() + 5 * per_row));
    }();
  comm.barrier();
}

TEST(H5Parallel, EmptyDatasetOnEveryRank) {
  const auto comm = Comm::world();
  const auto path = scratch_file(comm, "empty.h5");
  {
    auto file = h5::File::create_parallel(path, comm);
    for (int deflate : {0, 5}) {
      h5::DatasetOptions opt;
      opt.deflate = deflate;
      const auto w = h5::write_distributed(comm, file.root(), "e" + std::to_string(deflate),
                                           std::vector<double>{}, 4, opt);
      EXPECT_EQ(w.global_rows, 0);
      EXPECT_NE(w.report.mode, h5::IoMode::serial);
    }
    const auto s =
        h5::write_distributed_strings(comm, file.root(), "ids", std::vector<std::string>{});
    EXPECT_EQ(s.dataset.string_size(), 1u);
    EXPECT_EQ(s.global_rows, 0);
  }
  comm.barrier();
  if (comm.is_root()) {
    auto file = h5::File::open_read(path);
    const auto a = h5::read_all<double>(file.root().open_dataset("e5"));
    EXPECT_TRUE(a.values.empty());
    EXPECT_EQ(a.dims, (std::vector<std::int64_t>{0, 4}));
    EXPECT_TRUE(h5::read_strings(file.root().open_dataset("ids")).empty());
  }
}

TEST(H5Parallel, StringDatasetsRoundTrip) {
  const auto comm = Comm::world();
  const auto path = scratch_file(comm, "strings.h5");
  auto id_of = [](std::int64_t i) {
    // Varying lengths, an empty id and a multi-byte UTF-8 character.
    if (i == 3) return std::string();
    std::string s =
        "scene" + std::to_string(i) + "_" + std::string(static_cast<std::size_t>(i % 5), 'x');
    if (i % 4 == 1) s += "\xC3\xA9";  // e acute
    return s;
  };
  std::vector<std::string> local;
  for (std::int64_t i = offset_of(comm.rank()); i < offset_of(comm.rank()) + rows_on(comm.rank());
       ++i)
    local.push_back(id_of(i));
  std::size_t longest = 1;
  for (std::int64_t i = 0; i < total_rows(comm.size()); ++i)
    longest = std::max(longest, id_of(i).size());
  {
    auto file = h5::File::create_parallel(path, comm);
    h5::DatasetOptions opt;
    opt.description = "scene id per row";
    auto w = h5::write_distributed_strings(comm, file.root(), "/meta/ids", local, opt);
    expect_collective(w.report, "ids");
    EXPECT_EQ(w.dataset.string_size(), longest);
    // A string longer than the dataset's size is refused on every rank (no hang).
    std::vector<std::string> too_long;
    if (comm.is_root()) too_long.push_back(std::string(longest + 1, 'y'));
    EXPECT_THROW(h5::write_string_rows(comm, w.dataset, too_long, 0), h5::Error);
    opt.deflate = 2;
    w = h5::write_distributed_strings(comm, file.root(), "/meta/ids_z", local, opt);
    expect_collective(w.report, "ids_z");
  }
  comm.barrier();
  if (comm.is_root()) {
    auto file = h5::File::open_read(path);
    for (const char* name : {"/meta/ids", "/meta/ids_z"}) {
      const auto ds = file.root().open_dataset(name);
      EXPECT_EQ(ds.dtype(), h5::DType::string);
      const auto got = h5::read_strings(ds);
      ASSERT_EQ(got.size(), static_cast<std::size_t>(total_rows(comm.size())));
      for (std::size_t i = 0; i < got.size(); ++i)
        EXPECT_EQ(got[i], id_of(static_cast<std::int64_t>(i))) << name << " row " << i;
      EXPECT_EQ(h5::read_string_attribute(ds, "description"), "scene id per row");
      EXPECT_THROW((void)h5::read_all<std::int8_t>(ds), h5::Error);
    }
  }
}

TEST(H5Parallel, AttributesRoundTrip) {
  const auto comm = Comm::world();
  const auto path = scratch_file(comm, "attrs.h5");
  const std::vector<double> arr{0.5, -1.25, 1e300};
  const std::vector<std::int32_t> iarr{-3, 0, 2147483647};
  {
    auto file = h5::File::create_parallel(path, comm);
    const auto& root = file.root();
    h5::write_attribute(root, "format", "mogras-dataset");
    h5::write_attribute(root, "empty", "");
    h5::write_attribute(root, "seed", std::int64_t{-9007199254740993});
    h5::write_attribute(root, "spacing", 0.1);
    h5::write_attribute(root, "weights", arr);
    h5::write_attribute(root, "ids", iarr);
    h5::write_attribute(root, "none", std::vector<float>{});
    h5::write_attribute(root, "version", std::int64_t{1});
    h5::write_attribute(root, "version", std::int64_t{2});  // replaced
    auto stats = root.create_group("/scenes/stats");
    h5::write_attribute(stats, "note", "caf\xC3\xA9 \xE2\x9C\x93");
    h5::write_attribute(stats, "count", std::uint16_t{65535});
    auto ds = h5::write_distributed(comm, stats, "sizes", std::vector<float>(3, 1.0f), h5::one_dim)
                  .dataset;
    h5::describe(ds, "m^2", "floor area");
    h5::write_attribute(ds, "limits", std::vector<std::int64_t>{-1, 1});
  }
  comm.barrier();
  if (comm.is_root()) {
    auto file = h5::File::open_read(path);
    const auto& root = file.root();
    EXPECT_EQ(h5::read_string_attribute(root, "format"), "mogras-dataset");
    EXPECT_EQ(h5::read_string_attribute(root, "empty"), "");
    EXPECT_EQ(h5::read_attribute<std::int64_t>(root, "seed"), -9007199254740993);
    EXPECT_EQ(h5::read_attribute<double>(root, "spacing"), 0.1);
    EXPECT_EQ(h5::read_array_attribute<double>(root, "weights"), arr);
    EXPECT_EQ(h5::read_array_attribute<std::int32_t>(root, "ids"), iarr);
    EXPECT_EQ(h5::read_array_attribute<std::int64_t>(root, "ids"),
              (std::vector<std::int64_t>{-3, 0, 2147483647}));
    EXPECT_TRUE(h5::read_array_attribute<float>(root, "none").empty());
    EXPECT_EQ(h5::read_attribute<std::int64_t>(root, "version"), 2);
    EXPECT_EQ(h5::attribute_names(root),
              (std::vector<std::string>{"empty", "format", "ids", "none", "seed", "spacing",
                                        "version", "weights"}));
    // int64 -> double could lose digits; a 3-element array is not a scalar.
    EXPECT_THROW((void)h5::read_attribute<double>(root, "seed"), h5::Error);
    EXPECT_THROW((void)h5::read_attribute<double>(root, "weights"), h5::Error);
    EXPECT_THROW((void)h5::read_string_attribute(root, "seed"), h5::Error);
    const auto stats = root.open_group("scenes/stats");
    EXPECT_EQ(stats.path(), "/scenes/stats");
    EXPECT_EQ(h5::read_string_attribute(stats, "note"), "caf\xC3\xA9 \xE2\x9C\x93");
    EXPECT_EQ(h5::read_attribute<std::uint16_t>(stats, "count"), 65535);
    EXPECT_EQ(h5::read_attribute<std::int32_t>(stats, "count"), 65535);
    const auto ds = stats.open_dataset("sizes");
    EXPECT_EQ(ds.path(), "/scenes/stats/sizes");
    EXPECT_EQ(h5::read_string_attribute(ds, "units"), "m^2");
    EXPECT_EQ(h5::read_string_attribute(ds, "description"), "floor area");
    EXPECT_EQ(h5::read_array_attribute<std::int64_t>(ds, "limits"),
              (std::vector<std::int64_t>{-1, 1}));
    try {
      (void)h5::read_string_attribute(ds, "colour");
      ADD_FAILURE() << "missing attribute read";
    } catch (const h5::Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("colour"), std::string::npos) << msg;
      EXPECT_NE(msg.find("/scenes/stats/sizes"), std::string::npos) << msg;
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
    }
  }
}

TEST(H5Parallel, GroupsNestedPathsAndListing) {
  const auto comm = Comm::world();
  const auto path = scratch_file(comm, "groups.h5");
  {
    auto file = h5::File::create_parallel(path, comm);
    const auto& root = file.root();
    auto stats = root.create_group("/scenes/stats");
    EXPECT_EQ(stats.path(), "/scenes/stats");
    EXPECT_THROW(root.create_group("scenes/stats"), h5::Error);
    auto again = root.require_group("scenes/stats");
    EXPECT_EQ(again.path(), "/scenes/stats");
    auto scenes = root.open_group("scenes");
    auto sub = scenes.require_group("a/b");
    EXPECT_EQ(sub.path(), "/scenes/a/b");
    h5::write_distributed(comm, scenes, "x", std::vector<std::int8_t>(2, 1), h5::one_dim);
    EXPECT_TRUE(root.exists("/scenes/stats"));
    EXPECT_TRUE(root.exists("scenes/a/b"));
    EXPECT_FALSE(root.exists("/nope/deeper/still"));
    EXPECT_EQ(root.node_type("/scenes/x"), h5::NodeType::dataset);
    EXPECT_EQ(root.node_type("/scenes/a"), h5::NodeType::group);
    EXPECT_EQ(root.node_type("/scenes/y"), h5::NodeType::none);
    EXPECT_TRUE(scenes.has_dataset("x"));
    EXPECT_FALSE(scenes.has_group("x"));
    EXPECT_EQ(scenes.children(), (std::vector<std::string>{"a", "stats", "x"}));
    EXPECT_EQ(root.children(), (std::vector<std::string>{"scenes"}));
  }
  comm.barrier();
  if (comm.is_root()) {
    auto file = h5::File::open_read(path);
    EXPECT_EQ(file.root().open_group("/scenes").children(),
              (std::vector<std::string>{"a", "stats", "x"}));
    EXPECT_THROW(file.root().create_group("new"), h5::Error);  // read-only file
  }
}

TEST(H5Parallel, ErrorsNameTheFileAndObject) {
  const auto comm = Comm::world();
  const auto path = scratch_file(comm, "errors.h5");
  // A missing file: every rank fails to open it, the message names it and carries HDF5's stack.
  const std::string missing = path + ".missing";
  try {
    (void)h5::File::open_read(missing);
    ADD_FAILURE() << "opened a missing file";
  } catch (const h5::Error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
    EXPECT_EQ(e.file(), missing);
    EXPECT_FALSE(e.stack().empty());
  }
  EXPECT_THROW((void)h5::File::open_read_parallel(missing, comm), h5::Error);
  {
    auto file = h5::File::create_parallel(path, comm);
    auto ds = h5::create_dataset<double>(file.root(), "grid/values", 4, 2);
    // Only rank 0 passes a bad column count: every rank throws instead of hanging.
    std::vector<double> vals(comm.is_root() ? 3 : 0, 1.0);
    EXPECT_THROW(h5::write_rows(comm, ds, vals, 0, comm.is_root() ? 1 : 0, comm.is_root() ? 3 : 2),
                 h5::Error);
    // Rows out of range on the last rank.
    const bool last = comm.rank() == comm.size() - 1;
    std::vector<double> two(last ? 4 : 0, 2.0);
    EXPECT_THROW(h5::write_rows(comm, ds, two, 3, last ? 2 : 0, 2), h5::Error);
    // Wrong element type.
    EXPECT_THROW(h5::write_rows(comm, ds, std::vector<float>{}, 0, 0, 2), h5::Error);
    // Close with the dataset still open: refused, naming it.
    try {
      file.close();
      ADD_FAILURE() << "closed with an open dataset";
    } catch (const h5::Error& e) {
      EXPECT_NE(std::string(e.what()).find("/grid/values"), std::string::npos) << e.what();
    }
    ds.close();
    file.close();
    file.close();  // no-op
  }
  comm.barrier();
  if (comm.is_root()) {
    auto file = h5::File::open_read(path);
    try {
      (void)file.root().open_dataset("/grid/missing");
      ADD_FAILURE() << "opened a missing dataset";
    } catch (const h5::Error& e) {
      EXPECT_NE(std::string(e.what()).find("/grid/missing"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
    EXPECT_THROW((void)file.root().open_group("/grid/values"), h5::Error);  // a dataset
    EXPECT_THROW(h5::write_attribute(file.root(), "x", 1.0), h5::Error);    // read-only
  }
}

TEST(H5Parallel, SerialFilePerRank) {
  const auto comm = Comm::world();
  const auto path = scratch_file(comm, "serial") + std::to_string(comm.rank()) + ".h5";
  const auto self = Comm::self();
  const std::vector<std::uint32_t> vals{4, 8, 15, 16, 23, 42};
  {
    auto file = h5::File::create_serial(path);
    EXPECT_FALSE(file.parallel());
    h5::DatasetOptions opt;
    opt.deflate = 1;
    const auto w = h5::write_distributed(self, file.root(), "v", vals, 2, opt);
    EXPECT_EQ(w.report.mode, h5::IoMode::serial);
    EXPECT_FALSE(w.report.collective());
    // A serial file with a many-rank communicator is refused (it could not be collective).
    if (comm.size() > 1) {
      EXPECT_THROW(h5::write_distributed(comm, file.root(), "w", vals, 2), h5::Error);
    }
  }
  auto file = h5::File::open_read(path);
  const auto a = h5::read_all<std::uint32_t>(file.root().open_dataset("v"));
  EXPECT_EQ(a.values, vals);
  EXPECT_EQ(a.dims, (std::vector<std::int64_t>{3, 2}));
  EXPECT_EQ(a.at(2, 1), 42u);
}

// Files written by other tools (h5py writes variable-length strings and scalar datasets by
// default): build one with the C API and read it through the layer.
namespace {
void write_foreign_file(const std::string& path) {
  const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t vstr = H5Tcopy(H5T_C_S1);
  H5Tset_size(vstr, H5T_VARIABLE);
  H5Tset_cset(vstr, H5T_CSET_UTF8);
  const hid_t scalar = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(f, "title", vstr, scalar, H5P_DEFAULT, H5P_DEFAULT);
  const char* title = "a variable-length title";
  H5Awrite(a, vstr, &title);
  H5Aclose(a);
  const hsize_t n = 3;
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t d = H5Dcreate2(f, "names", vstr, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const char* names[3] = {"chair", "", "table lamp"};
  H5Dwrite(d, vstr, H5S_ALL, H5S_ALL, H5P_DEFAULT, names);
  H5Dclose(d);
  const hid_t s =
      H5Dcreate2(f, "count", H5T_STD_I32LE, scalar, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const std::int32_t count = 12345;
  H5Dwrite(s, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, &count);
  H5Dclose(s);
  const hsize_t cube[3] = {2, 2, 2};
  const hid_t cspace = H5Screate_simple(3, cube, nullptr);
  const hid_t c =
      H5Dcreate2(f, "cube", H5T_STD_U8LE, cspace, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const std::uint8_t cells[8] = {0, 1, 2, 3, 4, 5, 6, 7};
  H5Dwrite(c, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, cells);
  H5Dclose(c);
  H5Sclose(cspace);
  H5Sclose(space);
  H5Sclose(scalar);
  H5Tclose(vstr);
  ASSERT_GE(H5Fclose(f), 0);
}
}  // namespace

TEST(H5Parallel, ReadsVariableLengthStringsAndScalars) {
  const auto comm = Comm::world();
  const auto path = scratch_file(comm, "foreign.h5");
  if (comm.is_root()) write_foreign_file(path);
  // Every rank opens the file next (collective): all stop if rank 0 could not write it.
  ASSERT_ALL_RANKS(comm, !::testing::Test::HasFatalFailure());
  auto file = h5::File::open_read_parallel(path, comm);
  const auto& root = file.root();
  EXPECT_EQ(h5::read_string_attribute(root, "title"), "a variable-length title");
  const auto names = root.open_dataset("names");
  EXPECT_EQ(names.string_size(), 0u);
  EXPECT_EQ(h5::read_strings(names), (std::vector<std::string>{"chair", "", "table lamp"}));
  const auto count = root.open_dataset("count");
  EXPECT_EQ(count.rank(), 0);
  EXPECT_EQ(h5::read_all<std::int64_t>(count).values, (std::vector<std::int64_t>{12345}));
  const auto cube = root.open_dataset("cube");
  EXPECT_EQ(cube.columns(), 4);
  EXPECT_EQ(h5::read_rows<std::uint16_t>(cube, 1, 1), (std::vector<std::uint16_t>{4, 5, 6, 7}));
  // A read-only file refuses writes on every rank alike.
  EXPECT_THROW(h5::write_distributed(comm, root, "new", std::vector<double>{1.0}, h5::one_dim),
               h5::Error);
}
