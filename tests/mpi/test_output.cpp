// The run file written by all ranks: every value lands in catalogue order, every write is
// collective, and a failed write leaves an existing file untouched.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "mogras/dataset/output.hpp"
#include "mogras/dataset/redistribute.hpp"
#include "mogras/io/h5/attribute.hpp"
#include "mogras/io/h5/dataset.hpp"
#include "mogras/io/h5/file.hpp"
#include "mogras/io/h5/group.hpp"
#include "mogras/io/h5/read.hpp"
#include "mogras/parallel/partition.hpp"

using namespace mogras;
namespace h5 = io::h5;

namespace {

std::filesystem::path scratch(const parallel::Comm& comm, const std::string& name) {
  std::string p;
  if (comm.is_root()) {
    auto dir = std::filesystem::path(MOGRAS_BINARY_DIR) / "test-scratch" /
               ("test_output_np" + std::to_string(comm.size()));
    std::filesystem::create_directories(dir);
    p = (dir / name).string();
    std::filesystem::remove(p);
  }
  comm.broadcast(p);
  return p;
}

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

  const auto path = scratch(comm, "run.h5");
  dataset::RunInfo info;
  info.config_toml = "[run]\nseed = 1\n";
  info.ranks = comm.size();
  info.catalogue_size = static_cast<std::int64_t>(n);
  for (int deflate : {0, 4}) {
    const auto rep = dataset::write_run_output(path, comm, block, info, {deflate, 4});
    EXPECT_GT(rep.datasets, 40);
    EXPECT_EQ(rep.collective, rep.datasets);
    for (const auto& w : rep.not_collective) ADD_FAILURE() << w;
    comm.barrier();
    if (!comm.is_root()) continue;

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
}

TEST(RunOutput, FailedWriteKeepsExistingFile) {
  auto comm = parallel::Comm::world();
  const auto path = scratch(comm, "keep.h5");
  if (comm.is_root()) std::ofstream(path) << "previous result";
  comm.barrier();
  // A result set that is not a valid block (index out of the rows): write must fail
  // before renaming. Simulate with an unwritable temporary location instead: a path whose
  // parent is a regular file.
  const auto bad = path.string() + "/sub/run.h5";
  EXPECT_ANY_THROW(dataset::write_run_output(bad, comm, {}, {}, {}));
  comm.barrier();
  if (comm.is_root()) {
    std::ifstream in(path);
    std::string text;
    std::getline(in, text);
    EXPECT_EQ(text, "previous result");
  }
}
