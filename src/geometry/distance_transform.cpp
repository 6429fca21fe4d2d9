#include "mogras/geometry/distance_transform.hpp"

#include <algorithm>
#include <cstddef>

#include "mogras/core/error.hpp"

namespace mogras::geometry {

void distance_transform_1d(std::uint32_t* f, int n, int* v, std::int64_t* zn, std::int64_t* zd,
                           std::uint32_t* out) {
  // Lower envelope of the parabolas y = (p - q)^2 + f[q] over the finite q (Felzenszwalb &
  // Huttenlocher). v[0..k]: the parabolas of the envelope; parabola v[r] is lowest on
  // [z[r], z[r+1]], z[r] = zn[r] / zd[r] (zd > 0; zd = 0 encodes -inf at r = 0 and +inf at the
  // end). The intersection of parabolas q > r is ((f[q] + q^2) - (f[r] + r^2)) / (2 (q - r)),
  // kept as an exact fraction and compared by cross-multiplication (|numerators| < 2^33,
  // denominators <= 2n: the products fit in 64 bits). Integer arithmetic only: exact.
  // Fast path: a line of sites only stays as it is (common for the distance to free space).
  if (std::all_of(f, f + n, [](std::uint32_t x) { return x == 0; })) return;
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f[q] == kNoSite) continue;
    const std::int64_t fq = std::int64_t(f[q]) + std::int64_t(q) * q;
    if (k < 0) {
      k = 0;
      v[0] = q;
      zd[0] = 0;  // z[0] = -inf
      continue;
    }
    std::int64_t sn, sd;
    for (;;) {
      const int r = v[k];
      sn = fq - (std::int64_t(f[r]) + std::int64_t(r) * r);
      sd = 2 * std::int64_t(q - r);
      // Pop v[k] while s <= z[k]; z[0] = -inf stops at k = 0.
      if (zd[k] == 0 || sn * zd[k] > zn[k] * sd) break;
      --k;
    }
    ++k;
    v[k] = q;
    zn[k] = sn;
    zd[k] = sd;
  }
  if (k < 0) return;  // no finite entry: the line stays kNoSite
  // Sample at integer p: advance while z[r+1] < p (z[k+1] = +inf).
  int r = 0;
  for (int p = 0; p < n; ++p) {
    while (r < k && zn[r + 1] < std::int64_t(p) * zd[r + 1]) ++r;
    const std::int64_t d = p - v[r];
    out[p] = static_cast<std::uint32_t>(std::int64_t(f[v[r]]) + d * d);
  }
  std::copy(out, out + n, f);
}

namespace {

void check_dims(std::span<const std::uint8_t> mask, const std::array<int, 3>& dims) {
  MOGRAS_CHECK(dims[0] >= 0 && dims[1] >= 0 && dims[2] >= 0, "negative grid dims");
  const std::size_t n = std::size_t(dims[0]) * std::size_t(dims[1]) * std::size_t(dims[2]);
  MOGRAS_CHECK(mask.size() == n,
               "distance transform: mask has " << mask.size() << " voxels, dims give " << n);
  // Largest squared distance must fit below kNoSite.
  const double dmax =
      double(dims[0]) * dims[0] + double(dims[1]) * dims[1] + double(dims[2]) * dims[2];
  MOGRAS_CHECK(dmax < 4.0e9, "distance transform: grid too large for 32-bit distances");
}

// Lines along one axis are processed in blocks of B adjacent x positions: gather B strided
// lines into a buffer (B consecutive bytes of a row share cache lines), transform, scatter.
constexpr int kBlock = 16;

}  // namespace

std::vector<std::uint32_t> squared_distance_transform(std::span<const std::uint8_t> mask,
                                                      const std::array<int, 3>& dims,
                                                      bool sites_nonzero) {
  std::vector<std::uint32_t> d(mask.size());
  squared_distance_transform(mask, dims, sites_nonzero, d);
  return d;
}

void squared_distance_transform(std::span<const std::uint8_t> mask, const std::array<int, 3>& dims,
                                bool sites_nonzero, std::span<std::uint32_t> d) {
  check_dims(mask, dims);
  MOGRAS_CHECK(d.size() == mask.size(), "distance transform: output has "
                                            << d.size() << " entries for " << mask.size()
                                            << " voxels");
  const int nx = dims[0], ny = dims[1], nz = dims[2];
  const std::size_t sx = std::size_t(nx), sxy = sx * std::size_t(ny);
  if (d.empty()) return;

    // Pass 1, along x: for a binary input the 1-D transform is the squared distance to the
    // nearest site in the row (two sweeps).
#pragma omp parallel for collapse(2) schedule(static)
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      const std::size_t base = std::size_t(k) * sxy + std::size_t(j) * sx;
      const std::uint8_t* m = mask.data() + base;
      std::uint32_t* row = d.data() + base;
      constexpr std::int64_t far = std::int64_t(1) << 40;
      std::int64_t last = -far;
      for (int i = 0; i < nx; ++i) {
        if ((m[i] != 0) == sites_nonzero) last = i;
        row[i] = static_cast<std::uint32_t>(std::min<std::int64_t>(i - last, 1 << 20));
      }
      last = far;
      for (int i = nx - 1; i >= 0; --i) {
        if ((m[i] != 0) == sites_nonzero) last = i;
        const std::int64_t dist = std::min<std::int64_t>(row[i], last - i);
        row[i] = dist >= (1 << 20) ? kNoSite : static_cast<std::uint32_t>(dist * dist);
      }
    }

  // Passes 2 and 3, along y (lines within a z plane) and along z (lines within an x-z plane).
  for (int axis = 1; axis <= 2; ++axis) {
    const int len = axis == 1 ? ny : nz;
    const std::size_t stride = axis == 1 ? sx : sxy;
    const int outer = axis == 1 ? nz : ny;  // planes that hold whole lines
    if (len == 1) continue;
#pragma omp parallel
    {
      const std::size_t slen = static_cast<std::size_t>(len);
      std::vector<std::uint32_t> buf(slen * kBlock), out(slen);
      std::vector<int> v(slen);
      std::vector<std::int64_t> zn(slen + 1), zd(slen + 1);
#pragma omp for collapse(2) schedule(static)
      for (int o = 0; o < outer; ++o)
        for (int ib = 0; ib < (nx + kBlock - 1) / kBlock; ++ib) {
          const int i0 = ib * kBlock, bw = std::min(kBlock, nx - i0);
          const std::size_t base =
              std::size_t(i0) + (axis == 1 ? std::size_t(o) * sxy : std::size_t(o) * sx);
          for (int p = 0; p < len; ++p) {
            const std::uint32_t* src = d.data() + base + std::size_t(p) * stride;
            for (int b = 0; b < bw; ++b) buf[std::size_t(b) * len + p] = src[b];
          }
          for (int b = 0; b < bw; ++b)
            distance_transform_1d(buf.data() + std::size_t(b) * len, len, v.data(), zn.data(),
                                  zd.data(), out.data());
          for (int p = 0; p < len; ++p) {
            std::uint32_t* dst = d.data() + base + std::size_t(p) * stride;
            for (int b = 0; b < bw; ++b) dst[b] = buf[std::size_t(b) * len + p];
          }
        }
    }
  }
}

std::vector<std::uint32_t> squared_distance_transform_ref(std::span<const std::uint8_t> mask,
                                                          const std::array<int, 3>& dims,
                                                          bool sites_nonzero) {
  check_dims(mask, dims);
  const int nx = dims[0], ny = dims[1];
  std::vector<std::array<int, 3>> sites;
  for (std::size_t n = 0; n < mask.size(); ++n)
    if ((mask[n] != 0) == sites_nonzero)
      sites.push_back({int(n % nx), int((n / nx) % ny), int(n / (std::size_t(nx) * ny))});
  std::vector<std::uint32_t> d(mask.size(), kNoSite);
  for (std::size_t n = 0; n < mask.size(); ++n) {
    const int i = int(n % nx), j = int((n / nx) % ny), k = int(n / (std::size_t(nx) * ny));
    std::int64_t best = -1;
    for (const auto& s : sites) {
      const std::int64_t dx = i - s[0], dy = j - s[1], dz = k - s[2];
      const std::int64_t dd = dx * dx + dy * dy + dz * dz;
      if (best < 0 || dd < best) best = dd;
    }
    if (best >= 0) d[n] = static_cast<std::uint32_t>(best);
  }
  return d;
}

}  // namespace mogras::geometry
