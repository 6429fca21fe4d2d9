// The pieces of checkpoint/restart (docs/checkpoint.md): the dynamic work queue, the store's
// self-checking records (torn tails at every byte), and the checkpoint folder's identity
// checks and restart modes. The whole restart (kill -9, signals, other rank counts) is
// e2e.restart.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>

#include "expect_error.hpp"
#include "mogras/core/error.hpp"
#include "mogras/dataset/checkpoint.hpp"
#include "mogras/dataset/scene_store.hpp"
#include "mogras/parallel/work_queue.hpp"
#include "mpi_test.hpp"

using namespace mogras;
namespace fs = std::filesystem;

namespace {

dataset::SceneResult fake(std::int64_t i) {
  dataset::SceneResult r;
  r.index = i;
  r.id = "scene" + std::to_string(1000 + i);
  r.source = "/data/" + r.id;
  r.summary.num_vertices = 100 + i;
  for (std::int64_t a = 0; a < 1 + i % 3; ++a) {
    dataset::ApproachRow ap;
    ap.first_frame = static_cast<std::int32_t>(r.approach_frames.size());
    ap.num_frames = static_cast<std::int32_t>(2 + (i + a) % 4);
    for (std::int32_t f = 0; f < ap.num_frames; ++f) {
      dataset::ApproachFrame fr;
      fr.transl = {double(i), double(a), double(f)};
      r.approach_frames.push_back(fr);
    }
    r.approaches.push_back(ap);
  }
  for (std::int64_t c = 0; c < 7 + i; ++c)
    r.sequence_contacts.push_back(static_cast<std::uint32_t>(1000 * i + c));
  return r;
}

dataset::CheckpointIdentity identity() {
  return {"1.2.3", "abc123", "run.seed = 1\ngrasp.scene_margin = 0.015\n", 42};
}

}  // namespace

TEST(WorkQueue, HandsOutEveryUnitExactlyOnce) {
  auto comm = parallel::Comm::world();
  for (std::int64_t n : {0, 1, 5, 37}) {
    parallel::WorkQueue q(comm, n);
    std::vector<std::int64_t> mine;
    while (auto k = q.next()) {
      mine.push_back(*k);
      if (comm.rank() == 0) usleep(200);  // rank 0 slower: the others take more
    }
    EXPECT_FALSE(q.next().has_value());
    q.close();
    std::vector<std::uint8_t> bytes(
        reinterpret_cast<const std::uint8_t*>(mine.data()),
        reinterpret_cast<const std::uint8_t*>(mine.data() + mine.size()));
    const auto all = comm.gatherv_bytes(bytes);
    if (comm.is_root()) {
      std::vector<std::int64_t> got;
      for (const auto& b : all)
        for (std::size_t o = 0; o < b.size(); o += 8) {
          std::int64_t v;
          std::memcpy(&v, b.data() + o, 8);
          got.push_back(v);
        }
      std::sort(got.begin(), got.end());
      std::vector<std::int64_t> want(static_cast<std::size_t>(n));
      for (std::int64_t k = 0; k < n; ++k) want[static_cast<std::size_t>(k)] = k;
      EXPECT_EQ(got, want) << "n = " << n;
    }
  }
}

TEST(WorkQueue, StopEndsEveryRanksSupply) {
  auto comm = parallel::Comm::world();
  parallel::WorkQueue q(comm, 1000);
  if (comm.is_root()) {
    ASSERT_TRUE(q.next().has_value());
    q.stop();
    q.stop();  // twice is fine
  }
  comm.barrier();
  EXPECT_FALSE(q.next().has_value());  // every rank, after the stop
  q.close();
}

TEST(SceneStore, RecordsRoundTripAndTornTailsAreIgnoredAtEveryByte) {
  auto comm = parallel::Comm::world();
  const auto dir = test::mpi_scratch_dir(comm);
  if (comm.size() > 1) return;  // one process's files: once is enough
  const fs::path file = dir / "s.bin";
  std::vector<dataset::SceneResult> full, stripped;
  {
    dataset::SceneStore store(file, true);
    for (std::int64_t i : {4, 1, 9}) {
      full.push_back(fake(i));
      stripped.push_back(fake(i));
      store.put(stripped.back());
      EXPECT_TRUE(stripped.back().stored.stripped);
      EXPECT_TRUE(stripped.back().approach_frames.empty());
    }
  }
  ASSERT_TRUE(fs::exists(file));  // durable: kept
  bool torn = true;
  const auto recs = dataset::scan_store(file, &torn);
  EXPECT_FALSE(torn);
  ASSERT_EQ(recs.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(recs[k].index, full[k].index);
    const auto s = dataset::load_stripped(file, recs[k]);
    EXPECT_EQ(s.id, full[k].id);
    EXPECT_EQ(s.approaches.size(), full[k].approaches.size());
    const auto back = dataset::load_stored(s);
    EXPECT_EQ(back.sequence_contacts, full[k].sequence_contacts);
    ASSERT_EQ(back.approach_frames.size(), full[k].approach_frames.size());
    EXPECT_EQ(back.approach_frames.back().transl, full[k].approach_frames.back().transl);
  }
  // Truncated at every byte: exactly the records that lie wholly before the cut are found.
  const auto size = static_cast<std::int64_t>(fs::file_size(file));
  std::ifstream in(file, std::ios::binary);
  std::vector<char> bytes(static_cast<std::size_t>(size));
  in.read(bytes.data(), size);
  const fs::path cut = dir / "cut.bin";
  int mismatches = 0;
  for (std::int64_t n = 0; n < size; ++n) {
    std::ofstream(cut, std::ios::binary | std::ios::trunc).write(bytes.data(), n);
    std::size_t whole = 0;
    for (const auto& r : recs)
      if (r.offset + r.bytes + r.small_bytes <= n) ++whole;
    const std::int64_t boundary =
        whole ? recs[whole - 1].offset + recs[whole - 1].bytes + recs[whole - 1].small_bytes : 0;
    bool t = false;
    const auto got = dataset::scan_store(cut, &t);
    if (got.size() != whole || t != (n != boundary)) ++mismatches;
  }
  EXPECT_EQ(mismatches, 0);
  // A flipped byte in the last full payload drops that record; in an earlier full payload the
  // scan keeps it (checked when read back) and load_stored refuses it.
  for (std::size_t k : {std::size_t{2}, std::size_t{0}}) {
    auto damaged = bytes;
    damaged[static_cast<std::size_t>(recs[k].offset + recs[k].bytes / 2)] ^= 0x5a;
    std::ofstream(cut, std::ios::binary | std::ios::trunc).write(damaged.data(), size);
    bool t = false;
    const auto got = dataset::scan_store(cut, &t);
    if (k == 2) {
      EXPECT_EQ(got.size(), 2u);
      EXPECT_TRUE(t);
    } else {
      ASSERT_EQ(got.size(), 3u);
      const auto s = dataset::load_stripped(cut, got[0]);
      EXPECT_THROW(dataset::load_stored(s), Error);
    }
  }
}

TEST(Checkpoint, ContinuesOnlyWhatTheSameConfigurationAndBuildMade) {
  auto comm = parallel::Comm::world();
  const auto dir = test::mpi_scratch_dir(comm) / "out.h5.checkpoint";
  const std::size_t n = 12;
  {
    dataset::Checkpoint c(dir, identity(), "auto", n, comm);
    EXPECT_EQ(c.attempt(), 1);
    EXPECT_TRUE(c.committed().empty());
    for (std::int64_t i = comm.rank(); i < 7; i += comm.size()) {
      auto r = fake(i);
      c.store().put(r);
    }
  }
  comm.barrier();
  std::set<std::int64_t> want{0, 1, 2, 3, 4, 5, 6};
  {
    dataset::Checkpoint c(dir, identity(), "require", n, comm);
    EXPECT_EQ(c.attempt(), 2);
    std::set<std::int64_t> got;
    for (const auto& u : c.committed()) {
      got.insert(u.record.index);
      EXPECT_EQ(dataset::load_stripped(u.file, u.record).id, fake(u.record.index).id);
    }
    EXPECT_EQ(got, want);
    // This attempt commits one more and duplicates one (the first record wins).
    if (comm.is_root()) {
      for (std::int64_t i : {9, 2}) {
        auto r = fake(i);
        c.store().put(r);
      }
    }
  }
  comm.barrier();
  want.insert(9);
  {
    dataset::Checkpoint c(dir, identity(), "auto", n, comm);
    EXPECT_EQ(c.attempt(), 3);
    std::set<std::int64_t> got;
    for (const auto& u : c.committed()) got.insert(u.record.index);
    EXPECT_EQ(got, want);
    EXPECT_EQ(c.committed().size(), want.size());
  }
  comm.barrier();
  // Another configuration: refused, naming the key and both values; another build; other
  // inputs; a catalogue too small for what was committed.
  auto other = identity();
  other.config = "run.seed = 1\ngrasp.scene_margin = 0.005\n";
  const auto e1 =
      test::config_error_message([&] { dataset::Checkpoint(dir, other, "auto", n, comm); });
  EXPECT_NE(e1.find("grasp.scene_margin (checkpoint 0.015, now 0.005)"), std::string::npos) << e1;
  EXPECT_NE(e1.find("--fresh"), std::string::npos) << e1;
  other = identity();
  other.commit = "def456";
  const auto e2 =
      test::config_error_message([&] { dataset::Checkpoint(dir, other, "auto", n, comm); });
  EXPECT_NE(e2.find("commit abc123"), std::string::npos) << e2;
  other = identity();
  other.inputs = 43;
  EXPECT_NE(test::config_error_message([&] {
              dataset::Checkpoint(dir, other, "auto", n, comm);
            }).find("other inputs"),
            std::string::npos);
  EXPECT_NE(test::config_error_message([&] {
              dataset::Checkpoint(dir, identity(), "auto", 5, comm);
            }).find("catalogue entry"),
            std::string::npos);
  // A torn tail (a crash in the middle of a record): that scene is not committed.
  comm.barrier();
  if (comm.is_root()) {
    const fs::path f = dir / "attempt-2-rank-0.bin";
    fs::resize_file(f, fs::file_size(f) - 3);
  }
  comm.barrier();
  {
    dataset::Checkpoint c(dir, identity(), "auto", n, comm);
    EXPECT_EQ(c.torn(), 1);
    std::set<std::int64_t> got;
    for (const auto& u : c.committed()) got.insert(u.record.index);
    // The torn record was attempt 2's duplicate of 2: attempt 1's copy stands, and 9 (before
    // the tear) is still committed.
    EXPECT_EQ(got, want);
  }
  comm.barrier();
  // never: discarded, a new checkpoint.
  {
    dataset::Checkpoint c(dir, identity(), "never", n, comm);
    EXPECT_EQ(c.attempt(), 1);
    EXPECT_TRUE(c.committed().empty());
    c.remove(comm);
  }
  EXPECT_FALSE(fs::exists(dir));
  // require without a checkpoint; a folder that is not a checkpoint.
  EXPECT_NE(test::config_error_message([&] {
              dataset::Checkpoint(dir, identity(), "require", n, comm);
            }).find("no checkpoint to restart from"),
            std::string::npos);
  comm.barrier();
  if (comm.is_root()) {
    fs::create_directories(dir);
    std::ofstream(dir / "thesis.tex") << "precious";
  }
  comm.barrier();
  EXPECT_NE(test::config_error_message([&] {
              dataset::Checkpoint(dir, identity(), "auto", n, comm);
            }).find("not a mogras checkpoint"),
            std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "thesis.tex"));
}
