#include "dem/pair_kernel.hpp"

#include "dem/contact.hpp"
#include "dem/contact_history.hpp"

#include <algorithm>
#include <cmath>

#ifdef __AVX2__
// GCC 12's AVX-512 intrinsics initialise their undefined operands from themselves and warn of it
// where they are inlined (GCC bug 105593).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#endif

namespace drumseg::dem::kernel {

// ---- portable ----------------------------------------------------------------------------------

namespace {

void pack_portable(const GrainColumns& c, Position* pos, Motion* mot, std::int64_t i0, std::int64_t i1) {
  for (std::int64_t i = i0; i < i1; ++i) {
    pos[i] = {c.x[i], c.y[i], c.z[i], c.r[i]};
    mot[i] = {c.vx[i], c.vy[i], c.vz[i], c.wx[i], c.wy[i], c.wz[i], c.s[i], 0};
  }
}

void unpack_portable(const Position* pos, const Motion* mot, const FieldColumns& c, std::int64_t count) {
  for (std::int64_t k = 0; k < count; ++k) {
    c.x[k] = pos[k].x;
    c.y[k] = pos[k].y;
    c.z[k] = pos[k].z;
    c.r[k] = pos[k].r;
    c.vx[k] = mot[k].vx;
    c.vy[k] = mot[k].vy;
    c.vz[k] = mot[k].vz;
    c.wx[k] = mot[k].wx;
    c.wy[k] = mot[k].wy;
    c.wz[k] = mot[k].wz;
    c.s[k] = mot[k].species;
  }
}

void drain_portable(const SumColumns& f, Slot* slots, std::int64_t count, bool clear) {
  for (std::int64_t g = 0; g < count; ++g) {
    Slot& s = slots[g];
    f.fx[g] += s.fx;
    f.fy[g] += s.fy;
    f.fz[g] += s.fz;
    f.tx[g] += s.tx;
    f.ty[g] += s.ty;
    f.tz[g] += s.tz;
    if (clear) s = {};
  }
}

// Branch-free: every pair is written, and the count moves on past those within reach.
template <bool Periodic>
std::size_t close_pairs_portable(const std::int32_t* pi, const std::int32_t* pj, std::size_t count, double gap,
                                 const Position* pos, double length, std::int32_t* out_i, std::int32_t* out_j) {
  std::size_t n = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const std::int32_t i = pi[k], j = pj[k];
    const Position a = pos[i], b = pos[j];
    const double dx = b.x - a.x, dy = b.y - a.y;
    double dz = b.z - a.z;
    if constexpr (Periodic) dz = axial_image(dz, length);
    const double reach = a.r + b.r + gap;
    out_i[n] = i;
    out_j[n] = j;
    n += dx * dx + dy * dy + dz * dz < reach * reach;
  }
  return n;
}

// The distance test runs vectorised over the candidates, then the pairs within reach are appended
// branch-free.
template <bool Periodic>
std::size_t append_within_portable(std::int32_t i, double x, double y, double z, double reach, const Candidates& c,
                                   std::size_t k0, std::size_t k1, double length, std::int32_t* out_i,
                                   std::int32_t* out_j, std::size_t n) {
  const double* __restrict hx = c.x;
  const double* __restrict hy = c.y;
  const double* __restrict hz = c.z;
  const double* __restrict hr = c.r;
  unsigned char* __restrict within = c.within;
  for (std::size_t k = k0; k < k1; ++k) {
    const double dx = hx[k] - x, dy = hy[k] - y;
    double dz = hz[k] - z;
    if constexpr (Periodic) dz = axial_image(dz, length);
    const double r = reach + hr[k];
    within[k] = dx * dx + dy * dy + dz * dz < r * r;
  }
  const std::size_t first = n;
  for (std::size_t k = k0; k < k1; ++k) {
    out_j[n] = c.j[k];
    n += within[k];
  }
  std::fill(out_i + first, out_i + n, i);
  return n;
}

// A chunk's forces in phase 1, vectorised over the pairs, into per-pair arrays that stay in the L1
// cache for phase 2's scatter, which runs in list order (the order fixes the sums).
// One pair's force and torque arms into its grains' slots: +F and R_i n x F_t on i, -F and R_j n x F_t on j.
[[gnu::always_inline]] inline void scatter(Slot& si, Slot& sj, double ri, double rj, double fx, double fy, double fz,
                                           double tx, double ty, double tz) {
  si.fx += fx;
  si.fy += fy;
  si.fz += fz;
  sj.fx -= fx;
  sj.fy -= fy;
  sj.fz -= fz;
  si.tx += ri * tx;
  si.ty += ri * ty;
  si.tz += ri * tz;
  sj.tx += rj * tx;
  sj.ty += rj * ty;
  sj.tz += rj * tz;
}

template <bool Periodic>
double pair_forces_portable(const PairLaw& law, const Position* pos, const Motion* mot, const std::int32_t* ti,
                            const std::int32_t* tj, std::size_t n, Slot* slots, std::ptrdiff_t oi,
                            std::ptrdiff_t oj, std::ptrdiff_t mask) {
  constexpr std::size_t chunk = 256;
  alignas(64) double tfx[chunk], tfy[chunk], tfz[chunk], ttx[chunk], tty[chunk], ttz[chunk];
  double max_overlap = 0;
  const double l = law.length;
  for (std::size_t c0 = 0; c0 < n; c0 += chunk) {
    const std::size_t cn = std::min(chunk, n - c0);
    const std::int32_t* ci = ti + c0;
    const std::int32_t* cj = tj + c0;
#pragma omp simd reduction(max : max_overlap)
    for (std::size_t m = 0; m < cn; ++m) {
      const Position a = pos[ci[m]], b = pos[cj[m]];
      const Motion u = mot[ci[m]], v = mot[cj[m]];
      const PairGeometry g = pair_geometry<Periodic>(a, b, u, v, l);
      const PairCoefficients c{pair_coefficients(law, u, v)};
      const ContactForce f = contact_force(c, g.delta, g.nx, g.ny, g.nz, g.rvx, g.rvy, g.rvz);
      tfx[m] = f.fx;
      tfy[m] = f.fy;
      tfz[m] = f.fz;
      ttx[m] = f.tx;
      tty[m] = f.ty;
      ttz[m] = f.tz;
      max_overlap = std::max(max_overlap, g.delta / std::min(a.r, b.r));
    }
    for (std::size_t m = 0; m < cn; ++m)
      scatter(slots[(ci[m] + oi) & mask], slots[(cj[m] + oj) & mask], pos[ci[m]].r, pos[cj[m]].r, tfx[m], tfy[m],
              tfz[m], ttx[m], tty[m], ttz[m]);
  }
  return max_overlap;
}

}  // namespace

// ---- AVX2 --------------------------------------------------------------------------------------
// The AVX-512 kernels' arithmetic on four lanes, for the cores without AVX-512 (AMD before Zen 4,
// most of Intel's client cores): the same records, 4 x 4 transposes, and compression by a table.
#ifdef __AVX2__
namespace {

using Y = __m256d;

inline Y splat4(double v) { return _mm256_set1_pd(v); }
inline Y neg4(Y a) { return _mm256_xor_pd(a, splat4(-0.0)); }

// Four lanes as the contact law's lane type (dem/contact_law.hpp).
struct Lanes4 {
  Y v;
};
[[gnu::always_inline]] inline Lanes4 operator+(Lanes4 a, Lanes4 b) { return {_mm256_add_pd(a.v, b.v)}; }
[[gnu::always_inline]] inline Lanes4 operator-(Lanes4 a, Lanes4 b) { return {_mm256_sub_pd(a.v, b.v)}; }
[[gnu::always_inline]] inline Lanes4 operator*(Lanes4 a, Lanes4 b) { return {_mm256_mul_pd(a.v, b.v)}; }
[[gnu::always_inline]] inline Lanes4 operator/(Lanes4 a, Lanes4 b) { return {_mm256_div_pd(a.v, b.v)}; }
[[gnu::always_inline]] inline Lanes4 operator-(Lanes4 a) { return {neg4(a.v)}; }
[[gnu::always_inline]] inline Lanes4 sqrt(Lanes4 a) { return {_mm256_sqrt_pd(a.v)}; }
[[gnu::always_inline]] inline Lanes4 positive_part(Lanes4 a) {
  return {_mm256_and_pd(_mm256_cmp_pd(a.v, _mm256_setzero_pd(), _CMP_GT_OQ), a.v)};
}
[[gnu::always_inline]] inline Lanes4 select_le(Lanes4 a, Lanes4 b, Lanes4 x, Lanes4 y) {
  return {_mm256_blendv_pd(y.v, x.v, _mm256_cmp_pd(a.v, b.v, _CMP_LE_OQ))};
}

struct Quad {
  Y a, b, c, d;
};

// Rows to columns: four 4-double records as their four fields over four lanes, and back.
[[gnu::always_inline]] inline Quad transpose4(Y r0, Y r1, Y r2, Y r3) {
  const Y t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
  const Y t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
  return {_mm256_permute2f128_pd(t0, t2, 0x20), _mm256_permute2f128_pd(t1, t3, 0x20),
          _mm256_permute2f128_pd(t0, t2, 0x31), _mm256_permute2f128_pd(t1, t3, 0x31)};
}

// The four doubles at base + stride * idx[k], k = 0..3, as four vectors of four lanes.
[[gnu::always_inline]] inline Quad load_fields4(const double* base, std::ptrdiff_t stride, const std::int32_t* idx) {
  return transpose4(_mm256_load_pd(base + stride * idx[0]), _mm256_load_pd(base + stride * idx[1]),
                    _mm256_load_pd(base + stride * idx[2]), _mm256_load_pd(base + stride * idx[3]));
}

// Two vectors of four lanes as four grains' pairs of doubles, each in the low half of a vector.
[[gnu::always_inline]] inline Quad tails4(Y a, Y b) {
  const Y lo = _mm256_unpacklo_pd(a, b), hi = _mm256_unpackhi_pd(a, b);
  return {lo, hi, _mm256_permute2f128_pd(lo, lo, 0x01), _mm256_permute2f128_pd(hi, hi, 0x01)};
}

// Up to four pairs' indices; a short group is padded with its first pair, whose lanes are dropped.
struct Group4 {
  const std::int32_t *i, *j;
  std::size_t count;
  alignas(16) std::int32_t pad_i[4], pad_j[4];
  Group4(const std::int32_t* pi, const std::int32_t* pj, std::size_t left) : i(pi), j(pj), count(std::min<std::size_t>(4, left)) {
    if (count == 4) return;
    for (std::size_t k = 0; k < 4; ++k) {
      pad_i[k] = pi[k < count ? k : 0];
      pad_j[k] = pj[k < count ? k : 0];
    }
    i = pad_i;
    j = pad_j;
  }
};

// Byte shuffles that move the 32-bit lanes set in a 4-bit mask to the front, in order.
struct CompressTable {
  alignas(16) unsigned char control[16][16];
  constexpr CompressTable() : control{} {
    for (int m = 0; m < 16; ++m) {
      int out = 0;
      for (int lane = 0; lane < 4; ++lane)
        if (m & (1 << lane)) {
          for (int b = 0; b < 4; ++b) control[m][4 * out + b] = static_cast<unsigned char>(4 * lane + b);
          ++out;
        }
      for (; out < 4; ++out)
        for (int b = 0; b < 4; ++b) control[m][4 * out + b] = 0x80;
    }
  }
};
constexpr CompressTable compress_table;

[[gnu::always_inline]] inline __m128i compress4(__m128i v, int mask) {
  return _mm_shuffle_epi8(v, _mm_load_si128(reinterpret_cast<const __m128i*>(compress_table.control[mask])));
}

[[gnu::always_inline]] inline Y periodic_image4(Y dz, double length) {
  const Y one = splat4(1.0), half = splat4(0.5 * length);
  const Y up = _mm256_and_pd(_mm256_cmp_pd(dz, half, _CMP_GT_OQ), one);
  const Y down = _mm256_and_pd(_mm256_cmp_pd(dz, neg4(half), _CMP_LT_OQ), one);
  return _mm256_sub_pd(dz, _mm256_mul_pd(splat4(length), _mm256_sub_pd(up, down)));
}

// Four pairs at a time; a group's passing pairs are compressed and stored whole (the outputs have
// room for every pair, and the lanes past the count are overwritten or never read). The last,
// short group goes pair by pair.
template <bool Periodic>
std::size_t close_pairs_avx2(const std::int32_t* pi, const std::int32_t* pj, std::size_t count, double gap,
                             const Position* pos, double length, std::int32_t* out_i, std::int32_t* out_j) {
  const double* p = &pos[0].x;
  std::size_t n = 0, k = 0;
  for (; k + 4 <= count; k += 4) {
    const Quad a = load_fields4(p, 4, pi + k), b = load_fields4(p, 4, pj + k);
    const Y dx = _mm256_sub_pd(b.a, a.a), dy = _mm256_sub_pd(b.b, a.b);
    Y dz = _mm256_sub_pd(b.c, a.c);
    if constexpr (Periodic) dz = periodic_image4(dz, length);
    const Y reach = _mm256_add_pd(_mm256_add_pd(a.d, b.d), splat4(gap));
    const Y d2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz));
    const int in = _mm256_movemask_pd(_mm256_cmp_pd(d2, _mm256_mul_pd(reach, reach), _CMP_LT_OQ));
    const __m128i vi = _mm_loadu_si128(reinterpret_cast<const __m128i*>(pi + k));
    const __m128i vj = _mm_loadu_si128(reinterpret_cast<const __m128i*>(pj + k));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out_i + n), compress4(vi, in));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out_j + n), compress4(vj, in));
    n += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(in)));
  }
  return n + close_pairs_portable<Periodic>(pi + k, pj + k, count - k, gap, pos, length, out_i + n, out_j + n);
}

// Four candidates at a time, compressed as in close_pairs_avx2; the short tail in one masked group
// (a build calls this for a few short runs of each grain, and their tails one by one, each ending
// in a mispredicted branch, cost as much as the rest).
template <bool Periodic>
std::size_t append_within_avx2(std::int32_t i, double x, double y, double z, double reach, const Candidates& c,
                               std::size_t k0, std::size_t k1, double length, std::int32_t* out_i,
                               std::int32_t* out_j, std::size_t n) {
  const Y xi = splat4(x), yi = splat4(y), zi = splat4(z), ri = splat4(reach);
  const __m128i own = _mm_set1_epi32(i);
  const auto group = [&](std::size_t k, int valid, auto load, auto load_j) {
    const Y dx = _mm256_sub_pd(load(c.x + k), xi);
    const Y dy = _mm256_sub_pd(load(c.y + k), yi);
    Y dz = _mm256_sub_pd(load(c.z + k), zi);
    if constexpr (Periodic) dz = periodic_image4(dz, length);
    const Y r = _mm256_add_pd(ri, load(c.r + k));
    const Y d2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz));
    const int in = _mm256_movemask_pd(_mm256_cmp_pd(d2, _mm256_mul_pd(r, r), _CMP_LT_OQ)) & valid;
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out_j + n), compress4(load_j(c.j + k), in));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out_i + n), own);
    n += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(in)));
  };
  std::size_t k = k0;
  for (; k + 4 <= k1; k += 4)
    group(
        k, 0xF, [](const double* v) { return _mm256_loadu_pd(v); },
        [](const std::int32_t* v) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(v)); });
  if (k < k1) {
    const int left = static_cast<int>(k1 - k);
    const __m256i lanes = _mm256_cmpgt_epi64(_mm256_set1_epi64x(left), _mm256_setr_epi64x(0, 1, 2, 3));
    const __m128i lanes_j = _mm_cmpgt_epi32(_mm_set1_epi32(left), _mm_setr_epi32(0, 1, 2, 3));
    group(
        k, (1 << left) - 1, [&](const double* v) { return _mm256_maskload_pd(v, lanes); },
        [&](const std::int32_t* v) { return _mm_maskload_epi32(v, lanes_j); });
  }
  return n;
}

// Four pairs at a time, as pair_forces_avx512 does eight, in three passes over 64 pairs that meet
// in an L1-resident scratch: the geometry (to the first square root and division), the sliding
// velocity (to the second square root), then the forces and their scatter. A pair's chain of two
// square roots and three divisions is ~100 cycles on a Zen 3 core, and one loop over a whole pair
// is too long for the core to hold a second pair's instructions while it waits. The passes' shorter
// bodies overlap, and the first fetches the j's motions and slots into L1 for the others.
template <bool Periodic>
double pair_forces_avx2(const PairLaw& law, const Position* pos, const Motion* mot, const std::int32_t* ti,
                        const std::int32_t* tj, std::size_t n, Slot* slots, std::ptrdiff_t oi, std::ptrdiff_t oj,
                   std::ptrdiff_t mask) {
  constexpr std::size_t groups = 16;
  struct Geometry {
    Y nx, ny, nz, ri, rj, delta;
  };
  Geometry geo[groups];
  Sliding<Lanes4> sl[groups];
  const double* p = &pos[0].x;
  const double* u = &mot[0].vx;
  double* s = &slots[0].fx;
  const Y zero = _mm256_setzero_pd(), one = splat4(1.0);
  const auto pick = [](Y one_large, Y both_large, const double (&c)[3]) {
    return _mm256_blendv_pd(_mm256_blendv_pd(splat4(c[0]), splat4(c[1]), one_large), splat4(c[2]), both_large);
  };
  Y max_overlap = zero;
  for (std::size_t c0 = 0; c0 < n; c0 += 4 * groups) {
    const std::size_t cn = std::min(4 * groups, n - c0), ng = (cn + 3) / 4;
    for (std::size_t q = 0; q < ng; ++q) {
      const Group4 g(ti + c0 + 4 * q, tj + c0 + 4 * q, cn - 4 * q);
      for (std::size_t k = 0; k < 4; ++k) {
        _mm_prefetch(reinterpret_cast<const char*>(u + 8 * g.j[k]), _MM_HINT_T0);
        _mm_prefetch(reinterpret_cast<const char*>(s + 8 * ((g.j[k] + oj) & mask)), _MM_HINT_T0);
      }
      const Quad a = load_fields4(p, 4, g.i), b = load_fields4(p, 4, g.j);
      const Y dx = _mm256_sub_pd(b.a, a.a), dy = _mm256_sub_pd(b.b, a.b);
      Y dz = _mm256_sub_pd(b.c, a.c);
      if constexpr (Periodic) dz = periodic_image4(dz, law.length);
      const Y ri = a.d, rj = b.d;
      const Y r = _mm256_sqrt_pd(
          _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz)));
      const Y delta = _mm256_sub_pd(_mm256_add_pd(ri, rj), r);
      const Y inv_r = _mm256_div_pd(one, r);
      geo[q] = {_mm256_mul_pd(dx, inv_r), _mm256_mul_pd(dy, inv_r), _mm256_mul_pd(dz, inv_r), ri, rj, delta};
      // A padded lane repeats the group's first pair, so it cannot raise the maximum.
      max_overlap = _mm256_max_pd(_mm256_div_pd(delta, _mm256_min_pd(rj, ri)), max_overlap);
    }
    for (std::size_t q = 0; q < ng; ++q) {
      const Group4 g(ti + c0 + 4 * q, tj + c0 + 4 * q, cn - 4 * q);
      const Quad ua = load_fields4(u, 8, g.i), ub = load_fields4(u, 8, g.j);
      // The second half of a motion: spin y and z, the species.
      const Quad wa = load_fields4(u + 4, 8, g.i), wb = load_fields4(u + 4, 8, g.j);
      const Geometry& e = geo[q];
      const Y ax = _mm256_add_pd(_mm256_mul_pd(e.ri, ua.d), _mm256_mul_pd(e.rj, ub.d));
      const Y ay = _mm256_add_pd(_mm256_mul_pd(e.ri, wa.a), _mm256_mul_pd(e.rj, wb.a));
      const Y az = _mm256_add_pd(_mm256_mul_pd(e.ri, wa.b), _mm256_mul_pd(e.rj, wb.b));
      const Y rvx =
          _mm256_add_pd(_mm256_sub_pd(ua.a, ub.a), _mm256_sub_pd(_mm256_mul_pd(ay, e.nz), _mm256_mul_pd(az, e.ny)));
      const Y rvy =
          _mm256_add_pd(_mm256_sub_pd(ua.b, ub.b), _mm256_sub_pd(_mm256_mul_pd(az, e.nx), _mm256_mul_pd(ax, e.nz)));
      const Y rvz =
          _mm256_add_pd(_mm256_sub_pd(ua.c, ub.c), _mm256_sub_pd(_mm256_mul_pd(ax, e.ny), _mm256_mul_pd(ay, e.nx)));
      const Y large_i = _mm256_cmp_pd(wa.c, zero, _CMP_GT_OQ), large_j = _mm256_cmp_pd(wb.c, zero, _CMP_GT_OQ);
      const Y one_large = _mm256_xor_pd(large_i, large_j), both_large = _mm256_and_pd(large_i, large_j);
      const LawCoefficients<Lanes4> c{{pick(one_large, both_large, law.k)}, {pick(one_large, both_large, law.gamma)},
                                      {pick(one_large, both_large, law.mu)}, {pick(one_large, both_large, law.gamma_t)}};
      sl[q] = normal_and_sliding(c, {e.delta}, {e.nx}, {e.ny}, {e.nz}, {rvx}, {rvy}, {rvz});
    }
    for (std::size_t q = 0; q < ng; ++q) {
      const Group4 g(ti + c0 + 4 * q, tj + c0 + 4 * q, cn - 4 * q);
      const Geometry& e = geo[q];
      const LawForce<Lanes4> f = tangential_and_total(sl[q], {e.nx}, {e.ny}, {e.nz});
      const Y fx = f.fx.v, fy = f.fy.v, fz = f.fz.v, tx = f.tx.v, ty = f.ty.v, tz = f.tz.v;
      // A slot is (fx, fy, fz, tx), then (ty, tz) and its pads, which stay zero.
      const Quad lo_i = transpose4(fx, fy, fz, _mm256_mul_pd(e.ri, tx));
      const Quad lo_j = transpose4(neg4(fx), neg4(fy), neg4(fz), _mm256_mul_pd(e.rj, tx));
      const Quad hi_i = tails4(_mm256_mul_pd(e.ri, ty), _mm256_mul_pd(e.ri, tz));
      const Quad hi_j = tails4(_mm256_mul_pd(e.rj, ty), _mm256_mul_pd(e.rj, tz));
      const auto add = [&](Y lo, Y hi, std::int32_t grain, std::ptrdiff_t o) {
        double* at = s + 8 * ((grain + o) & mask);
        _mm256_store_pd(at, _mm256_add_pd(_mm256_load_pd(at), lo));
        _mm_store_pd(at + 4, _mm_add_pd(_mm_load_pd(at + 4), _mm256_castpd256_pd128(hi)));
      };
      if (g.count == 4) {
        add(lo_i.a, hi_i.a, g.i[0], oi);
        add(lo_j.a, hi_j.a, g.j[0], oj);
        add(lo_i.b, hi_i.b, g.i[1], oi);
        add(lo_j.b, hi_j.b, g.j[1], oj);
        add(lo_i.c, hi_i.c, g.i[2], oi);
        add(lo_j.c, hi_j.c, g.j[2], oj);
        add(lo_i.d, hi_i.d, g.i[3], oi);
        add(lo_j.d, hi_j.d, g.j[3], oj);
      } else {
        const Y li[4] = {lo_i.a, lo_i.b, lo_i.c, lo_i.d}, hi4[4] = {hi_i.a, hi_i.b, hi_i.c, hi_i.d};
        const Y lj[4] = {lo_j.a, lo_j.b, lo_j.c, lo_j.d}, hj[4] = {hi_j.a, hi_j.b, hi_j.c, hi_j.d};
        for (std::size_t k = 0; k < g.count; ++k) {
          add(li[k], hi4[k], g.i[k], oi);
          add(lj[k], hj[k], g.j[k], oj);
        }
      }
    }
  }
  const __m128d half = _mm_max_pd(_mm256_castpd256_pd128(max_overlap), _mm256_extractf128_pd(max_overlap, 1));
  return std::max(_mm_cvtsd_f64(half), _mm_cvtsd_f64(_mm_unpackhi_pd(half, half)));
}

void pack_avx2(const GrainColumns& c, Position* pos, Motion* mot, std::int64_t i0, std::int64_t i1) {
  double* __restrict p = &pos[0].x;
  double* __restrict u = &mot[0].vx;
  const Y zero = _mm256_setzero_pd();
  std::int64_t i = i0;
  for (; i + 4 <= i1; i += 4) {
    const Quad at = transpose4(_mm256_loadu_pd(c.x + i), _mm256_loadu_pd(c.y + i), _mm256_loadu_pd(c.z + i),
                               _mm256_loadu_pd(c.r + i));
    const Quad lo = transpose4(_mm256_loadu_pd(c.vx + i), _mm256_loadu_pd(c.vy + i), _mm256_loadu_pd(c.vz + i),
                               _mm256_loadu_pd(c.wx + i));
    const Quad hi = transpose4(_mm256_loadu_pd(c.wy + i), _mm256_loadu_pd(c.wz + i), _mm256_loadu_pd(c.s + i), zero);
    const Y rec[4] = {at.a, at.b, at.c, at.d}, mlo[4] = {lo.a, lo.b, lo.c, lo.d}, mhi[4] = {hi.a, hi.b, hi.c, hi.d};
    for (int q = 0; q < 4; ++q) {
      _mm256_store_pd(p + 4 * (i + q), rec[q]);
      _mm256_store_pd(u + 8 * (i + q), mlo[q]);
      _mm256_store_pd(u + 8 * (i + q) + 4, mhi[q]);
    }
  }
  pack_portable(c, pos, mot, i, i1);
}

// The indices of consecutive records, for the loaders above.
constexpr std::int32_t identity4[4] = {0, 1, 2, 3};

void unpack_avx2(const Position* pos, const Motion* mot, const FieldColumns& c, std::int64_t count) {
  const double* p = &pos[0].x;
  const double* u = &mot[0].vx;
  std::int64_t k = 0;
  for (; k + 4 <= count; k += 4) {
    const Quad at = load_fields4(p + 4 * k, 4, identity4);
    const Quad lo = load_fields4(u + 8 * k, 8, identity4);
    const Quad hi = load_fields4(u + 8 * k + 4, 8, identity4);
    _mm256_storeu_pd(c.x + k, at.a);
    _mm256_storeu_pd(c.y + k, at.b);
    _mm256_storeu_pd(c.z + k, at.c);
    _mm256_storeu_pd(c.r + k, at.d);
    _mm256_storeu_pd(c.vx + k, lo.a);
    _mm256_storeu_pd(c.vy + k, lo.b);
    _mm256_storeu_pd(c.vz + k, lo.c);
    _mm256_storeu_pd(c.wx + k, lo.d);
    _mm256_storeu_pd(c.wy + k, hi.a);
    _mm256_storeu_pd(c.wz + k, hi.b);
    _mm256_storeu_pd(c.s + k, hi.c);
  }
  unpack_portable(pos + k, mot + k, c.from(k), count - k);
}

void drain_avx2(const SumColumns& f, Slot* slots, std::int64_t count, bool clear) {
  double* __restrict s = &slots[0].fx;
  const Y zero = _mm256_setzero_pd();
  std::int64_t g = 0;
  for (; g + 4 <= count; g += 4) {
    double* at = s + 8 * g;
    const Quad a = transpose4(_mm256_load_pd(at), _mm256_load_pd(at + 8), _mm256_load_pd(at + 16), _mm256_load_pd(at + 24));
    const Quad b = transpose4(_mm256_load_pd(at + 4), _mm256_load_pd(at + 12), _mm256_load_pd(at + 20),
                              _mm256_load_pd(at + 28));
    _mm256_storeu_pd(f.fx + g, _mm256_add_pd(_mm256_loadu_pd(f.fx + g), a.a));
    _mm256_storeu_pd(f.fy + g, _mm256_add_pd(_mm256_loadu_pd(f.fy + g), a.b));
    _mm256_storeu_pd(f.fz + g, _mm256_add_pd(_mm256_loadu_pd(f.fz + g), a.c));
    _mm256_storeu_pd(f.tx + g, _mm256_add_pd(_mm256_loadu_pd(f.tx + g), a.d));
    _mm256_storeu_pd(f.ty + g, _mm256_add_pd(_mm256_loadu_pd(f.ty + g), b.a));
    _mm256_storeu_pd(f.tz + g, _mm256_add_pd(_mm256_loadu_pd(f.tz + g), b.b));
    if (clear)
      for (int q = 0; q < 8; ++q) _mm256_store_pd(at + 4 * q, zero);
  }
  drain_portable(f.from(g), slots + g, count - g, clear);
}

}  // namespace
#endif

// ---- AVX-512 -----------------------------------------------------------------------------------
#ifdef __AVX512F__
namespace {

using V = __m512d;

inline V splat(double v) { return _mm512_set1_pd(v); }
inline V neg(V a) { return _mm512_xor_pd(a, splat(-0.0)); }

// Eight lanes as the contact law's lane type (dem/contact_law.hpp).
struct Lanes8 {
  V v;
};
[[gnu::always_inline]] inline Lanes8 operator+(Lanes8 a, Lanes8 b) { return {_mm512_add_pd(a.v, b.v)}; }
[[gnu::always_inline]] inline Lanes8 operator-(Lanes8 a, Lanes8 b) { return {_mm512_sub_pd(a.v, b.v)}; }
[[gnu::always_inline]] inline Lanes8 operator*(Lanes8 a, Lanes8 b) { return {_mm512_mul_pd(a.v, b.v)}; }
[[gnu::always_inline]] inline Lanes8 operator/(Lanes8 a, Lanes8 b) { return {_mm512_div_pd(a.v, b.v)}; }
[[gnu::always_inline]] inline Lanes8 operator-(Lanes8 a) { return {neg(a.v)}; }
[[gnu::always_inline]] inline Lanes8 sqrt(Lanes8 a) { return {_mm512_sqrt_pd(a.v)}; }
[[gnu::always_inline]] inline Lanes8 positive_part(Lanes8 a) {
  return {_mm512_maskz_mov_pd(_mm512_cmp_pd_mask(a.v, _mm512_setzero_pd(), _CMP_GT_OQ), a.v)};
}
[[gnu::always_inline]] inline Lanes8 select_le(Lanes8 a, Lanes8 b, Lanes8 x, Lanes8 y) {
  return {_mm512_mask_blend_pd(_mm512_cmp_pd_mask(a.v, b.v, _CMP_LE_OQ), y.v, x.v)};
}

struct Four {
  V a, b, c, d;
};

// Rows r0..r3 each hold two 4-double records, lanes (k, k + 4) in row k: the records' four
// fields, each as one vector over the eight lanes.
[[gnu::always_inline]] inline Four fields_of(V r0, V r1, V r2, V r3) {
  const __m512i lo = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0);
  const __m512i hi = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
  const V t0 = _mm512_unpacklo_pd(r0, r1), t1 = _mm512_unpackhi_pd(r0, r1);
  const V t2 = _mm512_unpacklo_pd(r2, r3), t3 = _mm512_unpackhi_pd(r2, r3);
  return {_mm512_permutex2var_pd(t0, lo, t2), _mm512_permutex2var_pd(t1, lo, t3), _mm512_permutex2var_pd(t0, hi, t2),
          _mm512_permutex2var_pd(t1, hi, t3)};
}

// The four doubles at base + stride * idx[k], k = 0..7, as four vectors of eight lanes.
[[gnu::always_inline]] inline Four load_fields(const double* base, std::ptrdiff_t stride, const std::int32_t* idx) {
  const auto row = [&](int k) {
    return _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(base + stride * idx[k])),
                              _mm256_load_pd(base + stride * idx[k + 4]), 1);
  };
  return fields_of(row(0), row(1), row(2), row(3));
}

struct Eight {
  V v0, v1, v2, v3, v4, v5, v6, v7;
};

// The 8 x 8 transpose: rows to columns, or records to fields and back. (Named registers, not
// arrays: GCC keeps arrays of vectors on the stack.)
[[gnu::always_inline]] inline Eight transpose(V r0, V r1, V r2, V r3, V r4, V r5, V r6, V r7) {
  const __m512i lo = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0);
  const __m512i hi = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
  const V a0 = _mm512_unpacklo_pd(r0, r1), a1 = _mm512_unpackhi_pd(r0, r1);
  const V a2 = _mm512_unpacklo_pd(r2, r3), a3 = _mm512_unpackhi_pd(r2, r3);
  const V a4 = _mm512_unpacklo_pd(r4, r5), a5 = _mm512_unpackhi_pd(r4, r5);
  const V a6 = _mm512_unpacklo_pd(r6, r7), a7 = _mm512_unpackhi_pd(r6, r7);
  // Columns (0, 4), (1, 5), (2, 6), (3, 7) of rows 0-3, then of rows 4-7.
  const V b0 = _mm512_permutex2var_pd(a0, lo, a2), b1 = _mm512_permutex2var_pd(a1, lo, a3);
  const V b2 = _mm512_permutex2var_pd(a0, hi, a2), b3 = _mm512_permutex2var_pd(a1, hi, a3);
  const V b4 = _mm512_permutex2var_pd(a4, lo, a6), b5 = _mm512_permutex2var_pd(a5, lo, a7);
  const V b6 = _mm512_permutex2var_pd(a4, hi, a6), b7 = _mm512_permutex2var_pd(a5, hi, a7);
  return {_mm512_shuffle_f64x2(b0, b4, 0x44), _mm512_shuffle_f64x2(b1, b5, 0x44), _mm512_shuffle_f64x2(b2, b6, 0x44),
          _mm512_shuffle_f64x2(b3, b7, 0x44), _mm512_shuffle_f64x2(b0, b4, 0xEE), _mm512_shuffle_f64x2(b1, b5, 0xEE),
          _mm512_shuffle_f64x2(b2, b6, 0xEE), _mm512_shuffle_f64x2(b3, b7, 0xEE)};
}

// Four fields over eight grains as eight 4-double records, two to a vector: (0, 1), (2, 3), ...
[[gnu::always_inline]] inline Four records_of(V x, V y, V z, V r) {
  const __m512i lo = _mm512_set_epi64(11, 10, 3, 2, 9, 8, 1, 0);
  const __m512i hi = _mm512_set_epi64(15, 14, 7, 6, 13, 12, 5, 4);
  const V t0 = _mm512_unpacklo_pd(x, y), t1 = _mm512_unpackhi_pd(x, y);
  const V t2 = _mm512_unpacklo_pd(z, r), t3 = _mm512_unpackhi_pd(z, r);
  // Records (0, 2), (1, 3), (4, 6), (5, 7).
  const V u0 = _mm512_permutex2var_pd(t0, lo, t2), u1 = _mm512_permutex2var_pd(t1, lo, t3);
  const V u2 = _mm512_permutex2var_pd(t0, hi, t2), u3 = _mm512_permutex2var_pd(t1, hi, t3);
  return {_mm512_shuffle_f64x2(u0, u1, 0x44), _mm512_shuffle_f64x2(u0, u1, 0xEE), _mm512_shuffle_f64x2(u2, u3, 0x44),
          _mm512_shuffle_f64x2(u2, u3, 0xEE)};
}

// Up to eight pairs' indices; a short group is padded with its first pair, whose lanes are
// masked out.
struct Group {
  const std::int32_t *i, *j;
  std::size_t count;
  __mmask8 valid;
  alignas(32) std::int32_t pad_i[8], pad_j[8];
  Group(const std::int32_t* pi, const std::int32_t* pj, std::size_t left) : i(pi), j(pj), count(std::min<std::size_t>(8, left)) {
    valid = static_cast<__mmask8>((1u << count) - 1);
    if (count == 8) return;
    for (std::size_t k = 0; k < 8; ++k) {
      pad_i[k] = pi[k < count ? k : 0];
      pad_j[k] = pj[k < count ? k : 0];
    }
    i = pad_i;
    j = pad_j;
  }
};

[[gnu::always_inline]] inline V periodic_image(V dz, double length) {
  const V one = splat(1.0), half = splat(0.5 * length);
  const V up = _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(dz, half, _CMP_GT_OQ), one);
  const V down = _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(dz, neg(half), _CMP_LT_OQ), one);
  return _mm512_sub_pd(dz, _mm512_mul_pd(splat(length), _mm512_sub_pd(up, down)));
}

template <bool Periodic>
std::size_t close_pairs_avx512(const std::int32_t* pi, const std::int32_t* pj, std::size_t count, double gap,
                               const Position* pos, double length, std::int32_t* out_i, std::int32_t* out_j) {
  const double* p = &pos[0].x;
  std::size_t n = 0;
  for (std::size_t k = 0; k < count; k += 8) {
    const Group g(pi + k, pj + k, count - k);
    const Four a = load_fields(p, 4, g.i), b = load_fields(p, 4, g.j);
    const V dx = _mm512_sub_pd(b.a, a.a), dy = _mm512_sub_pd(b.b, a.b);
    V dz = _mm512_sub_pd(b.c, a.c);
    if constexpr (Periodic) dz = periodic_image(dz, length);
    const V reach = _mm512_add_pd(_mm512_add_pd(a.d, b.d), splat(gap));
    const V d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
    const __mmask8 in = _mm512_mask_cmp_pd_mask(g.valid, d2, _mm512_mul_pd(reach, reach), _CMP_LT_OQ);
    // Compressed in a register and stored under a mask: the compressing store to memory is
    // microcoded on AMD's cores.
    const __mmask8 head = static_cast<__mmask8>((1u << __builtin_popcount(in)) - 1);
    const __m256i vi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(g.i));
    const __m256i vj = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(g.j));
    _mm256_mask_storeu_epi32(out_i + n, head, _mm256_maskz_compress_epi32(in, vi));
    _mm256_mask_storeu_epi32(out_j + n, head, _mm256_maskz_compress_epi32(in, vj));
    n += static_cast<std::size_t>(__builtin_popcount(in));
  }
  return n;
}

// Eight candidates at a time, the passing indices compressed as in close_pairs_avx512.
template <bool Periodic>
std::size_t append_within_avx512(std::int32_t i, double x, double y, double z, double reach, const Candidates& c,
                                 std::size_t k0, std::size_t k1, double length, std::int32_t* out_i,
                                 std::int32_t* out_j, std::size_t n) {
  const V xi = splat(x), yi = splat(y), zi = splat(z), ri = splat(reach);
  const __m256i own = _mm256_set1_epi32(i);
  for (std::size_t k = k0; k < k1; k += 8) {
    const __mmask8 valid = static_cast<__mmask8>(k1 - k >= 8 ? 0xFF : (1u << (k1 - k)) - 1);
    const V dx = _mm512_sub_pd(_mm512_maskz_loadu_pd(valid, c.x + k), xi);
    const V dy = _mm512_sub_pd(_mm512_maskz_loadu_pd(valid, c.y + k), yi);
    V dz = _mm512_sub_pd(_mm512_maskz_loadu_pd(valid, c.z + k), zi);
    if constexpr (Periodic) dz = periodic_image(dz, length);
    const V r = _mm512_add_pd(ri, _mm512_maskz_loadu_pd(valid, c.r + k));
    const V d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
    const __mmask8 in = _mm512_mask_cmp_pd_mask(valid, d2, _mm512_mul_pd(r, r), _CMP_LT_OQ);
    const __mmask8 head = static_cast<__mmask8>((1u << __builtin_popcount(in)) - 1);
    const __m256i j = _mm256_maskz_loadu_epi32(valid, c.j + k);
    _mm256_mask_storeu_epi32(out_j + n, head, _mm256_maskz_compress_epi32(in, j));
    _mm256_mask_storeu_epi32(out_i + n, head, own);
    n += static_cast<std::size_t>(__builtin_popcount(in));
  }
  return n;
}

// Eight pairs at a time, in three passes over 64 pairs that meet in an L1-resident scratch, as
// pair_forces_avx2 does: the geometry (to the first square root and division), the sliding velocity
// (to the second square root), then the forces, turned back into records and added into the grains'
// slots pair by pair in list order. The first pass fetches the j's motions and slots into L1 for
// the others.
template <bool Periodic>
double pair_forces_avx512(const PairLaw& law, const Position* pos, const Motion* mot, const std::int32_t* ti,
                          const std::int32_t* tj, std::size_t n, Slot* slots, std::ptrdiff_t oi, std::ptrdiff_t oj,
                   std::ptrdiff_t mask) {
  constexpr std::size_t groups = 8;
  struct Geometry {
    V nx, ny, nz, ri, rj, delta;
  };
  Geometry geo[groups];
  Sliding<Lanes8> sl[groups];
  const double* p = &pos[0].x;
  const double* u = &mot[0].vx;
  double* s = &slots[0].fx;
  const V zero = _mm512_setzero_pd(), one = splat(1.0);
  // By the kind: none, one or both grains large.
  const auto pick = [](__mmask8 one_large, __mmask8 both_large, const double (&c)[3]) {
    return _mm512_mask_blend_pd(both_large, _mm512_mask_blend_pd(one_large, splat(c[0]), splat(c[1])), splat(c[2]));
  };
  V max_overlap = zero;
  for (std::size_t c0 = 0; c0 < n; c0 += 8 * groups) {
    const std::size_t cn = std::min(8 * groups, n - c0), ng = (cn + 7) / 8;
    for (std::size_t q = 0; q < ng; ++q) {
      const Group g(ti + c0 + 8 * q, tj + c0 + 8 * q, cn - 8 * q);
      for (std::size_t k = 0; k < 8; ++k) {
        _mm_prefetch(reinterpret_cast<const char*>(u + 8 * g.j[k]), _MM_HINT_T0);
        _mm_prefetch(reinterpret_cast<const char*>(s + 8 * ((g.j[k] + oj) & mask)), _MM_HINT_T0);
      }
      const Four a = load_fields(p, 4, g.i), b = load_fields(p, 4, g.j);
      const V dx = _mm512_sub_pd(b.a, a.a), dy = _mm512_sub_pd(b.b, a.b);
      V dz = _mm512_sub_pd(b.c, a.c);
      if constexpr (Periodic) dz = periodic_image(dz, law.length);
      const V ri = a.d, rj = b.d;
      const V r = _mm512_sqrt_pd(
          _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz)));
      const V delta = _mm512_sub_pd(_mm512_add_pd(ri, rj), r);
      const V inv_r = _mm512_div_pd(one, r);
      geo[q] = {_mm512_mul_pd(dx, inv_r), _mm512_mul_pd(dy, inv_r), _mm512_mul_pd(dz, inv_r), ri, rj, delta};
      // std::max(max, x) keeps max where x is NaN; so does max_pd(x, max).
      max_overlap = _mm512_mask_max_pd(max_overlap, g.valid, _mm512_div_pd(delta, _mm512_min_pd(rj, ri)), max_overlap);
    }
    for (std::size_t q = 0; q < ng; ++q) {
      const Group g(ti + c0 + 8 * q, tj + c0 + 8 * q, cn - 8 * q);
      const Four ua = load_fields(u, 8, g.i), ub = load_fields(u, 8, g.j);
      const Four wa = load_fields(u + 4, 8, g.i), wb = load_fields(u + 4, 8, g.j);
      const Geometry& e = geo[q];
      // Spins: wx is the fourth field of the first half of Motion, wy and wz the first two of the
      // second, and the species its third.
      const V ax = _mm512_add_pd(_mm512_mul_pd(e.ri, ua.d), _mm512_mul_pd(e.rj, ub.d));
      const V ay = _mm512_add_pd(_mm512_mul_pd(e.ri, wa.a), _mm512_mul_pd(e.rj, wb.a));
      const V az = _mm512_add_pd(_mm512_mul_pd(e.ri, wa.b), _mm512_mul_pd(e.rj, wb.b));
      const V rvx =
          _mm512_add_pd(_mm512_sub_pd(ua.a, ub.a), _mm512_sub_pd(_mm512_mul_pd(ay, e.nz), _mm512_mul_pd(az, e.ny)));
      const V rvy =
          _mm512_add_pd(_mm512_sub_pd(ua.b, ub.b), _mm512_sub_pd(_mm512_mul_pd(az, e.nx), _mm512_mul_pd(ax, e.nz)));
      const V rvz =
          _mm512_add_pd(_mm512_sub_pd(ua.c, ub.c), _mm512_sub_pd(_mm512_mul_pd(ax, e.ny), _mm512_mul_pd(ay, e.nx)));
      const __mmask8 large_i = _mm512_cmp_pd_mask(wa.c, zero, _CMP_GT_OQ);
      const __mmask8 large_j = _mm512_cmp_pd_mask(wb.c, zero, _CMP_GT_OQ);
      const __mmask8 one_large = large_i ^ large_j, both_large = large_i & large_j;
      const LawCoefficients<Lanes8> c{{pick(one_large, both_large, law.k)}, {pick(one_large, both_large, law.gamma)},
                                      {pick(one_large, both_large, law.mu)}, {pick(one_large, both_large, law.gamma_t)}};
      sl[q] = normal_and_sliding(c, {e.delta}, {e.nx}, {e.ny}, {e.nz}, {rvx}, {rvy}, {rvz});
    }
    for (std::size_t q = 0; q < ng; ++q) {
      const Group g(ti + c0 + 8 * q, tj + c0 + 8 * q, cn - 8 * q);
      const Geometry& e = geo[q];
      const LawForce<Lanes8> f = tangential_and_total(sl[q], {e.nx}, {e.ny}, {e.nz});
      const V fx = f.fx.v, fy = f.fy.v, fz = f.fz.v, tx = f.tx.v, ty = f.ty.v, tz = f.tz.v;
      const Eight to_i = transpose(fx, fy, fz, _mm512_mul_pd(e.ri, tx), _mm512_mul_pd(e.ri, ty),
                                   _mm512_mul_pd(e.ri, tz), zero, zero);
      const Eight to_j = transpose(neg(fx), neg(fy), neg(fz), _mm512_mul_pd(e.rj, tx), _mm512_mul_pd(e.rj, ty),
                                   _mm512_mul_pd(e.rj, tz), zero, zero);
      // x - y and x + (-y) round alike: the sums are those of the portable kernel.
      const auto add = [&](std::size_t m, V on_i, V on_j) {
        double* at = s + 8 * ((g.i[m] + oi) & mask);
        _mm512_store_pd(at, _mm512_add_pd(_mm512_load_pd(at), on_i));
        at = s + 8 * ((g.j[m] + oj) & mask);
        _mm512_store_pd(at, _mm512_add_pd(_mm512_load_pd(at), on_j));
      };
      if (g.count == 8) {
        add(0, to_i.v0, to_j.v0);
        add(1, to_i.v1, to_j.v1);
        add(2, to_i.v2, to_j.v2);
        add(3, to_i.v3, to_j.v3);
        add(4, to_i.v4, to_j.v4);
        add(5, to_i.v5, to_j.v5);
        add(6, to_i.v6, to_j.v6);
        add(7, to_i.v7, to_j.v7);
      } else {
        const V on_i[8] = {to_i.v0, to_i.v1, to_i.v2, to_i.v3, to_i.v4, to_i.v5, to_i.v6, to_i.v7};
        const V on_j[8] = {to_j.v0, to_j.v1, to_j.v2, to_j.v3, to_j.v4, to_j.v5, to_j.v6, to_j.v7};
        for (std::size_t m = 0; m < g.count; ++m) add(m, on_i[m], on_j[m]);
      }
    }
  }
  return _mm512_reduce_max_pd(max_overlap);
}

void pack_avx512(const GrainColumns& c, Position* pos, Motion* mot, std::int64_t i0, std::int64_t i1) {
  const double *__restrict x = c.x, *__restrict y = c.y, *__restrict z = c.z, *__restrict r = c.r;
  const double *__restrict vx = c.vx, *__restrict vy = c.vy, *__restrict vz = c.vz;
  const double *__restrict wx = c.wx, *__restrict wy = c.wy, *__restrict wz = c.wz;
  double* __restrict p = &pos[0].x;
  double* __restrict u = &mot[0].vx;
  const V zero = _mm512_setzero_pd();
  std::int64_t i = i0;
  for (; i + 8 <= i1; i += 8) {
    const Four at = records_of(_mm512_loadu_pd(x + i), _mm512_loadu_pd(y + i), _mm512_loadu_pd(z + i),
                               _mm512_loadu_pd(r + i));
    _mm512_storeu_pd(p + 4 * i, at.a);
    _mm512_storeu_pd(p + 4 * i + 8, at.b);
    _mm512_storeu_pd(p + 4 * i + 16, at.c);
    _mm512_storeu_pd(p + 4 * i + 24, at.d);
    const Eight m = transpose(_mm512_loadu_pd(vx + i), _mm512_loadu_pd(vy + i), _mm512_loadu_pd(vz + i),
                              _mm512_loadu_pd(wx + i), _mm512_loadu_pd(wy + i), _mm512_loadu_pd(wz + i),
                              _mm512_loadu_pd(c.s + i), zero);
    _mm512_store_pd(u + 8 * i, m.v0);
    _mm512_store_pd(u + 8 * i + 8, m.v1);
    _mm512_store_pd(u + 8 * i + 16, m.v2);
    _mm512_store_pd(u + 8 * i + 24, m.v3);
    _mm512_store_pd(u + 8 * i + 32, m.v4);
    _mm512_store_pd(u + 8 * i + 40, m.v5);
    _mm512_store_pd(u + 8 * i + 48, m.v6);
    _mm512_store_pd(u + 8 * i + 56, m.v7);
  }
  pack_portable(c, pos, mot, i, i1);
}

constexpr std::int32_t identity8[8] = {0, 1, 2, 3, 4, 5, 6, 7};

void unpack_avx512(const Position* pos, const Motion* mot, const FieldColumns& c, std::int64_t count) {
  const double* p = &pos[0].x;
  const double* u = &mot[0].vx;
  std::int64_t k = 0;
  for (; k + 8 <= count; k += 8) {
    const Four at = load_fields(p + 4 * k, 4, identity8);
    _mm512_storeu_pd(c.x + k, at.a);
    _mm512_storeu_pd(c.y + k, at.b);
    _mm512_storeu_pd(c.z + k, at.c);
    _mm512_storeu_pd(c.r + k, at.d);
    const double* m = u + 8 * k;
    const Eight f = transpose(_mm512_load_pd(m), _mm512_load_pd(m + 8), _mm512_load_pd(m + 16), _mm512_load_pd(m + 24),
                              _mm512_load_pd(m + 32), _mm512_load_pd(m + 40), _mm512_load_pd(m + 48),
                              _mm512_load_pd(m + 56));
    _mm512_storeu_pd(c.vx + k, f.v0);
    _mm512_storeu_pd(c.vy + k, f.v1);
    _mm512_storeu_pd(c.vz + k, f.v2);
    _mm512_storeu_pd(c.wx + k, f.v3);
    _mm512_storeu_pd(c.wy + k, f.v4);
    _mm512_storeu_pd(c.wz + k, f.v5);
    _mm512_storeu_pd(c.s + k, f.v6);
  }
  unpack_portable(pos + k, mot + k, c.from(k), count - k);
}

void drain_avx512(const SumColumns& f, Slot* slots, std::int64_t count, bool clear) {
  double *__restrict fx = f.fx, *__restrict fy = f.fy, *__restrict fz = f.fz;
  double *__restrict tx = f.tx, *__restrict ty = f.ty, *__restrict tz = f.tz;
  double* __restrict s = &slots[0].fx;
  const V zero = _mm512_setzero_pd();
  std::int64_t g = 0;
  for (; g + 8 <= count; g += 8) {
    double* at = s + 8 * g;
    const Eight sums = transpose(_mm512_load_pd(at), _mm512_load_pd(at + 8), _mm512_load_pd(at + 16),
                                 _mm512_load_pd(at + 24), _mm512_load_pd(at + 32), _mm512_load_pd(at + 40),
                                 _mm512_load_pd(at + 48), _mm512_load_pd(at + 56));
    _mm512_storeu_pd(fx + g, _mm512_add_pd(_mm512_loadu_pd(fx + g), sums.v0));
    _mm512_storeu_pd(fy + g, _mm512_add_pd(_mm512_loadu_pd(fy + g), sums.v1));
    _mm512_storeu_pd(fz + g, _mm512_add_pd(_mm512_loadu_pd(fz + g), sums.v2));
    _mm512_storeu_pd(tx + g, _mm512_add_pd(_mm512_loadu_pd(tx + g), sums.v3));
    _mm512_storeu_pd(ty + g, _mm512_add_pd(_mm512_loadu_pd(ty + g), sums.v4));
    _mm512_storeu_pd(tz + g, _mm512_add_pd(_mm512_loadu_pd(tz + g), sums.v5));
    if (clear)
      for (int q = 0; q < 8; ++q) _mm512_store_pd(at + 8 * q, zero);
  }
  drain_portable(f.from(g), slots + g, count - g, clear);
}

}  // namespace
#endif

// The entry points: the implementation `isa` names (AVX-512 only where the build targets it).
template <Isa isa>
void pack(const GrainColumns& c, Position* pos, Motion* mot, std::int64_t i0, std::int64_t i1) {
#ifdef __AVX512F__
  if constexpr (isa == Isa::avx512) return pack_avx512(c, pos, mot, i0, i1);
#endif
#ifdef __AVX2__
  if constexpr (isa == Isa::avx2) return pack_avx2(c, pos, mot, i0, i1);
#endif
  pack_portable(c, pos, mot, i0, i1);
}

template <Isa isa>
void unpack(const Position* pos, const Motion* mot, const FieldColumns& c, std::int64_t count) {
#ifdef __AVX512F__
  if constexpr (isa == Isa::avx512) return unpack_avx512(pos, mot, c, count);
#endif
#ifdef __AVX2__
  if constexpr (isa == Isa::avx2) return unpack_avx2(pos, mot, c, count);
#endif
  unpack_portable(pos, mot, c, count);
}

template <Isa isa, bool Periodic>
std::size_t close_pairs(const std::int32_t* pi, const std::int32_t* pj, std::size_t count, double gap,
                        const Position* pos, double length, std::int32_t* out_i, std::int32_t* out_j) {
#ifdef __AVX512F__
  if constexpr (isa == Isa::avx512) return close_pairs_avx512<Periodic>(pi, pj, count, gap, pos, length, out_i, out_j);
#endif
#ifdef __AVX2__
  if constexpr (isa == Isa::avx2) return close_pairs_avx2<Periodic>(pi, pj, count, gap, pos, length, out_i, out_j);
#endif
  return close_pairs_portable<Periodic>(pi, pj, count, gap, pos, length, out_i, out_j);
}

template <Isa isa, bool Periodic>
double pair_forces(const PairLaw& law, const Position* pos, const Motion* mot, const std::int32_t* ti,
                   const std::int32_t* tj, std::size_t n, Slot* slots, std::ptrdiff_t oi, std::ptrdiff_t oj,
                   std::ptrdiff_t mask) {
#ifdef __AVX512F__
  if constexpr (isa == Isa::avx512) return pair_forces_avx512<Periodic>(law, pos, mot, ti, tj, n, slots, oi, oj, mask);
#endif
#ifdef __AVX2__
  if constexpr (isa == Isa::avx2) return pair_forces_avx2<Periodic>(law, pos, mot, ti, tj, n, slots, oi, oj, mask);
#endif
  return pair_forces_portable<Periodic>(law, pos, mot, ti, tj, n, slots, oi, oj, mask);
}

template <Isa isa, bool Periodic>
std::size_t append_within(std::int32_t i, double x, double y, double z, double reach, const Candidates& c,
                          std::size_t k0, std::size_t k1, double length, std::int32_t* out_i, std::int32_t* out_j,
                          std::size_t n) {
#ifdef __AVX512F__
  if constexpr (isa == Isa::avx512)
    return append_within_avx512<Periodic>(i, x, y, z, reach, c, k0, k1, length, out_i, out_j, n);
#endif
#ifdef __AVX2__
  if constexpr (isa == Isa::avx2)
    return append_within_avx2<Periodic>(i, x, y, z, reach, c, k0, k1, length, out_i, out_j, n);
#endif
  return append_within_portable<Periodic>(i, x, y, z, reach, c, k0, k1, length, out_i, out_j, n);
}

template <Isa isa>
void drain(const SumColumns& f, Slot* slots, std::int64_t count, bool clear) {
#ifdef __AVX512F__
  if constexpr (isa == Isa::avx512) return drain_avx512(f, slots, count, clear);
#endif
#ifdef __AVX2__
  if constexpr (isa == Isa::avx2) return drain_avx2(f, slots, count, clear);
#endif
  drain_portable(f, slots, count, clear);
}

template void pack<Isa::portable>(const GrainColumns&, Position*, Motion*, std::int64_t, std::int64_t);
template void unpack<Isa::portable>(const Position*, const Motion*, const FieldColumns&, std::int64_t);
template std::size_t close_pairs<Isa::portable, false>(const std::int32_t*, const std::int32_t*, std::size_t, double,
                                                       const Position*, double, std::int32_t*, std::int32_t*);
template std::size_t close_pairs<Isa::portable, true>(const std::int32_t*, const std::int32_t*, std::size_t, double,
                                                      const Position*, double, std::int32_t*, std::int32_t*);
template double pair_forces<Isa::portable, false>(const PairLaw&, const Position*, const Motion*, const std::int32_t*,
                                                  const std::int32_t*, std::size_t, Slot*, std::ptrdiff_t,
                                                  std::ptrdiff_t, std::ptrdiff_t);
template double pair_forces<Isa::portable, true>(const PairLaw&, const Position*, const Motion*, const std::int32_t*,
                                                 const std::int32_t*, std::size_t, Slot*, std::ptrdiff_t,
                                                 std::ptrdiff_t, std::ptrdiff_t);
template std::size_t append_within<Isa::portable, false>(std::int32_t, double, double, double, double,
                                                         const Candidates&, std::size_t, std::size_t, double,
                                                         std::int32_t*, std::int32_t*, std::size_t);
template std::size_t append_within<Isa::portable, true>(std::int32_t, double, double, double, double,
                                                        const Candidates&, std::size_t, std::size_t, double,
                                                        std::int32_t*, std::int32_t*, std::size_t);
template void drain<Isa::portable>(const SumColumns&, Slot*, std::int64_t, bool);
#ifdef __AVX512F__
template void pack<Isa::avx512>(const GrainColumns&, Position*, Motion*, std::int64_t, std::int64_t);
template void unpack<Isa::avx512>(const Position*, const Motion*, const FieldColumns&, std::int64_t);
template std::size_t close_pairs<Isa::avx512, false>(const std::int32_t*, const std::int32_t*, std::size_t, double,
                                                     const Position*, double, std::int32_t*, std::int32_t*);
template std::size_t close_pairs<Isa::avx512, true>(const std::int32_t*, const std::int32_t*, std::size_t, double,
                                                    const Position*, double, std::int32_t*, std::int32_t*);
template double pair_forces<Isa::avx512, false>(const PairLaw&, const Position*, const Motion*, const std::int32_t*,
                                                const std::int32_t*, std::size_t, Slot*, std::ptrdiff_t,
                                                std::ptrdiff_t, std::ptrdiff_t);
template double pair_forces<Isa::avx512, true>(const PairLaw&, const Position*, const Motion*, const std::int32_t*,
                                               const std::int32_t*, std::size_t, Slot*, std::ptrdiff_t,
                                               std::ptrdiff_t, std::ptrdiff_t);
template std::size_t append_within<Isa::avx512, false>(std::int32_t, double, double, double, double,
                                                       const Candidates&, std::size_t, std::size_t, double,
                                                       std::int32_t*, std::int32_t*, std::size_t);
template std::size_t append_within<Isa::avx512, true>(std::int32_t, double, double, double, double,
                                                      const Candidates&, std::size_t, std::size_t, double,
                                                      std::int32_t*, std::int32_t*, std::size_t);
template void drain<Isa::avx512>(const SumColumns&, Slot*, std::int64_t, bool);
#endif
#ifdef __AVX2__
template void pack<Isa::avx2>(const GrainColumns&, Position*, Motion*, std::int64_t, std::int64_t);
template void unpack<Isa::avx2>(const Position*, const Motion*, const FieldColumns&, std::int64_t);
template std::size_t close_pairs<Isa::avx2, false>(const std::int32_t*, const std::int32_t*, std::size_t, double,
                                                     const Position*, double, std::int32_t*, std::int32_t*);
template std::size_t close_pairs<Isa::avx2, true>(const std::int32_t*, const std::int32_t*, std::size_t, double,
                                                    const Position*, double, std::int32_t*, std::int32_t*);
template double pair_forces<Isa::avx2, false>(const PairLaw&, const Position*, const Motion*, const std::int32_t*,
                                                const std::int32_t*, std::size_t, Slot*, std::ptrdiff_t,
                                                std::ptrdiff_t, std::ptrdiff_t);
template double pair_forces<Isa::avx2, true>(const PairLaw&, const Position*, const Motion*, const std::int32_t*,
                                               const std::int32_t*, std::size_t, Slot*, std::ptrdiff_t,
                                               std::ptrdiff_t, std::ptrdiff_t);
template std::size_t append_within<Isa::avx2, false>(std::int32_t, double, double, double, double,
                                                       const Candidates&, std::size_t, std::size_t, double,
                                                       std::int32_t*, std::int32_t*, std::size_t);
template std::size_t append_within<Isa::avx2, true>(std::int32_t, double, double, double, double,
                                                      const Candidates&, std::size_t, std::size_t, double,
                                                      std::int32_t*, std::int32_t*, std::size_t);
template void drain<Isa::avx2>(const SumColumns&, Slot*, std::int64_t, bool);
#endif


// The spring of pair (i, j) is its grain of the smaller id's (ContactHistory), as that grain's
// contact point's displacement from the other's: i's is that or its opposite.
ContactForce spring_pair_force(const PairLaw& law, const SpringStep& spring, const PairGeometry& g, const Motion& u,
                               const Motion& v, std::int32_t i, std::int32_t j) {
  ContactHistory& h = *spring.history;
  const bool i_owns = spring.id[i] < spring.id[j];
  const std::int32_t owner = i_owns ? i : j;
  const std::int64_t partner = spring.id[i_owns ? j : i];
  ContactHistory::Entry* entry = nullptr;
  Spring stored;
  if (spring.commit) {
    entry = h.claim(owner, partner, spring.step);
    if (entry) stored = entry->xi;
  } else if (const Spring* live = h.find(owner, partner, spring.step)) {
    stored = *live;
  }
  const double sign = i_owns ? 1.0 : -1.0;
  Spring xi{sign * stored.x, sign * stored.y, sign * stored.z};
  const ContactForce f = spring_contact_force(pair_coefficients(law, u, v), g.delta, g.nx, g.ny, g.nz, g.rvx, g.rvy,
                                              g.rvz, spring.dt, xi);
  if (entry) {
    entry->xi = {sign * xi.x, sign * xi.y, sign * xi.z};
    entry->step = spring.step;
  }
  return f;
}

template <bool Periodic>
double pair_forces_spring(const PairLaw& law, const SpringStep& spring, const Position* pos, const Motion* mot,
                          const std::int32_t* ti, const std::int32_t* tj, std::size_t n, Slot* slots, std::ptrdiff_t oi,
                          std::ptrdiff_t oj, std::ptrdiff_t mask) {
  double max_overlap = 0;
  for (std::size_t m = 0; m < n; ++m) {
    const std::int32_t i = ti[m], j = tj[m];
    const Position a = pos[i], b = pos[j];
    const Motion u = mot[i], v = mot[j];
    const PairGeometry g = pair_geometry<Periodic>(a, b, u, v, law.length);
    const ContactForce f = spring_pair_force(law, spring, g, u, v, i, j);
    scatter(slots[(i + oi) & mask], slots[(j + oj) & mask], a.r, b.r, f.fx, f.fy, f.fz, f.tx, f.ty, f.tz);
    max_overlap = std::max(max_overlap, g.delta / std::min(a.r, b.r));
  }
  return max_overlap;
}

template double pair_forces_spring<false>(const PairLaw&, const SpringStep&, const Position*, const Motion*,
                                          const std::int32_t*, const std::int32_t*, std::size_t, Slot*, std::ptrdiff_t,
                                          std::ptrdiff_t, std::ptrdiff_t);
template double pair_forces_spring<true>(const PairLaw&, const SpringStep&, const Position*, const Motion*,
                                         const std::int32_t*, const std::int32_t*, std::size_t, Slot*, std::ptrdiff_t,
                                         std::ptrdiff_t, std::ptrdiff_t);

}  // namespace drumseg::dem::kernel
