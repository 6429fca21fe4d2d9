// The run file written by all ranks: every value lands in catalogue order, every write is
// collective, and a failed write leaves an existing file untouched.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string_view>

#include "mogras/dataset/output.hpp"
#include "mogras/dataset/redistribute.hpp"
#include "mogras/dataset/scene_store.hpp"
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

namespace {

/// fake(i) with approach frames, grasp contacts, sequences with frames and contacts, sized by i.
dataset::SceneResult fake_with_rows(std::size_t i, int rank) {
  dataset::SceneResult r = fake(i, rank);
  if (r.skipped) return r;
  const auto d = static_cast<double>(i);
  for (std::size_t a = 0; a < 1 + i % 3; ++a) {
    dataset::ApproachRow ap;
    ap.first_frame = static_cast<std::int32_t>(r.approach_frames.size());
    ap.num_frames = static_cast<std::int32_t>(2 + (i + a) % 4);
    for (std::int32_t f = 0; f < ap.num_frames; ++f) {
      dataset::ApproachFrame fr;
      fr.transl = {d, static_cast<double>(a), static_cast<double>(f)};
      fr.body_pose[5] = d + 0.5;
      r.approach_frames.push_back(fr);
    }
    r.approaches.push_back(ap);
    dataset::GraspRow g;
    g.approach = static_cast<std::int32_t>(a);
    g.first_contact = static_cast<std::int32_t>(r.grasp_contacts.size());
    g.num_contacts = static_cast<std::int32_t>(i % 5);
    for (std::int32_t c = 0; c < g.num_contacts; ++c)
      r.grasp_contacts.push_back(static_cast<std::uint32_t>(1000 * i + c));
    r.grasps.push_back(g);
    dataset::SequenceRow q;
    q.approach = static_cast<std::int32_t>(a);
    q.grasp = static_cast<std::int32_t>(a);
    q.drop = static_cast<std::int8_t>((i + a) % 3 == 0 ? 3 : 0);
    if (q.drop == 0) {
      q.first_frame = static_cast<std::int32_t>(r.sequence_frames.size());
      q.num_frames = static_cast<std::int32_t>(3 + (i * 7 + a) % 5);
      for (std::int32_t f = 0; f < q.num_frames; ++f) {
        dataset::SequenceFrame fr;
        fr.segment = static_cast<std::int8_t>(f % 3);
        fr.transl = {d, static_cast<double>(a), static_cast<double>(f)};
        fr.right_hand_pose[44] = -d;
        fr.first_contact = static_cast<std::int32_t>(r.sequence_contacts.size());
        fr.num_object_contacts = static_cast<std::int32_t>((i + f) % 3);
        fr.num_floor_contacts = static_cast<std::int32_t>(f % 2);
        for (std::int32_t c = 0; c < fr.num_object_contacts + fr.num_floor_contacts; ++c)
          r.sequence_contacts.push_back(static_cast<std::uint32_t>(100000 * i + 100 * f + c));
        r.sequence_frames.push_back(fr);
      }
    }
    r.sequences.push_back(q);
  }
  return r;
}

template <class T>
std::vector<T> column(const std::filesystem::path& p, const std::string& name) {
  auto f = h5::File::open_read(p);
  return h5::read_all<T>(f.root().open_dataset(name)).values;
}

}  // namespace

TEST(RunOutput, StoredResultsWrittenInBatchesEqualInMemory) {
  // Results kept in memory and written at once, against the same results stored in a scene
  // store (frames and contacts read back) and written in batches of a few hundred bytes, so
  // the ranks write different numbers of batches: every dataset equal, the rows of the frame
  // and contact tables pointing where the tables say.
  auto comm = parallel::Comm::world();
  const std::size_t n = 17;
  std::vector<double> cost(n);
  for (std::size_t i = 0; i < n; ++i) cost[i] = static_cast<double>((i * 3) % 5 + 1);
  const auto owner = parallel::partition_longest_first(cost, comm.size());
  const auto dir = test::mpi_scratch_dir(comm);
  std::vector<dataset::SceneResult> plain, stored;
  {
    dataset::SceneStore store(dir / ("rank-" + std::to_string(comm.rank()) + ".bin"), false);
    for (auto i : parallel::owned_items(owner, comm.rank())) {
      plain.push_back(fake_with_rows(i, comm.rank()));
      stored.push_back(fake_with_rows(i, comm.rank()));
      store.put(stored.back());
      ASSERT_TRUE(stored.back().stored.stripped);
      EXPECT_TRUE(stored.back().sequence_frames.empty());
      const auto back = dataset::load_stored(stored.back());
      EXPECT_EQ(back.sequence_contacts, plain.back().sequence_contacts);
      EXPECT_EQ(back.approach_frames.size(), plain.back().approach_frames.size());
    }
    store.flush();
    comm.barrier();
    dataset::RunInfo info;
    dataset::OutputOptions o;
    o.chunk_rows = 8;
    dataset::write_run_output(dir / "plain.h5", comm,
                              dataset::redistribute_to_blocks(comm, plain, n), info, o);
    o.batch_bytes = 600 + 400 * comm.rank();
    const auto rep = dataset::write_run_output(
        dir / "stored.h5", comm, dataset::redistribute_to_blocks(comm, stored, n), info, o);
    EXPECT_EQ(rep.collective, rep.datasets);
    comm.barrier();  // every rank has read its stored results before the store goes
  }
  bool ok = true;
  if (comm.is_root()) {
    const auto a = dir / "plain.h5", b = dir / "stored.h5";
    for (const char* c : {"approach_frames/transl", "approach_frames/body_pose",
                          "sequence_frames/transl", "sequence_frames/right_hand_pose"})
      ok = ok && column<double>(a, c) == column<double>(b, c);
    for (const char* c : {"grasp_contacts/vertex", "sequence_contacts/vertex",
                          "sequence_frames/num_object_contacts"})
      ok = ok && column<std::int32_t>(a, c) == column<std::int32_t>(b, c);
    for (const char* c :
         {"sequence_frames/sequence_row", "sequence_frames/first_contact", "sequences/first_frame",
          "approaches/first_frame", "grasps/first_contact"})
      ok = ok && column<std::int64_t>(a, c) == column<std::int64_t>(b, c);
    // The references: frame rows of a sequence point back at it, contact rows hold its values.
    const auto first = column<std::int64_t>(b, "sequences/first_frame");
    const auto count = column<std::int64_t>(b, "sequences/num_frames");
    const auto back = column<std::int64_t>(b, "sequence_frames/sequence_row");
    const auto fc = column<std::int64_t>(b, "sequence_frames/first_contact");
    const auto t = column<double>(b, "sequence_frames/transl");
    const auto vertex = column<std::int32_t>(b, "sequence_contacts/vertex");
    const auto scene = column<std::int64_t>(b, "sequences/scene_index");
    std::int64_t frames = 0;
    for (std::size_t q = 0; q < first.size(); ++q)
      for (std::int64_t f = 0; f < count[q]; ++f, ++frames) {
        const auto row = static_cast<std::size_t>(first[q] + f);
        ok = ok && back[row] == static_cast<std::int64_t>(q);
        ok = ok && t[3 * row] == static_cast<double>(scene[q]) && t[3 * row + 2] == double(f);
        if (row + 1 < fc.size() && fc[row + 1] > fc[row])
          ok = ok && vertex[static_cast<std::size_t>(fc[row])] == 100000 * scene[q] + 100 * f;
      }
    ok = ok && frames == static_cast<std::int64_t>(back.size()) && frames > 20;
  }
  ASSERT_ALL_RANKS(comm, ok) << "stored and in-memory outputs differ";
}
