// Golden sequences for core/rng: the first draws of every distribution for a
// fixed seed equal stored values.
//
// Every episode of every dataset is a function of its seed through Rng, so a
// change to any value below means every dataset's episodes change (scenes,
// noise, policies, splits): regenerate the datasets and say so in the commit,
// never just update the numbers.
//
// How the values were produced: a throwaway program that printed, with
// printf("%.17g") for doubles and %llu / %lld for integers, the first draws of
// Rng(42) (a fresh Rng per distribution) and Rng::DeriveSeed for a few
// (seed, stream) pairs, built with g++ 12 on Debian 12 (x86-64) against
// core/rng.cc at the commit that added this file. The raw words are
// std::mt19937_64's, whose sequence the C++ standard fixes.
#include "core/rng.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace stowsim {
namespace {

constexpr uint64_t kSeed = 42;

TEST(RngTest, NextIsTheMt19937_64Sequence) {
  const std::vector<uint64_t> golden = {13930160852258120406ULL, 11788048577503494824ULL,
                                        13874630024467741450ULL, 2513787319205155662ULL,
                                        16662371453428439381ULL};
  Rng rng(kSeed);
  for (size_t i = 0; i < golden.size(); ++i) EXPECT_EQ(rng.Next(), golden[i]) << "draw " << i;
}

// Uniform maps the top 53 bits exactly, so these compare bit for bit.
TEST(RngTest, UniformGoldenSequence) {
  const std::vector<double> golden = {0.75515553295453897, 0.63903139385469743, 0.7521452007480266,
                                      0.13627268363243705, 0.90326896642837828};
  Rng rng(kSeed);
  for (size_t i = 0; i < golden.size(); ++i) EXPECT_EQ(rng.Uniform(), golden[i]) << "draw " << i;
}

TEST(RngTest, UniformRangeGoldenSequence) {
  const std::vector<double> golden = {0.076546659886361695, 0.041709418156409217,
                                      0.075643560224407963, -0.10911819491026889,
                                      0.12098068992851349};
  Rng rng(kSeed);
  for (size_t i = 0; i < golden.size(); ++i) {
    EXPECT_EQ(rng.Uniform(-0.15, 0.15), golden[i]) << "draw " << i;
  }
}

TEST(RngTest, UniformIntGoldenSequence) {
  const std::vector<int64_t> golden = {4, 6, 8, 4, 9, 6, 8, 4};
  Rng rng(kSeed);
  for (size_t i = 0; i < golden.size(); ++i) EXPECT_EQ(rng.UniformInt(4, 9), golden[i]) << i;
}

// The full 64-bit range takes the raw word, without rejection.
TEST(RngTest, UniformIntFullRangeGoldenSequence) {
  const std::vector<int64_t> golden = {-4516583221451431210LL, -6658695496206056792LL,
                                       -4572114049241810166LL, 2513787319205155662LL,
                                       -1784372620281112235LL};
  Rng rng(kSeed);
  for (size_t i = 0; i < golden.size(); ++i) {
    EXPECT_EQ(rng.UniformInt(INT64_MIN, INT64_MAX), golden[i]) << "draw " << i;
  }
}

// Ranges wider than INT64_MAX: hi - lo does not fit int64_t (the sanitizer
// job caught the signed overflow this once had).
TEST(RngTest, UniformIntOverRangesWiderThanInt64MaxStaysInRange) {
  Rng rng(kSeed);
  for (int i = 0; i < 1000; ++i) {
    const int64_t a = rng.UniformInt(-1, INT64_MAX);
    EXPECT_GE(a, -1);
    const int64_t b = rng.UniformInt(INT64_MIN, 1);
    EXPECT_LE(b, 1);
    const int64_t c = rng.UniformInt(INT64_MIN + 1, INT64_MAX);
    EXPECT_GT(c, INT64_MIN);
  }
}

// Normal goes through std::log and std::cos, which the C++ standard does not
// require to be correctly rounded: another libm may differ in the last bit or
// two, so these compare within 4 ulps (EXPECT_DOUBLE_EQ). On the reference
// platform above they are bit-identical.
TEST(RngTest, NormalGoldenSequence) {
  const std::vector<double> golden = {-0.48121769980184498, 0.49458385623521361, 0.3745542688498138,
                                      -0.73445603504191925, -1.241809482439002};
  Rng rng(kSeed);
  for (size_t i = 0; i < golden.size(); ++i) {
    EXPECT_DOUBLE_EQ(rng.Normal(), golden[i]) << "draw " << i;
  }
}

TEST(RngTest, NormalWithMeanAndStddevGoldenSequence) {
  const std::vector<double> golden = {0.49518782300198155, 0.50494583856235209, 0.50374554268849814,
                                      0.49265543964958081, 0.48758190517560995};
  Rng rng(kSeed);
  for (size_t i = 0; i < golden.size(); ++i) {
    EXPECT_DOUBLE_EQ(rng.Normal(0.5, 0.01), golden[i]) << "draw " << i;
  }
}

TEST(RngTest, BernoulliGoldenSequence) {
  const std::vector<bool> golden = {false, false, false, true, false,
                                    true,  false, false, true, false};
  Rng rng(kSeed);
  for (size_t i = 0; i < golden.size(); ++i) EXPECT_EQ(rng.Bernoulli(0.3), golden[i]) << i;
}

TEST(RngTest, DeriveSeedGoldenValues) {
  struct Case {
    uint64_t seed, stream, derived;
  };
  const Case cases[] = {
      {0, 0, 16294208416658607535ULL},  {0, 1, 7960286522194355700ULL},
      {0, 7, 14232521865600346940ULL},  {1, 0, 10451216379200822465ULL},
      {1, 1, 13757245211066428519ULL},  {1, 7, 9648886400068060533ULL},
      {42, 0, 13679457532755275413ULL}, {42, 1, 2949826092126892291ULL},
      {42, 7, 14769051326987775908ULL},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(Rng::DeriveSeed(c.seed, c.stream), c.derived)
        << "seed " << c.seed << " stream " << c.stream;
  }
}

}  // namespace
}  // namespace stowsim
