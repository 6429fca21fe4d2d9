#include "mogras/dataset/scene_store.hpp"

#include <cerrno>
#include <cstring>
#include <vector>

#include "mogras/core/error.hpp"

namespace mogras::dataset {

SceneStore::SceneStore(const std::filesystem::path& dir, int rank)
    : file_(dir / ("rank-" + std::to_string(rank) + ".bin")) {
  fp_ = std::fopen(file_.c_str(), "wb");
  if (!fp_)
    throw Error(file_.string() + ": cannot create the scene store: " + std::strerror(errno));
}

SceneStore::~SceneStore() {
  if (fp_) std::fclose(fp_);
  std::error_code ec;
  std::filesystem::remove(file_, ec);
}

void SceneStore::put(SceneResult& r) {
  std::vector<std::uint8_t> bytes;
  serialize(r, bytes);
  if (std::fwrite(bytes.data(), 1, bytes.size(), fp_) != bytes.size() || std::fflush(fp_) != 0)
    throw Error(file_.string() + ": cannot store the result of scene " + r.id + ": " +
                std::strerror(errno));
  const std::int64_t offset = size_;
  size_ += static_cast<std::int64_t>(bytes.size());
  strip_rows(r, file_.string(), offset, static_cast<std::int64_t>(bytes.size()));
}

void SceneStore::flush() {
  if (std::fflush(fp_) != 0)
    throw Error(file_.string() + ": cannot flush the scene store: " + std::strerror(errno));
}

SceneResult load_stored(const SceneResult& stripped) {
  const StoredRows& s = stripped.stored;
  MOGRAS_CHECK(s.stripped, "load_stored: scene " << stripped.id << " was not stored");
  std::FILE* fp = std::fopen(s.file.c_str(), "rb");
  if (!fp) throw Error(s.file + ": cannot read the scene store: " + std::strerror(errno));
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(s.bytes));
  const bool ok = std::fseek(fp, static_cast<long>(s.offset), SEEK_SET) == 0 &&
                  std::fread(bytes.data(), 1, bytes.size(), fp) == bytes.size();
  std::fclose(fp);
  if (!ok)
    throw Error(s.file + ": cannot read " + std::to_string(s.bytes) + " bytes at " +
                std::to_string(s.offset) + " (the stored result of scene " + stripped.id + ")");
  auto rs = deserialize_results(bytes);
  if (rs.size() != 1 || rs[0].index != stripped.index)
    throw Error(s.file + ": the record at " + std::to_string(s.offset) +
                " is not the result of scene " + stripped.id);
  return std::move(rs[0]);
}

}  // namespace mogras::dataset
