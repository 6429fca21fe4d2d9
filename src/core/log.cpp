#include "mogras/core/log.hpp"

#include <atomic>
#include <cstdio>
#include <mutex>

namespace mogras::log {

namespace {
int g_rank = 0;
int g_size = 1;
Level g_level = Level::normal;
std::atomic<long> g_warnings{0};
std::mutex g_mutex;
thread_local std::string t_scene;

void emit(std::FILE* out, std::string_view tag, std::string_view msg, bool with_rank) {
  std::string line;
  line.reserve(msg.size() + 48);
  line += "mogras";
  if (with_rank && g_size > 1) {
    line += '[';
    line += std::to_string(g_rank);
    line += ']';
  }
  line += ": ";
  line += tag;
  if (!t_scene.empty()) {
    line += '[';
    line += t_scene;
    line += "] ";
  }
  line += msg;
  line += '\n';
  std::lock_guard lock(g_mutex);
  std::fwrite(line.data(), 1, line.size(), out);
  std::fflush(out);
}
}  // namespace

void init(int rank, int size, Level level) {
  g_rank = rank;
  g_size = size;
  g_level = level;
}
Level level() {
  return g_level;
}
int rank() {
  return g_rank;
}

SceneScope::SceneScope(std::string id) : previous_(std::move(t_scene)) {
  t_scene = std::move(id);
}
SceneScope::~SceneScope() {
  t_scene = std::move(previous_);
}

void write_info(std::string_view msg) {
  emit(stdout, "", msg, false);
}
void write_debug(std::string_view msg) {
  emit(stdout, "debug: ", msg, false);
}
void write_warning(std::string_view msg) {
  ++g_warnings;
  emit(stderr, "warning: ", msg, true);
}
void write_error(std::string_view msg) {
  emit(stderr, "error: ", msg, true);
}
long warning_count() {
  return g_warnings.load();
}

}  // namespace mogras::log
