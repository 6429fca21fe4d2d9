#pragma once
// Exact Euclidean distance transform on a voxel lattice (Felzenszwalb & Huttenlocher,
// "Distance Transforms of Sampled Functions", 2012): the 1-D transform
// D(p) = min_q ((p - q)^2 + f(q)) by the lower envelope of parabolas, applied separably along
// x, then y, then z. Distances are between voxel centres, squared, in voxel units, as exact
// integers.
// See docs/scenes.md, "Collision fields".
#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace mogras::geometry {

/// Value of voxels with no site anywhere in the grid.
inline constexpr std::uint32_t kNoSite = std::numeric_limits<std::uint32_t>::max();

/// For every voxel of an x-fastest grid with `dims`, the squared distance (voxel units) from
/// its centre to the centre of the nearest site (0 at sites); kNoSite everywhere if there is
/// none. Sites are the voxels with (mask != 0) == sites_nonzero. OpenMP over lines; identical
/// for any thread count. mask.size() and out.size() must equal the voxel count.
void squared_distance_transform(std::span<const std::uint8_t> mask, const std::array<int, 3>& dims,
                                bool sites_nonzero, std::span<std::uint32_t> out);
std::vector<std::uint32_t> squared_distance_transform(std::span<const std::uint8_t> mask,
                                                      const std::array<int, 3>& dims,
                                                      bool sites_nonzero);

/// Reference: for every voxel, the minimum over all sites, by brute force (O(N x sites)).
std::vector<std::uint32_t> squared_distance_transform_ref(std::span<const std::uint8_t> mask,
                                                          const std::array<int, 3>& dims,
                                                          bool sites_nonzero);

/// The 1-D lower-envelope transform in place: f[p] <- min_q ((p - q)^2 + f[q]), with kNoSite
/// entries treated as +infinity (never sites), in exact integer arithmetic. f values must be
/// below 2^32 - 1 and n below 2^20. Scratch buffers of n + 1 entries: v, zn, zd; out: n.
/// Exposed for tests.
void distance_transform_1d(std::uint32_t* f, int n, int* v, std::int64_t* zn, std::int64_t* zd,
                           std::uint32_t* out);

}  // namespace mogras::geometry
