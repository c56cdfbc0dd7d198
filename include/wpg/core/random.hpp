/// @file
/// @brief The default random engine and the exact, stateless transforms wpg draws through.
///
/// Every draw takes the caller's generator; wpg has no global RNG. The transforms below keep no
/// hidden state (unlike std::normal_distribution, which caches a value), so the generator's state
/// alone determines every future draw. That is what makes a resumed run bit-identical.
#pragma once

#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <istream>
#include <limits>
#include <numbers>
#include <ostream>
#include <random>
#include <string>
#include <system_error>

#include <Eigen/Core>

namespace wpg {

/// xoshiro256++ 1.0 (Blackman & Vigna, 2019): 256 bits of state, period 2^256 - 1, fast, and its
/// state prints as four integers. `jump()` advances by 2^128 draws to give independent streams.
class Xoshiro256PlusPlus {
 public:
  using result_type = std::uint64_t;

  /// Seeds the state with SplitMix64, as the authors recommend.
  explicit Xoshiro256PlusPlus(std::uint64_t seed = 0x5eed) noexcept { this->seed(seed); }

  void seed(std::uint64_t seed) noexcept {
    std::uint64_t x = seed;
    for (auto& s : m_s) {
      x += 0x9e3779b97f4a7c15ULL;
      std::uint64_t z = x;
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      s = z ^ (z >> 31);
    }
  }

  static constexpr result_type min() noexcept { return 0; }
  static constexpr result_type max() noexcept { return std::numeric_limits<result_type>::max(); }

  result_type operator()() noexcept {
    const std::uint64_t result = rotl(m_s[0] + m_s[3], 23) + m_s[0];
    const std::uint64_t t = m_s[1] << 17;
    m_s[2] ^= m_s[0];
    m_s[3] ^= m_s[1];
    m_s[1] ^= m_s[2];
    m_s[0] ^= m_s[3];
    m_s[2] ^= t;
    m_s[3] = rotl(m_s[3], 45);
    return result;
  }

  /// Equivalent to 2^128 calls; use it to split one seed into non-overlapping streams.
  void jump() noexcept {
    constexpr std::array<std::uint64_t, 4> kJump = {0x180ec6d33cfd0abaULL, 0xd5a61266f0c9392cULL,
                                                    0xa9582618e03fc9aaULL, 0x39abdc4529b1661cULL};
    std::array<std::uint64_t, 4> acc{};
    for (std::uint64_t word : kJump) {
      for (int b = 0; b < 64; ++b) {
        if (word & (std::uint64_t{1} << b)) {
          for (int i = 0; i < 4; ++i)
            acc[static_cast<std::size_t>(i)] ^= m_s[static_cast<std::size_t>(i)];
        }
        (*this)();
      }
    }
    m_s = acc;
  }

  friend bool operator==(const Xoshiro256PlusPlus&, const Xoshiro256PlusPlus&) = default;

  /// Writes the state as four decimal integers separated by spaces.
  friend std::ostream& operator<<(std::ostream& os, const Xoshiro256PlusPlus& g) {
    return os << g.m_s[0] << ' ' << g.m_s[1] << ' ' << g.m_s[2] << ' ' << g.m_s[3];
  }
  /// Reads the state written by operator<<; sets failbit, leaving the engine unchanged, on
  /// malformed input (anything but four decimal integers in [0, 2^64), so no "-1" wrapping
  /// round) or the all-zero state.
  friend std::istream& operator>>(std::istream& is, Xoshiro256PlusPlus& g) {
    std::array<std::uint64_t, 4> s{};
    for (std::uint64_t& word : s) {
      std::string token;
      if (!(is >> token))
        return is;
      const char* end = token.data() + token.size();
      const auto [ptr, ec] = std::from_chars(token.data(), end, word);
      if (ec != std::errc{} || ptr != end) {
        is.setstate(std::ios::failbit);
        return is;
      }
    }
    if ((s[0] | s[1] | s[2] | s[3]) == 0) {
      is.setstate(std::ios::failbit);  // the all-zero state is a fixed point
      return is;
    }
    g.m_s = s;
    return is;
  }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept {
    return (x << k) | (x >> (64 - k));
  }
  std::array<std::uint64_t, 4> m_s{};
};

/// The engine wpg's executables and examples use.
using Rng = Xoshiro256PlusPlus;

/// The seed of stream `stream` of one user seed, for seeding several generators from one number
/// (a Learner's and a MockPlate's, say) without their drawing the same words, as they would from
/// the same seed: SplitMix64's output function of `seed + (stream + 1) * 0xd1b54a32d192ed03`
/// (an odd constant other than the golden ratio 0x9e3779b97f4a7c15 that Rng's own seeding steps
/// by). Rng(seed) and Rng(stream_seed(seed, k)) then start at unrelated points of the period of
/// 2^256 - 1, so that their streams share no stretch of words in practice (tests/test_random.cpp
/// checks their first 20000 draws). Deterministic and platform-independent, so that runs remain
/// reproducible.
constexpr std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream) noexcept {
  std::uint64_t z = seed + (stream + 1) * 0xd1b54a32d192ed03ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

namespace detail {

/// A uniform double in [0, 1) with 53 random bits. Exact and stateless for engines with a full
/// 32- or 64-bit range; any other std::uniform_random_bit_generator goes through
/// std::generate_canonical.
template <std::uniform_random_bit_generator G>
double uniform01(G& rng) {
  using R = typename G::result_type;
  constexpr auto kMin = G::min();
  constexpr auto kMax = G::max();
  if constexpr (kMin == 0 && kMax == std::numeric_limits<std::uint64_t>::max() && sizeof(R) >= 8) {
    return static_cast<double>(static_cast<std::uint64_t>(rng()) >> 11) * 0x1.0p-53;
  } else if constexpr (kMin == 0 && kMax == std::numeric_limits<std::uint32_t>::max()) {
    const std::uint64_t hi = static_cast<std::uint64_t>(rng()) >> 5;  // 27 bits
    const std::uint64_t lo = static_cast<std::uint64_t>(rng()) >> 6;  // 26 bits
    return static_cast<double>((hi << 26) | lo) * 0x1.0p-53;
  } else {
    const double u = std::generate_canonical<double, std::numeric_limits<double>::digits>(rng);
    return u < 1.0 ? u : std::nextafter(1.0, 0.0);  // some libraries can return 1.0
  }
}

/// A standard normal variate by Marsaglia's polar method, both values of each accepted pair
/// returned so that no state is kept between calls.
template <std::uniform_random_bit_generator G>
std::array<double, 2> standard_normal_pair(G& rng) {
  for (;;) {
    const double u = 2.0 * uniform01(rng) - 1.0;
    const double v = 2.0 * uniform01(rng) - 1.0;
    const double s = u * u + v * v;
    if (s > 0.0 && s < 1.0) {
      const double f = std::sqrt(-2.0 * std::log(s) / s);
      return {u * f, v * f};
    }
  }
}

/// 64 random bits: one call of a full-range 64-bit engine, two of a full-range 32-bit one, and a
/// freshly constructed (hence stateless) std::uniform_int_distribution for any other engine.
template <std::uniform_random_bit_generator G>
std::uint64_t random_bits64(G& rng) {
  constexpr auto kMin = G::min();
  constexpr auto kMax = G::max();
  if constexpr (kMin == 0 && kMax == std::numeric_limits<std::uint64_t>::max()) {
    return static_cast<std::uint64_t>(rng());
  } else if constexpr (kMin == 0 && kMax == std::numeric_limits<std::uint32_t>::max()) {
    const auto hi = static_cast<std::uint64_t>(rng());
    return (hi << 32) | static_cast<std::uint64_t>(rng());
  } else {
    return std::uniform_int_distribution<std::uint64_t>{}(rng);
  }
}

/// Tables of the 256-layer ziggurat for the standard normal (Marsaglia & Tsang, J. Stat. Softw.
/// 5(8), 2000), with a 52-bit magnitude as in numpy. Layer 0 is the base strip with the tail
/// beyond kR; layers 255, 254, ..., 1 stack above it, all of equal area v. Built once.
struct NormalZiggurat {
  static constexpr double kR = 3.6541528853610088;  // right edge of the base strip
  std::array<std::uint64_t, 256> k{};  // accept at once when the magnitude is below k[i]
  std::array<double, 256> w{};         // x per unit of the 52-bit magnitude, x_i / 2^52
  std::array<double, 256> f{};         // exp(-x_i^2 / 2), f[0] = 1 (the top, x = 0)

  NormalZiggurat() {
    constexpr double kScale = 0x1.0p52;
    const double fr = std::exp(-0.5 * kR * kR);
    // v = r f(r) + integral_r^inf f: the area of each layer under f(x) = exp(-x^2/2).
    const double v =
        kR * fr + std::sqrt(0.5 * std::numbers::pi) * std::erfc(kR / std::numbers::sqrt2);
    const double q = v / fr;  // width of a rectangle of height f(r) and area v
    k[0] = static_cast<std::uint64_t>(kR / q * kScale);
    k[1] = 0;
    w[0] = q / kScale;
    w[255] = kR / kScale;
    f[0] = 1.0;
    f[255] = fr;
    double x = kR;
    for (int i = 254; i >= 1; --i) {
      const double below = x;
      x = std::sqrt(-2.0 * std::log(v / x + std::exp(-0.5 * x * x)));
      const auto u = static_cast<std::size_t>(i);
      k[u + 1] = static_cast<std::uint64_t>(x / below * kScale);
      f[u] = std::exp(-0.5 * x * x);
      w[u] = x / kScale;
    }
  }
};

inline const NormalZiggurat& normal_ziggurat() {
  static const NormalZiggurat tables;
  return tables;
}

/// The rare path of standard_normal(): `bits` fell outside the quick-accept rectangle of its
/// layer. Tries the wedge or the tail, and draws again until a value is accepted.
template <std::uniform_random_bit_generator G>
[[gnu::cold, gnu::noinline]] double standard_normal_rejected(G& rng, const NormalZiggurat& t,
                                                             std::uint64_t bits) {
  for (;;) {
    const auto i = static_cast<std::size_t>(bits & 0xff);
    const bool negative = (bits & 0x100) != 0;
    const std::uint64_t magnitude = bits >> 12;  // 52 bits
    const double x = static_cast<double>(magnitude) * t.w[i];
    if (magnitude < t.k[i])
      return negative ? -x : x;
    if (i == 0) {  // the tail x > r, by Marsaglia's exponential rejection
      for (;;) {
        const double tail = -std::log1p(-uniform01(rng)) / NormalZiggurat::kR;
        const double y = -std::log1p(-uniform01(rng));
        if (y + y > tail * tail) {
          const double value = NormalZiggurat::kR + tail;
          return negative ? -value : value;
        }
      }
    }
    if (t.f[i] + uniform01(rng) * (t.f[i - 1] - t.f[i]) < std::exp(-0.5 * x * x))
      return negative ? -x : x;
    bits = random_bits64(rng);
  }
}

/// One standard normal variate by the ziggurat method: exact (rejection sampling against the
/// density), one 64-bit draw about 98.5 % of the time, and no state kept between calls.
template <std::uniform_random_bit_generator G>
double standard_normal(G& rng, const NormalZiggurat& t = normal_ziggurat()) {
  const std::uint64_t bits = random_bits64(rng);
  const auto i = static_cast<std::size_t>(bits & 0xff);
  const std::uint64_t magnitude = bits >> 12;  // 52 bits; bit 8 is the sign
  if (magnitude < t.k[i]) [[likely]] {
    // Bit 8 becomes the sign bit: branch-free, since a sign branch would mispredict half the time.
    const double x = static_cast<double>(magnitude) * t.w[i];
    return std::bit_cast<double>(std::bit_cast<std::uint64_t>(x) ^ ((bits & 0x100) << 55));
  }
  return standard_normal_rejected(rng, t, bits);
}

/// Fills `out` (any writable Eigen vector expression) with independent standard normal draws
/// (ziggurat, standard_normal()), in index order.
template <std::uniform_random_bit_generator G, class Derived>
void fill_standard_normal(G& rng, Derived&& out) {
  const NormalZiggurat& tables = normal_ziggurat();
  const Eigen::Index n = out.size();
  Eigen::Index i = 0;
  // Pairs are stored as one 2-double packet: Eigen reads `out` back in packets, and a packet
  // load of two separate scalar stores defeats store-to-load forwarding (it costs the SNR
  // estimator about 10 ns per sample).
  for (; i + 1 < n; i += 2) {
    const double first = standard_normal(rng, tables);
    const double second = standard_normal(rng, tables);
    out.template segment<2>(i) = Eigen::Vector2d(first, second);
  }
  if (i < n)
    out(i) = standard_normal(rng, tables);
}

}  // namespace detail
}  // namespace wpg
