// Summary statistics and Welch's test against hand-computed and textbook values.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "harness/results/stats.hpp"

namespace hs = wabench::harness;

TEST(Stats, SummaryOfKnownValues) {
  const auto s = hs::summarize({4.0, 1.0, 3.0, 2.0, std::nan(""), 5.0});
  EXPECT_EQ(s.count, 5);
  EXPECT_EQ(s.missing, 1);
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(2.5));
  EXPECT_DOUBLE_EQ(s.median, 3.0);
  EXPECT_DOUBLE_EQ(s.p95, 4.8);  // type-7 quantile: 1 + 0.95 * 4 -> between 4 and 5
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 5.0);
  // t(0.975, 4) = 2.7764451051977987
  const double half = 2.7764451051977987 * std::sqrt(2.5) / std::sqrt(5.0);
  EXPECT_NEAR(s.ci95_low, 3.0 - half, 1e-12);
  EXPECT_NEAR(s.ci95_high, 3.0 + half, 1e-12);
}

TEST(Stats, EmptyAndSingleValue) {
  const auto empty = hs::summarize({std::nan("")});
  EXPECT_EQ(empty.count, 0);
  EXPECT_TRUE(std::isnan(empty.mean));
  const auto one = hs::summarize({2.5});
  EXPECT_EQ(one.count, 1);
  EXPECT_EQ(one.std, 0.0);
  EXPECT_EQ(one.ci95_low, 2.5);
}

TEST(Stats, CiCoversTheTrueMeanAtItsLevel) {
  // Seeded coverage check: 2000 samples of n = 8 from N(1, 2^2); about 95 % of the intervals
  // hold 1.
  std::mt19937_64 rng(17);
  std::normal_distribution<double> n(1.0, 2.0);
  int covered = 0;
  for (int k = 0; k < 2000; ++k) {
    std::vector<double> v(8);
    for (auto& x : v) x = n(rng);
    const auto s = hs::summarize(v);
    covered += (s.ci95_low <= 1.0 && 1.0 <= s.ci95_high) ? 1 : 0;
  }
  EXPECT_NEAR(covered / 2000.0, 0.95, 0.015);
}

TEST(Stats, WelchMatchesAHandComputedCase) {
  // a: mean 2, var 1 (n 3); b: mean 5, var 4 (n 3): se^2 = 1/3 + 4/3, dof = (5/3)^2 /
  // ((1/3)^2/2 + (4/3)^2/2) = 2.9411764705882355.
  const auto r = hs::welch_test({1.0, 2.0, 3.0}, {3.0, 5.0, 7.0});
  ASSERT_TRUE(r.valid);
  EXPECT_DOUBLE_EQ(r.difference, 3.0);
  EXPECT_NEAR(r.dof, 2.9411764705882355, 1e-12);
  EXPECT_NEAR(r.t, 3.0 / std::sqrt(5.0 / 3.0), 1e-12);
  EXPECT_GT(r.p_value, 0.05);
  EXPECT_LT(r.p_value, 0.2);
  EXPECT_LT(r.ci95_low, 0.0);  // not significant: the interval holds zero
}

TEST(Stats, WelchFindsARealShiftAndNotANullOne) {
  std::mt19937_64 rng(23);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> a(200), b(200), c(200);
  for (int i = 0; i < 200; ++i) {
    a[static_cast<std::size_t>(i)] = n(rng);
    b[static_cast<std::size_t>(i)] = 0.5 + n(rng);
    c[static_cast<std::size_t>(i)] = n(rng);
  }
  EXPECT_LT(hs::welch_test(a, b).p_value, 1e-3);
  EXPECT_GT(hs::welch_test(a, c).p_value, 0.01);
  EXPECT_FALSE(hs::welch_test({1.0}, {2.0, 3.0}).valid);
}
