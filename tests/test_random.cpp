#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include <wpg/wpg.hpp>

namespace {

// Reference outputs of xoshiro256++ from state {1, 2, 3, 4}, computed by hand from the
// published algorithm (tests/reference/xoshiro_reference.py prints them).
TEST(Xoshiro256PlusPlus, MatchesPublishedAlgorithm) {
  wpg::Rng rng;
  std::istringstream("1 2 3 4") >> rng;
  const std::uint64_t expected[] = {41943041ULL, 58720359ULL, 3588806011781223ULL,
                                    3591011842654386ULL, 9228616714210784205ULL};
  for (std::uint64_t e : expected)
    EXPECT_EQ(rng(), e);
}

TEST(Xoshiro256PlusPlus, StateRoundTripsThroughText) {
  wpg::Rng a(42);
  for (int i = 0; i < 10; ++i)
    a();
  std::stringstream text;
  text << a;
  wpg::Rng b(7);
  text >> b;
  ASSERT_TRUE(text);
  EXPECT_EQ(a, b);
  for (int i = 0; i < 100; ++i)
    EXPECT_EQ(a(), b());
}

TEST(Xoshiro256PlusPlus, RejectsMalformedState) {
  wpg::Rng rng(3);
  const wpg::Rng before = rng;
  std::istringstream zero("0 0 0 0");
  zero >> rng;
  EXPECT_TRUE(zero.fail());
  for (const char* text :
       {"1 2 x 4", "-1 2 3 4", "1 2 3 18446744073709551616", "1 2 3 4.5", "1 +2 3 4"}) {
    std::istringstream garbage(text);
    garbage >> rng;
    EXPECT_TRUE(garbage.fail()) << text;  // operator>> for uint64_t would wrap "-1" round
  }
  EXPECT_EQ(rng, before);
}

TEST(Xoshiro256PlusPlus, JumpGivesADifferentStream) {
  wpg::Rng a(1);
  wpg::Rng b(1);
  b.jump();
  int equal = 0;
  for (int i = 0; i < 1000; ++i)
    equal += a() == b();
  EXPECT_EQ(equal, 0);
}

template <class G>
void expect_uniform01(G rng) {
  constexpr int kN = 200000;
  double sum = 0.0;
  double sum2 = 0.0;
  for (int i = 0; i < kN; ++i) {
    const double u = wpg::detail::uniform01(rng);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
  }
  // Mean 1/2 with sd sqrt(1/12 / n); second moment 1/3 with sd sqrt(4/45 / n).
  EXPECT_NEAR(sum / kN, 0.5, 5.0 * std::sqrt(1.0 / 12.0 / kN));
  EXPECT_NEAR(sum2 / kN, 1.0 / 3.0, 5.0 * std::sqrt(4.0 / 45.0 / kN));
}

TEST(Uniform01, MomentsForEveryKindOfEngine) {
  expect_uniform01(wpg::Rng(11));          // full 64-bit range
  expect_uniform01(std::mt19937(12));      // full 32-bit range
  expect_uniform01(std::minstd_rand(13));  // any other range
}

}  // namespace
