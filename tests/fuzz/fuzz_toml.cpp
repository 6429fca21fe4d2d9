// libFuzzer target: the configuration reader (config/load.hpp, parse_config, in memory). The
// input is TOML text, optionally followed by a NUL byte and `--set` overrides, one per line. A
// configuration that is accepted must have a canonical effective TOML that is itself accepted
// and canonical (what `mogras config` prints, `mogras run` reads back to the same run), and
// its result TOML (the checkpoint identity) must not change on the way.
// docs/robustness.md, "Fuzzing".
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_support.hpp"
#include "mogras/config/load.hpp"

namespace {

using mogras::fuzz::accepts;
using namespace mogras;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const auto z = input.find('\0');
  const std::string text(input.substr(0, z));
  std::vector<std::string> overrides;
  if (z != std::string_view::npos) {
    std::string_view rest = input.substr(z + 1);
    while (!rest.empty()) {
      const auto nl = rest.find('\n');
      overrides.emplace_back(rest.substr(0, nl));
      rest.remove_prefix(nl == std::string_view::npos ? rest.size() : nl + 1);
    }
  }

  config::RunConfig cfg;
  if (!accepts([&] { cfg = config::parse_config(text, "fuzz.toml", overrides); })) return 0;
  config::RunConfig again;
  FUZZ_CHECK(accepts([&] { again = config::parse_config(cfg.effective_toml, "effective.toml"); }));
  FUZZ_CHECK(again.effective_toml == cfg.effective_toml);
  FUZZ_CHECK(config::result_toml(again) == config::result_toml(cfg));
  return 0;
}
