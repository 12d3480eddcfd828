// The pair loop's kernels (dem/pair_kernel.hpp): the portable force kernel against the contact law
// written out pair by pair, and each AVX2 and AVX-512 kernel against its portable one, to the bit, on a random
// bed of both species with every group length the vector loops can meet.
#include "dem/contact.hpp"
#include "dem/pair_kernel.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <type_traits>
#include <vector>

using namespace drumseg::dem;
using namespace drumseg::dem::kernel;

namespace {

constexpr double r_small = 1e-3, r_large = 2e-3;

struct Bed {
  std::vector<double> x, y, z, r, vx, vy, vz, wx, wy, wz, s;
  std::vector<Position> pos;
  std::vector<Motion> mot;
  std::vector<std::int32_t> pi, pj;  // every pair within 1 mm of touching, i < j
  double length = 0;

  GrainColumns columns() const {
    return {x.data(),  y.data(),  z.data(),  r.data(),  vx.data(), vy.data(),
            vz.data(), wx.data(), wy.data(), wz.data(), s.data()};
  }
};

// 300 grains in a 12 mm box (a periodic axis of 12 mm): about as dense as a settled bed, so that
// many pairs overlap; some pairs across the axis' ends are nearest through the image. A grain's
// species is drawn apart from its radius, so that a kernel that told it by the radius would fail.
Bed random_bed(bool periodic) {
  Bed b;
  b.length = 12e-3;
  std::mt19937_64 rng(periodic ? 7 : 11);
  std::uniform_real_distribution<double> u(0, 1), v(-0.3, 0.3), w(-200, 200);
  const int n = 300;
  for (int g = 0; g < n; ++g) {
    b.x.push_back(12e-3 * u(rng));
    b.y.push_back(12e-3 * u(rng));
    b.z.push_back(12e-3 * u(rng));
    b.r.push_back(u(rng) < 0.3 ? r_large : r_small);
    b.s.push_back(u(rng) < 0.4 ? 1.0 : 0.0);
    b.vx.push_back(v(rng));
    b.vy.push_back(v(rng));
    b.vz.push_back(v(rng));
    b.wx.push_back(w(rng));
    b.wy.push_back(w(rng));
    b.wz.push_back(w(rng));
  }
  for (std::int32_t i = 0; i < n; ++i)
    for (std::int32_t j = i + 1; j < n; ++j) {
      double dz = b.z[j] - b.z[i];
      if (periodic) dz = axial_image(dz, b.length);
      const double dx = b.x[j] - b.x[i], dy = b.y[j] - b.y[i], reach = b.r[i] + b.r[j] + 1e-3;
      if (dx * dx + dy * dy + dz * dz < reach * reach) {
        b.pi.push_back(i);
        b.pj.push_back(j);
      }
    }
  b.pos.resize(n);
  b.mot.resize(n);
  pack<Isa::portable>(b.columns(), b.pos.data(), b.mot.data(), 0, n);
  return b;
}

PairLaw law_of() {
  PairLaw law;
  for (int kind = 0; kind < 3; ++kind) {
    law.k[kind] = 1e3 * (1 + kind);
    law.gamma[kind] = 0.05 * (1 + kind);
    law.mu[kind] = 0.3 + 0.1 * kind;
    // Large enough that both branches of the regularised Coulomb law occur.
    law.gamma_t[kind] = 5.0 * (1 + kind);
  }
  law.length = 12e-3;
  return law;
}

template <bool Periodic>
std::vector<std::int32_t> touching(const Bed& b, std::vector<std::int32_t>& tj) {
  std::vector<std::int32_t> ti(b.pi.size());
  tj.resize(b.pi.size());
  const std::size_t n =
      close_pairs<Isa::portable, Periodic>(b.pi.data(), b.pj.data(), b.pi.size(), 0.0, b.pos.data(), b.length,
                                           ti.data(), tj.data());
  ti.resize(n);
  tj.resize(n);
  return ti;
}

bool same_bits(const void* a, const void* b, std::size_t bytes) { return std::memcmp(a, b, bytes) == 0; }

class Kernels : public ::testing::TestWithParam<bool> {};

TEST_P(Kernels, PortableForcesAreTheContactLawPairByPair) {
  const bool periodic = GetParam();
  const Bed b = random_bed(periodic);
  const PairLaw law = law_of();
  std::vector<std::int32_t> tj;
  const std::vector<std::int32_t> ti = periodic ? touching<true>(b, tj) : touching<false>(b, tj);
  ASSERT_GT(ti.size(), 100u);
  int coulomb = 0, viscous = 0;
  for (std::size_t m = 0; m < ti.size(); ++m) {
    const int i = ti[m], j = tj[m];
    std::vector<Slot> slots(b.x.size());
    const double overlap =
        periodic ? pair_forces<Isa::portable, true>(law, b.pos.data(), b.mot.data(), &ti[m], &tj[m], 1, slots.data(), 0, 0,
                                                    -1)
                 : pair_forces<Isa::portable, false>(law, b.pos.data(), b.mot.data(), &ti[m], &tj[m], 1, slots.data(), 0,
                                                     0, -1);
    // The pair from first principles: the normal from i to j, the contact points' velocities
    // v + w x (R n) for i and v + w x (-R n) for j, the law of contact.hpp.
    double dz = b.z[j] - b.z[i];
    if (periodic) dz = axial_image(dz, b.length);
    const double dx = b.x[j] - b.x[i], dy = b.y[j] - b.y[i];
    const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double n[3] = {dx / dist, dy / dist, dz / dist};
    const auto surface = [&](int g, double arm) {
      const double a[3] = {arm * n[0], arm * n[1], arm * n[2]};
      return std::array<double, 3>{b.vx[g] + b.wy[g] * a[2] - b.wz[g] * a[1], b.vy[g] + b.wz[g] * a[0] - b.wx[g] * a[2],
                                   b.vz[g] + b.wx[g] * a[1] - b.wy[g] * a[0]};
    };
    const auto si = surface(i, b.r[i]), sj = surface(j, -b.r[j]);
    const int kind = static_cast<int>(b.s[i] + b.s[j]);
    const PairCoefficients c{law.k[kind], law.gamma[kind], law.mu[kind], law.gamma_t[kind]};
    const double delta = b.r[i] + b.r[j] - dist;
    const ContactForce f = contact_force(c, delta, n[0], n[1], n[2], si[0] - sj[0], si[1] - sj[1], si[2] - sj[2]);
    // The kernel rounds in another order (1/r then products, R w summed before the cross product):
    // agreement to a few ulps of the force, 1e-12 of it (a wrong sign or arm is off by order 1).
    const double scale = std::hypot(f.fx, f.fy, f.fz);
    const auto near = [&](double got, double want, const char* what) {
      EXPECT_NEAR(got, want, 1e-12 * scale) << what << " of pair " << i << "-" << j;
    };
    near(slots[i].fx, f.fx, "fx");
    near(slots[i].fy, f.fy, "fy");
    near(slots[i].fz, f.fz, "fz");
    near(slots[j].fx, -f.fx, "fx on j");
    near(slots[j].fy, -f.fy, "fy on j");
    near(slots[j].fz, -f.fz, "fz on j");
    near(slots[i].tx, b.r[i] * f.tx, "tx");
    near(slots[i].ty, b.r[i] * f.ty, "ty");
    near(slots[i].tz, b.r[i] * f.tz, "tz");
    near(slots[j].tx, b.r[j] * f.tx, "tx on j");
    near(slots[j].ty, b.r[j] * f.ty, "ty on j");
    near(slots[j].tz, b.r[j] * f.tz, "tz on j");
    EXPECT_NEAR(overlap, delta / std::min(b.r[i], b.r[j]), 1e-12);
    const double vt = std::hypot(f.fx + f.fn * n[0], f.fy + f.fn * n[1], f.fz + f.fn * n[2]);
    (vt < c.mu * std::max(f.fn, 0.0) * (1 - 1e-9) ? viscous : coulomb) += 1;
  }
  // Both branches of the tangential law were met.
  EXPECT_GT(coulomb, 10);
  EXPECT_GT(viscous, 10);
}

// Each kernel of `isa` against the portable one, to the bit.
template <Isa isa>
void expect_kernels_equal_portable(bool periodic) {
  const Bed b = random_bed(periodic);
  const PairLaw law = law_of();
  const std::size_t np = b.pi.size(), n = b.x.size();

  std::vector<Position> pos(n);
  std::vector<Motion> mot(n);
  pack<isa>(b.columns(), pos.data(), mot.data(), 3, static_cast<std::int64_t>(n));  // an odd start
  pack<isa>(b.columns(), pos.data(), mot.data(), 0, 3);
  EXPECT_TRUE(same_bits(pos.data(), b.pos.data(), n * sizeof(Position)));
  EXPECT_TRUE(same_bits(mot.data(), b.mot.data(), n * sizeof(Motion)));
  // And back, from an odd start, every field the records hold (the species with them).
  {
    const std::size_t k0 = 3, count = n - k0;
    std::vector<std::vector<double>> out(11, std::vector<double>(count));
    const FieldColumns c{out[0].data(), out[1].data(), out[2].data(), out[3].data(), out[4].data(), out[5].data(),
                         out[6].data(), out[7].data(), out[8].data(), out[9].data(), out[10].data()};
    unpack<isa>(pos.data() + k0, mot.data() + k0, c, static_cast<std::int64_t>(count));
    const std::vector<double>* in[11] = {&b.x, &b.y, &b.z, &b.r, &b.vx, &b.vy, &b.vz, &b.wx, &b.wy, &b.wz, &b.s};
    for (int f = 0; f < 11; ++f) EXPECT_TRUE(same_bits(out[f].data(), in[f]->data() + k0, count * 8)) << "field " << f;
  }

  // Every length of the last group (of four or eight), and gaps that keep few or most pairs.
  for (const double gap : {0.0, 2e-4, 1e-3})
    for (std::size_t count = np - 17; count <= np; ++count) {
      std::vector<std::int32_t> ai(count), aj(count), bi(count), bj(count);
      const std::size_t na = periodic ? close_pairs<Isa::portable, true>(b.pi.data(), b.pj.data(), count, gap,
                                                                        b.pos.data(), b.length, ai.data(), aj.data())
                                      : close_pairs<Isa::portable, false>(b.pi.data(), b.pj.data(), count, gap,
                                                                         b.pos.data(), b.length, ai.data(), aj.data());
      const std::size_t nb = periodic ? close_pairs<isa, true>(b.pi.data(), b.pj.data(), count, gap,
                                                                      b.pos.data(), b.length, bi.data(), bj.data())
                                      : close_pairs<isa, false>(b.pi.data(), b.pj.data(), count, gap,
                                                                       b.pos.data(), b.length, bi.data(), bj.data());
      ASSERT_EQ(na, nb) << "gap " << gap << ", " << count << " pairs";
      EXPECT_TRUE(same_bits(ai.data(), bi.data(), na * 4) && same_bits(aj.data(), bj.data(), na * 4));
    }

  std::vector<std::int32_t> tj;
  const std::vector<std::int32_t> ti = periodic ? touching<true>(b, tj) : touching<false>(b, tj);
  // More than two of the vector kernels' 64-pair chunks, so that the last one runs short.
  ASSERT_GT(ti.size(), 2 * 64 + 17);
  for (std::size_t count = ti.size() - 17; count <= ti.size(); ++count) {
    // The j in a window of their own, as in a block of wrapping pairs.
    const std::ptrdiff_t oi = 5, oj = static_cast<std::ptrdiff_t>(n) + 9;
    std::vector<Slot> sa(2 * n + 20), sb(2 * n + 20);
    const auto run = [&](auto which, std::vector<Slot>& s, std::ptrdiff_t o_i, std::ptrdiff_t o_j, std::ptrdiff_t mask) {
      return periodic ? pair_forces<decltype(which)::value, true>(law, b.pos.data(), b.mot.data(), ti.data(), tj.data(),
                                                                count, s.data(), o_i, o_j, mask)
                      : pair_forces<decltype(which)::value, false>(law, b.pos.data(), b.mot.data(), ti.data(),
                                                                 tj.data(), count, s.data(), o_i, o_j, mask);
    };
    const double ma = run(std::integral_constant<Isa, Isa::portable>{}, sa, oi, oj, -1);
    const double mb = run(std::integral_constant<Isa, isa>{}, sb, oi, oj, -1);
    EXPECT_TRUE(same_bits(&ma, &mb, sizeof ma)) << count << " pairs: " << ma << " vs " << mb;
    ASSERT_TRUE(same_bits(sa.data(), sb.data(), sa.size() * sizeof(Slot))) << count << " pairs";
    // In a ring (the grains' slots from the middle of it on, wrapping at its end to its start), each
    // grain's sums as in a buffer of its own.
    std::size_t ring = 64;
    while (ring < n) ring *= 2;
    const std::ptrdiff_t at = static_cast<std::ptrdiff_t>(ring - n / 2), mask = static_cast<std::ptrdiff_t>(ring) - 1;
    std::vector<Slot> ra(ring), rb(ring);
    const double mr = run(std::integral_constant<Isa, isa>{}, rb, at, at, mask);
    run(std::integral_constant<Isa, Isa::portable>{}, ra, at, at, mask);
    EXPECT_TRUE(same_bits(&ma, &mr, sizeof ma));
    ASSERT_TRUE(same_bits(ra.data(), rb.data(), ring * sizeof(Slot))) << count << " pairs in a ring";
    {
      std::vector<Slot> linear(n + 20);
      run(std::integral_constant<Isa, Isa::portable>{}, linear, 0, 0, -1);
      for (std::size_t g = 0; g < n; ++g)
        ASSERT_TRUE(same_bits(&linear[g], &rb[(static_cast<std::ptrdiff_t>(g) + at) & mask], sizeof(Slot))) << g;
    }

    // Drained into sums that start from a weight, over a range that starts off the vector width.
    std::vector<double> fa[6], fb[6];
    for (int q = 0; q < 6; ++q) fa[q] = fb[q] = std::vector<double>(n, 0.1 * q - 0.2);
    const SumColumns ca{fa[0].data(), fa[1].data(), fa[2].data(), fa[3].data(), fa[4].data(), fa[5].data()};
    const SumColumns cb{fb[0].data(), fb[1].data(), fb[2].data(), fb[3].data(), fb[4].data(), fb[5].data()};
    const std::int64_t lo = 1, hi = static_cast<std::int64_t>(n);
    // First without clearing (a slot another thread zeroes): the same sums, the slots left as they were.
    std::vector<double> ga[6];
    for (int q = 0; q < 6; ++q) ga[q] = fa[q];
    const SumColumns cg{ga[0].data(), ga[1].data(), ga[2].data(), ga[3].data(), ga[4].data(), ga[5].data()};
    const std::vector<Slot> kept = sb;
    drain<isa>(cg.from(lo), sb.data() + lo + oi, hi - lo, false);
    ASSERT_TRUE(same_bits(kept.data(), sb.data(), sb.size() * sizeof(Slot)));
    drain<Isa::portable>(ca.from(lo), sa.data() + lo + oi, hi - lo, true);
    drain<isa>(cb.from(lo), sb.data() + lo + oi, hi - lo, true);
    for (int q = 0; q < 6; ++q) {
      EXPECT_TRUE(same_bits(fa[q].data(), fb[q].data(), n * sizeof(double))) << q;
      EXPECT_TRUE(same_bits(fa[q].data(), ga[q].data(), n * sizeof(double))) << q << ", not cleared";
    }
    ASSERT_TRUE(same_bits(sa.data(), sb.data(), sa.size() * sizeof(Slot)));
    for (std::int64_t g = lo; g < hi; ++g) EXPECT_EQ(sb[g + oi].fx, 0.0);
  }
}

// The list search of `isa` against the portable one and a plain double loop.
template <Isa isa>
void expect_list_search_equal_portable(bool periodic) {
  const Bed b = random_bed(periodic);
  const std::size_t n = b.x.size();
  std::vector<std::int32_t> index(n);
  for (std::size_t g = 0; g < n; ++g) index[g] = static_cast<std::int32_t>(g);
  std::vector<unsigned char> flags(n);
  const Candidates c{b.x.data(), b.y.data(), b.z.data(), b.r.data(), index.data(), flags.data()};
  // Each grain against every later one (the candidate count runs through every length mod 8),
  // with a 1 mm skin: the pairs of Bed, which were found by a plain double loop.
  std::vector<std::int32_t> ai(n * n), aj(n * n), bi(n * n), bj(n * n);
  std::size_t na = 0, nb = 0;
  for (std::size_t g = 0; g < n; ++g) {
    const auto i = static_cast<std::int32_t>(g);
    const double reach = b.r[g] + 1e-3;
    na = periodic ? append_within<Isa::portable, true>(i, b.x[g], b.y[g], b.z[g], reach, c, g + 1, n, b.length,
                                                        ai.data(), aj.data(), na)
                  : append_within<Isa::portable, false>(i, b.x[g], b.y[g], b.z[g], reach, c, g + 1, n, b.length,
                                                         ai.data(), aj.data(), na);
    nb = periodic ? append_within<isa, true>(i, b.x[g], b.y[g], b.z[g], reach, c, g + 1, n, b.length,
                                                      bi.data(), bj.data(), nb)
                  : append_within<isa, false>(i, b.x[g], b.y[g], b.z[g], reach, c, g + 1, n, b.length,
                                                       bi.data(), bj.data(), nb);
    ASSERT_EQ(na, nb) << "grain " << g;
  }
  ASSERT_EQ(na, b.pi.size());
  EXPECT_TRUE(same_bits(ai.data(), bi.data(), na * 4) && same_bits(aj.data(), bj.data(), na * 4));
  EXPECT_TRUE(same_bits(ai.data(), b.pi.data(), na * 4) && same_bits(aj.data(), b.pj.data(), na * 4));
}

TEST_P(Kernels, Avx2EqualsPortableToTheBit) {
#ifdef __AVX2__
  expect_kernels_equal_portable<Isa::avx2>(GetParam());
#else
  GTEST_SKIP() << "this build does not target AVX2";
#endif
}

TEST_P(Kernels, Avx512EqualsPortableToTheBit) {
#ifdef __AVX512F__
  expect_kernels_equal_portable<Isa::avx512>(GetParam());
#else
  GTEST_SKIP() << "this build does not target AVX-512";
#endif
}

TEST_P(Kernels, ListSearchAvx2EqualsPortable) {
#ifdef __AVX2__
  expect_list_search_equal_portable<Isa::avx2>(GetParam());
#else
  GTEST_SKIP() << "this build does not target AVX2";
#endif
}

TEST_P(Kernels, ListSearchAvx512EqualsPortable) {
#ifdef __AVX512F__
  expect_list_search_equal_portable<Isa::avx512>(GetParam());
#else
  GTEST_SKIP() << "this build does not target AVX-512";
#endif
}

INSTANTIATE_TEST_SUITE_P(Axes, Kernels, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "periodic" : "caps"; });

}  // namespace
