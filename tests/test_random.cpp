#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>
#include <vector>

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

// wpg::stream_seed against the transcription in tests/reference/xoshiro_reference.py.
TEST(StreamSeed, MatchesReference) {
  EXPECT_EQ(wpg::stream_seed(1, 1), 5879349225658911476ULL);
  EXPECT_EQ(wpg::stream_seed(1, 0), 10029422582870753883ULL);
  EXPECT_EQ(wpg::stream_seed(0, 1), 7792259576135971849ULL);
  EXPECT_EQ(wpg::stream_seed(~std::uint64_t{0}, 1), 14364322823883619429ULL);
}

// The generator of a seed and that of its stream 1 (a learner's and a plate's from one
// `--seed`) draw no common word in their first 20000 draws, for each of the seeds 1..10;
// generators from the same seed would share all of them.
TEST(StreamSeed, StreamsShareNoWords) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    wpg::Rng plate(seed);
    wpg::Rng learner(wpg::stream_seed(seed, 1));
    std::vector<std::uint64_t> words(20000);
    for (std::uint64_t& word : words)
      word = plate();
    std::sort(words.begin(), words.end());
    int shared = 0;
    for (int i = 0; i < 20000; ++i)
      shared += std::binary_search(words.begin(), words.end(), learner()) ? 1 : 0;
    EXPECT_EQ(shared, 0) << "seed " << seed;
  }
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
