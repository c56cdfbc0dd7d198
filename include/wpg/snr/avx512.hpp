/// @file
/// @brief The building blocks of the AVX-512 kernel of snr::monte_carlo_sweep() (snr::Kernel):
/// float32 Box-Muller normals from eight xoshiro256++ lanes, and sums of products of rows of
/// samples eight at a time. Compiled for AVX-512F by function attributes, so the rest of a
/// program keeps its own target; used only on a CPU that has it (snr::avx512_available()).
/// GCC on x86-64 only (WPG_SNR_AVX512 is 0 elsewhere, and the portable kernel runs).
#pragma once

#include <array>
#include <cstdint>

#include <wpg/core/random.hpp>
#include <wpg/core/types.hpp>
#include <wpg/sampling/gaussian_sampler.hpp>
#include <wpg/sampling/shell_sampler.hpp>

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define WPG_SNR_AVX512 1
#else
#define WPG_SNR_AVX512 0
#endif

namespace wpg::detail {

/// Whether the AVX-512 kernel draws from sampler S: the shell and the Gaussian.
template <class S>
inline constexpr bool kAvx512Sampler = false;
template <int N>
inline constexpr bool kAvx512Sampler<ShellSampler<N>> = true;
template <int N>
inline constexpr bool kAvx512Sampler<GaussianSampler<N>> = true;

#if WPG_SNR_AVX512

// GCC vector extensions, 64 bytes each: one AVX-512 register. Only ever locals of functions
// compiled for AVX-512F (WPG_AVX512_INLINE), so no function's ABI depends on the target.
typedef std::uint64_t U64x8 __attribute__((vector_size(64)));
typedef std::uint32_t U32x16 __attribute__((vector_size(64)));
typedef std::int32_t I32x16 __attribute__((vector_size(64)));
typedef float F32x16 __attribute__((vector_size(64)));
typedef float F32x8 __attribute__((vector_size(32)));
typedef double F64x8 __attribute__((vector_size(64)));

#define WPG_AVX512_INLINE [[gnu::target("avx512f"), gnu::always_inline]] inline

/// Eight doubles from (unaligned) memory, and back.
WPG_AVX512_INLINE F64x8 load8(const double* p) {
  F64x8 v;
  __builtin_memcpy(&v, p, sizeof(v));
  return v;
}
WPG_AVX512_INLINE void store8(double* p, F64x8 v) {
  __builtin_memcpy(p, &v, sizeof(v));
}

/// Sixteen floats, widened to doubles (exactly), to (unaligned) memory.
WPG_AVX512_INLINE void store16_widened(double* p, F32x16 v) {
  F32x8 half[2];
  __builtin_memcpy(half, &v, sizeof(v));
  store8(p, __builtin_convertvector(half[0], F64x8));
  store8(p + 8, __builtin_convertvector(half[1], F64x8));
}

WPG_AVX512_INLINE F64x8 broadcast8(double x) {
  return F64x8{} + x;
}

WPG_AVX512_INLINE F64x8 sqrt8(F64x8 x) {
  return __builtin_ia32_sqrtpd512_mask(x, x, static_cast<unsigned char>(0xff), 4);
}

/// Bit l set where x[l] == 0.
WPG_AVX512_INLINE unsigned any_zero8(F64x8 x) {
  return __builtin_ia32_cmppd512_mask(x, F64x8{}, 0, static_cast<unsigned char>(0xff), 4);
}

WPG_AVX512_INLINE F32x16 sqrt16(F32x16 x) {
  return __builtin_ia32_sqrtps512_mask(x, x, static_cast<unsigned short>(0xffff), 4);
}

/// The natural logarithm of x in [2^-33, 1] (Cephes' logf: the exponent split off, a degree-9
/// polynomial on [sqrt(1/2) - 1, sqrt(2) - 1]; about 1 ulp).
WPG_AVX512_INLINE F32x16 log16(F32x16 x) {
  const I32x16 bits = __builtin_bit_cast(I32x16, x);
  I32x16 exponent = (bits >> 23) - 126;
  F32x16 m = __builtin_bit_cast(F32x16, (bits & 0x007fffff) | 0x3f000000);  // [0.5, 1)
  const I32x16 low = m < 0.70710677f;  // -1 where m < sqrt(1/2)
  exponent += low;
  m = m + __builtin_bit_cast(F32x16, __builtin_bit_cast(I32x16, m) & low) - 1.0f;
  const F32x16 e = __builtin_convertvector(exponent, F32x16);
  const F32x16 z = m * m;
  F32x16 y = F32x16{} + 7.0376836292e-2f;
  y = y * m - 1.1514610310e-1f;
  y = y * m + 1.1676998740e-1f;
  y = y * m - 1.2420140846e-1f;
  y = y * m + 1.4249322787e-1f;
  y = y * m - 1.6668057665e-1f;
  y = y * m + 2.0000714765e-1f;
  y = y * m - 2.4999993993e-1f;
  y = y * m + 3.3333331174e-1f;
  y = y * m * z;
  y += e * -2.12194440e-4f;
  y -= 0.5f * z;
  return m + y + e * 0.693359375f;
}

/// cos(2 pi t) and sin(2 pi t) for t in [0, 1): t = (n + f) / 4 with n an integer and f in
/// [-1/2, 1/2], so the angle is n pi/2 + a with |a| <= pi/4, where Cephes' sinf and cosf
/// polynomials are good to about 1 ulp.
WPG_AVX512_INLINE void cos_sin16(F32x16 t, F32x16& cosine, F32x16& sine) {
  const F32x16 quarter = t * 4.0f;
  const I32x16 n = __builtin_convertvector(quarter + 0.5f, I32x16);  // rounds to nearest
  const F32x16 a = (quarter - __builtin_convertvector(n, F32x16)) * 1.5707963267948966f;
  const F32x16 z = a * a;
  const F32x16 sin_a =
      a + a * z * ((-1.9515295891e-4f * z + 8.3321608736e-3f) * z - 1.6666654611e-1f);
  const F32x16 cos_a =
      1.0f - 0.5f * z +
      z * z * ((2.443315711809948e-5f * z - 1.388731625493765e-3f) * z + 4.166664568298827e-2f);
  const I32x16 swap = -(n & 1);  // -1 for odd n: sin and cos change places
  const U32x16 sin_bits =
      __builtin_bit_cast(U32x16, (__builtin_bit_cast(I32x16, cos_a) & swap) |
                                     (__builtin_bit_cast(I32x16, sin_a) & ~swap));
  const U32x16 cos_bits =
      __builtin_bit_cast(U32x16, (__builtin_bit_cast(I32x16, sin_a) & swap) |
                                     (__builtin_bit_cast(I32x16, cos_a) & ~swap));
  sine = __builtin_bit_cast(F32x16, sin_bits ^ (__builtin_bit_cast(U32x16, n & 2) << 30));
  cosine = __builtin_bit_cast(F32x16, cos_bits ^ (__builtin_bit_cast(U32x16, (n + 1) & 2) << 30));
}

/// Standard normal variates in float32 by the Box-Muller transform, 16 pairs from two steps of
/// eight xoshiro256++ lanes (each 64-bit word gives two 32-bit words): the radius
/// sqrt(-2 ln u) from u = min(k 2^-32 + 2^-33, 1 - 2^-24), the angle 2 pi j 2^-24, with k a
/// 32-bit and j a 24-bit random integer. No rejection, so no branch; the lanes are seeded from
/// 32 words of the caller's generator. What float32 costs in accuracy (docs/snr.md, "Kernels"):
/// |z| <= sqrt(66 ln 2) = 6.76 (the normal's mass beyond it is 1.4e-11), the radii near 0 are
/// spaced by about 3e-4, and the logarithm and the sine about 1 ulp (6e-8).
class NormalLanes {
 public:
  explicit NormalLanes(Rng& rng) {
    for (auto& word : m_state)
      word = rng();
  }

  /// Fills `groups` groups of 16 variates in each of `rows` rows: row r of group g at
  /// out[r * stride + 16 g + 0..15], drawn group by group, row by row within a group (the
  /// cosine half of a pair, then its sine half, which may fall into the next call). The
  /// variates are float32, stored as doubles.
  [[gnu::target("avx512f")]] void fill(double* out, Index stride, Index rows, Index groups) {
    U64x8 a, b, c, d;
    __builtin_memcpy(&a, m_state.data(), sizeof(a));
    __builtin_memcpy(&b, m_state.data() + 8, sizeof(b));
    __builtin_memcpy(&c, m_state.data() + 16, sizeof(c));
    __builtin_memcpy(&d, m_state.data() + 24, sizeof(d));
    F32x16 pending;
    __builtin_memcpy(&pending, m_pending.data(), sizeof(pending));
    bool have_pending = m_have_pending;
    for (Index g = 0; g < groups; ++g) {
      for (Index r = 0; r < rows; ++r) {
        double* dst = out + r * stride + 16 * g;
        if (have_pending) {
          store16_widened(dst, pending);
          have_pending = false;
          continue;
        }
        U32x16 words[2];
        for (auto& word : words) {  // xoshiro256++, as Rng
          const U64x8 sum = a + d;
          word = __builtin_bit_cast(U32x16, ((sum << 23) | (sum >> 41)) + a);
          const U64x8 shifted = b << 17;
          c ^= a;
          d ^= b;
          b ^= c;
          a ^= d;
          c ^= shifted;
          d = (d << 45) | (d >> 19);
        }
        F32x16 u = __builtin_convertvector(words[0], F32x16) * 0x1.0p-32f + 0x1.0p-33f;
        const F32x16 below_one = F32x16{} + 0x1.fffffep-1f;
        u = u < below_one ? u : below_one;
        const F32x16 radius = sqrt16(-2.0f * log16(u));
        const F32x16 turn = __builtin_convertvector(words[1] >> 8, F32x16) * 0x1.0p-24f;
        F32x16 cosine, sine;
        cos_sin16(turn, cosine, sine);
        store16_widened(dst, radius * cosine);
        pending = radius * sine;
        have_pending = true;
      }
    }
    __builtin_memcpy(m_state.data(), &a, sizeof(a));
    __builtin_memcpy(m_state.data() + 8, &b, sizeof(b));
    __builtin_memcpy(m_state.data() + 16, &c, sizeof(c));
    __builtin_memcpy(m_state.data() + 24, &d, sizeof(d));
    __builtin_memcpy(m_pending.data(), &pending, sizeof(pending));
    m_have_pending = have_pending;
  }

 private:
  alignas(64) std::array<std::uint64_t, 32> m_state{};  // a, b, c, d: eight lanes each
  alignas(64) std::array<float, 16> m_pending{};        // the sine half not yet handed out
  bool m_have_pending = false;
};

/// acc[8 r + l] += sum over g of left[8 g + l] * right[r * stride + 8 g + l] for the C rows r
/// of `right` and the lanes l, over `groups` groups of eight samples (or of right[...] alone
/// when `left` is null): each lane's sum in sample order, all C of them in registers. The
/// multiply-adds are what bounds this kernel, one a cycle for AVX-512 on the CPUs it was
/// measured on, so the sums of single rows go to the adders instead.
template <int C>
[[gnu::target("avx512f")]] void accumulate_rows(const double* left, const double* right,
                                                Index stride, Index groups, double* acc) {
  F64x8 sum[C];
#pragma GCC unroll 8
  for (int r = 0; r < C; ++r)
    sum[r] = load8(acc + 8 * r);
  if (left == nullptr) {
    for (Index g = 0; g < groups; ++g) {
#pragma GCC unroll 8
      for (int r = 0; r < C; ++r)
        sum[r] += load8(right + r * stride + 8 * g);
    }
  } else {
    for (Index g = 0; g < groups; ++g) {
      const F64x8 l = load8(left + 8 * g);
#pragma GCC unroll 8
      for (int r = 0; r < C; ++r)
        sum[r] += l * load8(right + r * stride + 8 * g);
    }
  }
#pragma GCC unroll 8
  for (int r = 0; r < C; ++r)
    store8(acc + 8 * r, sum[r]);
}

/// accumulate_rows() for any number of rows, eight at a time.
[[gnu::target("avx512f")]] inline void accumulate_products(const double* left, const double* right,
                                                           Index stride, Index rows, Index groups,
                                                           double* acc) {
  Index r = 0;
  for (; r + 8 <= rows; r += 8)
    accumulate_rows<8>(left, right + r * stride, stride, groups, acc + 8 * r);
  if (r + 4 <= rows) {
    accumulate_rows<4>(left, right + r * stride, stride, groups, acc + 8 * r);
    r += 4;
  }
  if (r + 2 <= rows) {
    accumulate_rows<2>(left, right + r * stride, stride, groups, acc + 8 * r);
    r += 2;
  }
  if (r < rows)
    accumulate_rows<1>(left, right + r * stride, stride, groups, acc + 8 * r);
}

#undef WPG_AVX512_INLINE

#endif  // WPG_SNR_AVX512

/// Whether this build has the AVX-512 kernel and this CPU (and its OS, which must save the
/// AVX-512 registers; libgcc's check includes that) can run it.
inline bool avx512_available() {
#if WPG_SNR_AVX512
  static const bool available = [] {
    __builtin_cpu_init();  // in case this runs before libgcc's own constructor
    return __builtin_cpu_supports("avx512f") != 0;
  }();
  return available;
#else
  return false;
#endif
}

}  // namespace wpg::detail
