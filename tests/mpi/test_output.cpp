// The run file written by all ranks: every value lands in catalogue order, every write is
// collective, and a failed write leaves an existing file untouched.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string_view>

#include "mogras/dataset/output.hpp"
#include "mogras/dataset/redistribute.hpp"
#include "mogras/io/h5/attribute.hpp"
#include "mogras/io/h5/dataset.hpp"
#include "mogras/io/h5/file.hpp"
#include "mogras/io/h5/group.hpp"
#include "mogras/io/h5/read.hpp"
#include "mogras/parallel/partition.hpp"
#include "mpi_test.hpp"

using namespace mogras;
namespace h5 = io::h5;

namespace {

/// Scene i: skipped when i % 4 == 3; i % 3 receptacles; values derived from i.
dataset::SceneResult fake(std::size_t i, int rank) {
  dataset::SceneResult r;
  r.index = static_cast<std::int64_t>(i);
  r.id = "scene" + std::to_string(1000 + i);
  r.source = "/data/" + r.id;
  r.times.rank = rank;
  if (i % 4 == 3) {
    r.skipped = true;
    r.skip_stage = "load";
    r.skip_reason = r.source + ": truncated";
    return r;
  }
  r.summary.num_vertices = static_cast<std::int64_t>(100 + i);
  r.summary.label_histogram[2] = static_cast<std::int64_t>(i);
  r.summary.floor_z_std = 0.001 * static_cast<double>(i);
  r.summary.bbox_max = {1.0 * static_cast<double>(i), 2.0, 3.0};
  r.collision.dims = {10, 20, static_cast<std::int64_t>(i)};
  for (std::size_t k = 0; k < i % 3; ++k) {
    dataset::ReceptacleRow rc;
    rc.label = 7;
    rc.area = static_cast<double>(i) + 0.1 * static_cast<double>(k);
    r.receptacles.push_back(rc);
  }
  return r;
}

/// The whole file, byte for byte.
std::string file_bytes(const std::filesystem::path& p) {
  std::string bytes(std::filesystem::file_size(p), '\0');
  std::ifstream in(p, std::ios::binary);
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  EXPECT_TRUE(in.good()) << p;
  return bytes;
}

/// Files in `dir` whose names start with `prefix`.
std::vector<std::string> files_starting(const std::filesystem::path& dir,
                                        const std::string& prefix) {
  std::vector<std::string> found;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const auto name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0) found.push_back(name);
  }
  return found;
}

/// Rank 0's check of the file written from fake(i) rows by CatalogueOrderAndCollectiveWrites
/// (a function of its own, so a failed ASSERT returns from it and not from the test, whose
/// other ranks would wait for rank 0 in the next collective write).
void check_catalogue_file(const std::filesystem::path& path, const dataset::RunInfo& info,
                          std::size_t n, const std::vector<int>& owner) {
  auto f = h5::File::open_read(path);
  EXPECT_EQ(h5::read_string_attribute(f.root(), "config"), info.config_toml);
  const auto idx = h5::read_all<std::int64_t>(f.root().open_dataset("scenes/index")).values;
  const auto nv = h5::read_all<std::int64_t>(f.root().open_dataset("scenes/num_vertices")).values;
  const auto ids = h5::read_strings(f.root().open_dataset("scenes/id"));
  const auto hist = h5::read_all<std::int64_t>(f.root().open_dataset("scenes/label_histogram"));
  const auto dims = h5::read_all<std::int64_t>(f.root().open_dataset("scenes/voxel_dims"));
  const auto off =
      h5::read_all<std::int64_t>(f.root().open_dataset("scenes/receptacle_offset")).values;
  const auto area = h5::read_all<double>(f.root().open_dataset("receptacles/area")).values;
  const auto srow =
      h5::read_all<std::int64_t>(f.root().open_dataset("receptacles/scene_row")).values;
  std::size_t row = 0, rec = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (i % 4 == 3) continue;
    ASSERT_LT(row, idx.size());
    EXPECT_EQ(idx[row], static_cast<std::int64_t>(i));
    EXPECT_EQ(ids[row], "scene" + std::to_string(1000 + i));
    EXPECT_EQ(nv[row], static_cast<std::int64_t>(100 + i));
    EXPECT_EQ(hist.at(static_cast<std::int64_t>(row), 2), static_cast<std::int64_t>(i));
    EXPECT_EQ(dims.at(static_cast<std::int64_t>(row), 2), static_cast<std::int64_t>(i));
    EXPECT_EQ(off[row], static_cast<std::int64_t>(rec));
    for (std::size_t k = 0; k < i % 3; ++k, ++rec) {
      EXPECT_DOUBLE_EQ(area[rec], static_cast<double>(i) + 0.1 * static_cast<double>(k));
      EXPECT_EQ(srow[rec], static_cast<std::int64_t>(row));
    }
    ++row;
  }
  EXPECT_EQ(row, idx.size());
  EXPECT_EQ(rec, area.size());
  const auto sk = h5::read_all<std::int64_t>(f.root().open_dataset("skipped/index")).values;
  const auto why = h5::read_strings(f.root().open_dataset("skipped/reason"));
  ASSERT_EQ(sk.size(), 5u);  // 3, 7, 11, 15, 19
  for (std::size_t k = 0; k < sk.size(); ++k) {
    EXPECT_EQ(sk[k], static_cast<std::int64_t>(4 * k + 3));
    EXPECT_EQ(why[k], "/data/scene" + std::to_string(1000 + 4 * k + 3) + ": truncated");
  }
  const auto ranks = h5::read_all<std::int32_t>(f.root().open_dataset("timing/rank")).values;
  ASSERT_EQ(ranks.size(), n);
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(ranks[i], owner[i]);
}

}  // namespace

TEST(RunOutput, CatalogueOrderAndCollectiveWrites) {
  auto comm = parallel::Comm::world();
  const std::size_t n = 23;
  std::vector<double> cost(n);
  for (std::size_t i = 0; i < n; ++i) cost[i] = static_cast<double>((i * 5) % 7 + 1);
  const auto owner = parallel::partition_longest_first(cost, comm.size());
  std::vector<dataset::SceneResult> computed;
  for (auto i : parallel::owned_items(owner, comm.rank())) computed.push_back(fake(i, comm.rank()));
  const auto block = dataset::redistribute_to_blocks(comm, computed, n);

  const auto path = test::mpi_scratch_dir(comm) / "run.h5";
  dataset::RunInfo info;
  info.config_toml = "[run]\nseed = 1\n";
  info.ranks = comm.size();
  info.catalogue_size = static_cast<std::int64_t>(n);
  for (int deflate : {0, 4}) {
    dataset::OutputOptions o;
    o.deflate = deflate;
    o.chunk_rows = 4;
    const auto rep = dataset::write_run_output(path, comm, block, info, o);
    EXPECT_GT(rep.datasets, 40);
    EXPECT_EQ(rep.collective, rep.datasets);
    for (const auto& w : rep.not_collective) ADD_FAILURE() << w;
    comm.barrier();
    if (comm.is_root()) check_catalogue_file(path, info, n, owner);
  }
}

TEST(RunOutput, FailedWriteKeepsExistingFile) {
  auto comm = parallel::Comm::world();
  const auto dir = test::mpi_scratch_dir(comm);
  const auto path = dir / "keep.h5";
  // The destination exists: a complete earlier run.
  dataset::RunInfo earlier;
  earlier.config_toml = "[run]\nseed = 1\n";
  dataset::write_run_output(path, comm, {}, earlier, {});
  std::string before;
  if (comm.is_root()) before = file_bytes(path);
  comm.broadcast(before);
  ASSERT_ALL_RANKS(comm, !before.empty());

  // The new run's results (this rank's block of a 6-scene catalogue) and a failure injected
  // after the temporary file was created: before anything is written, and once it is complete.
  const std::size_t n = 6;
  std::vector<dataset::SceneResult> block;
  for (auto i = dataset::block_begin(n, comm.size(), comm.rank());
       i < dataset::block_begin(n, comm.size(), comm.rank() + 1); ++i)
    block.push_back(fake(i, comm.rank()));
  dataset::RunInfo later;
  later.config_toml = "[run]\nseed = 2\n";
  later.catalogue_size = static_cast<std::int64_t>(n);
  for (const std::string_view failing : {"created", "written"}) {
    SCOPED_TRACE(failing);
    std::vector<std::string> steps;
    dataset::OutputOptions o;
    o.fault_injection = [&](std::string_view step, const std::filesystem::path& tmp) {
      steps.emplace_back(step);
      // Every rank looks before any rank fails (a failing rank removes the temporary file).
      const bool there = std::filesystem::exists(tmp);
      comm.barrier();
      EXPECT_TRUE(there) << tmp;
      if (step == failing) throw std::runtime_error("injected failure");
    };
    EXPECT_THROW(dataset::write_run_output(path, comm, block, later, o), std::runtime_error);
    EXPECT_EQ(steps.back(), failing);
    comm.barrier();
    if (comm.is_root()) {
      EXPECT_EQ(file_bytes(path), before) << "the destination changed";
      EXPECT_EQ(files_starting(dir, "keep.h5.tmp-"), std::vector<std::string>{});
    }
    comm.barrier();
  }

  // Control: the same write without a failure reaches both steps and replaces the file.
  std::vector<std::string> steps;
  dataset::OutputOptions o;
  o.fault_injection = [&](std::string_view step, const std::filesystem::path&) {
    steps.emplace_back(step);
  };
  dataset::write_run_output(path, comm, block, later, o);
  EXPECT_EQ(steps, (std::vector<std::string>{"created", "written"}));
  comm.barrier();
  if (comm.is_root()) {
    EXPECT_NE(file_bytes(path), before);
    auto f = h5::File::open_read(path);
    EXPECT_EQ(h5::read_string_attribute(f.root(), "config"), later.config_toml);
    EXPECT_EQ(files_starting(dir, "keep.h5.tmp-"), std::vector<std::string>{});
  }
}

TEST(RunOutput, UnwritableFolderFailsOnEveryRank) {
  auto comm = parallel::Comm::world();
  const auto path = test::mpi_scratch_dir(comm) / "plain_file";
  if (comm.is_root()) std::ofstream(path) << "previous result";
  comm.barrier();
  // The output's folder would be a regular file: rank 0 cannot create it, every rank throws.
  EXPECT_ANY_THROW(dataset::write_run_output(path / "sub" / "run.h5", comm, {}, {}, {}));
  comm.barrier();
  if (comm.is_root()) {
    EXPECT_EQ(file_bytes(path), "previous result");
  }
}
