#pragma once
// The walking clips tried for a receptacle: `count` distinct clips of the library (all when the
// library is smaller), drawn by a partial Fisher-Yates shuffle of 0..nclips-1 from the stream
// Rng({seed, hash_string(scene id), hash_string("clips"), receptacle}), where `receptacle` is
// the receptacle's index in the scene. Keyed by ids only, so the draw does not depend on ranks
// or threads. Rules of the whole approach stage: docs/approaches.md.
#include <cstdint>
#include <vector>

namespace mogras::dataset {

/// Clip indices in draw order: min(count, nclips) of them (none when count <= 0). A draw of
/// fewer clips is a prefix of a draw of more.
std::vector<int> draw_clips(std::uint64_t seed, std::uint64_t scene_key, std::uint64_t receptacle,
                            int nclips, std::int64_t count);

}  // namespace mogras::dataset
