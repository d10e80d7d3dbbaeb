#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "src/core/rng.h"
#include "src/eval/stats.h"

namespace bn::stats {
namespace {

// n seeded Bernoulli(p) outcomes, one stream per trial.
std::vector<double> Bernoulli(int64_t trial, size_t n, double p) {
  CounterRng rng(11, static_cast<uint64_t>(trial), 0);
  std::vector<double> x(n);
  for (double& v : x) v = rng.Uniform() < p ? 1.0 : 0.0;
  return x;
}

// The share of `trials` intervals (1000 resamples, seed = trial) that hold `truth`; `mean_width` (when given)
// receives their mean width.
double Coverage(int trials, double truth, const std::function<Interval(int trial, const BootstrapOptions&)>& interval,
                double* mean_width = nullptr) {
  BootstrapOptions options;
  options.resamples = 1000;
  int covered = 0;
  double width = 0;
  for (int t = 0; t < trials; ++t) {
    options.seed = static_cast<uint64_t>(t);
    const Interval ci = interval(t, options);
    covered += (ci.lo <= truth && truth <= ci.hi) ? 1 : 0;
    width += ci.hi - ci.lo;
  }
  if (mean_width != nullptr) *mean_width = width / trials;
  return covered / static_cast<double>(trials);
}

TEST(Bootstrap, CoverageNear95PercentOnBernoulliSamples) {
  // 400 samples of 100 episodes with SR 0.3: the 95 % interval must hold the true SR about 95 % of the time.
  // The binomial standard error of the coverage is 1.1 points, so [91.5, 97.5] is about 3 of them either side;
  // a 90 % or a 99 % interval fails it.
  const double p = 0.3;
  double width = 0;
  const double coverage = Coverage(
      400, p, [p](int t, const BootstrapOptions& o) { return BootstrapMeanCi(Bernoulli(t, 100, p), o); }, &width);
  EXPECT_GE(coverage, 0.915);
  EXPECT_LE(coverage, 0.975);
  // The mean width is about the normal interval's 2 * 1.96 * sqrt(p (1 - p) / n) = 0.180.
  EXPECT_NEAR(width, 0.180, 0.01);
}

TEST(Bootstrap, PairedDifferenceCoverageNear95Percent) {
  // Two runs over the same 150 episodes; b succeeds where a does with probability 0.8 and otherwise at random,
  // so the pairs are correlated. True difference E[a - b] = 0.6 - (0.8 * 0.6 + 0.2 * 0.5) = 0.02.
  const double coverage = Coverage(300, 0.02, [](int t, const BootstrapOptions& o) {
    CounterRng rng(5, static_cast<uint64_t>(t), 0);
    std::vector<double> a(150), b(150);
    for (size_t i = 0; i < a.size(); ++i) {
      a[i] = rng.Uniform() < 0.6 ? 1 : 0;
      b[i] = rng.Uniform() < 0.8 ? a[i] : (rng.Uniform() < 0.5 ? 1 : 0);
    }
    return PairedBootstrapDiffCi(a, b, o);
  });
  EXPECT_GE(coverage, 0.91);
  EXPECT_LE(coverage, 0.98);
}

TEST(Bootstrap, SeededAndReproducible) {
  // Continuous values (SPL-like), so that another seed moves the quantiles.
  CounterRng rng(1, 0, 0);
  std::vector<double> x(80);
  for (double& v : x) v = rng.Uniform();
  BootstrapOptions options;
  options.seed = 3;
  const Interval a = BootstrapMeanCi(x, options), b = BootstrapMeanCi(x, options);
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
  EXPECT_LE(a.lo, a.estimate);
  EXPECT_GE(a.hi, a.estimate);
  options.seed = 4;
  const Interval c = BootstrapMeanCi(x, options);
  EXPECT_EQ(c.estimate, a.estimate);
  EXPECT_TRUE(c.lo != a.lo || c.hi != a.hi);
}

TEST(Bootstrap, JointColumnsMatchSingleColumns) {
  const auto x = Bernoulli(2, 60, 0.4), y = Bernoulli(3, 60, 0.7);
  const auto both = BootstrapMeanCis({x, y});
  const Interval cx = BootstrapMeanCi(x), cy = BootstrapMeanCi(y);
  ASSERT_EQ(both.size(), 2u);
  EXPECT_EQ(both[0].lo, cx.lo);
  EXPECT_EQ(both[0].hi, cx.hi);
  EXPECT_EQ(both[1].lo, cy.lo);
  EXPECT_EQ(both[1].hi, cy.hi);
}

TEST(Bootstrap, DegenerateSamples) {
  const Interval empty = BootstrapMeanCi(std::vector<double>{});
  EXPECT_TRUE(std::isnan(empty.estimate) && std::isnan(empty.lo) && std::isnan(empty.hi));
  const Interval one = BootstrapMeanCi(std::vector<double>{0.25});
  EXPECT_EQ(one.estimate, 0.25);
  EXPECT_EQ(one.lo, 0.25);
  EXPECT_EQ(one.hi, 0.25);
  const Interval all = BootstrapMeanCi(std::vector<double>(20, 1.0));
  EXPECT_EQ(all.lo, 1.0);
  EXPECT_EQ(all.hi, 1.0);
  // Two values 0 and 1: resample means are 0, 0.5 or 1 with probabilities 1/4, 1/2, 1/4, so the 2.5 % and
  // 97.5 % quantiles are 0 and 1.
  const Interval two = BootstrapMeanCi(std::vector<double>{0, 1});
  EXPECT_EQ(two.estimate, 0.5);
  EXPECT_EQ(two.lo, 0.0);
  EXPECT_EQ(two.hi, 1.0);
  BootstrapOptions bad;
  bad.confidence = 1.5;
  EXPECT_TRUE(std::isnan(BootstrapMeanCi(std::vector<double>{1, 2}, bad).lo));
  EXPECT_TRUE(std::isnan(PairedBootstrapDiffCi(std::vector<double>{1, 2}, std::vector<double>{1}).estimate));
}

TEST(Contrast, InteractionOfATwoByTwo) {
  // Per episode y11 - y10 - y01 + y00.
  const std::vector<double> y00{0, 1, 0}, y01{1, 1, 0}, y10{0, 0, 1}, y11{1, 1, 1};
  const auto c = Contrast({y11, y10, y01, y00}, std::vector<double>{1, -1, -1, 1});
  EXPECT_EQ(c, (std::vector<double>{0, 1, 0}));
  EXPECT_TRUE(Contrast({y11, y10}, std::vector<double>{1}).empty());
  EXPECT_EQ(PairedDifferences(y11, y00), (std::vector<double>{1, 0, 1}));
}

TEST(McNemar, HandComputedCases) {
  // 1 vs 5 discordant pairs: 2 * (C(6,0) + C(6,1)) / 2^6 = 14 / 64.
  EXPECT_NEAR(McNemarExactP(1, 5), 14.0 / 64.0, 1e-12);
  EXPECT_NEAR(McNemarExactP(5, 1), 14.0 / 64.0, 1e-12);
  // 0 vs 6: 2 / 64.
  EXPECT_NEAR(McNemarExactP(0, 6), 2.0 / 64.0, 1e-12);
  // 2 vs 10: 2 * (1 + 12 + 66) / 4096.
  EXPECT_NEAR(McNemarExactP(2, 10), 158.0 / 4096.0, 1e-12);
  EXPECT_EQ(McNemarExactP(3, 3), 1.0);
  EXPECT_EQ(McNemarExactP(0, 0), 1.0);
  // Large n stays finite: 0 vs 2000 is 2^-1999, below the smallest double.
  EXPECT_GE(McNemarExactP(0, 2000), 0.0);
  EXPECT_LT(McNemarExactP(400, 600), 1e-9);
  EXPECT_GT(McNemarExactP(400, 600), 0.0);
  // Outcomes: episodes 0-1 only a succeeded, 2 only b, 3 both, 4 neither.
  const McNemarResult r = McNemarExact(std::vector<double>{1, 1, 0, 1, 0}, std::vector<double>{0, 0, 1, 1, 0});
  EXPECT_EQ(r.only_a, 2);
  EXPECT_EQ(r.only_b, 1);
  EXPECT_NEAR(r.p_value, 1.0, 1e-12);  // 2 * (1 + 3) / 8 = 1
}

TEST(SignFlip, HandComputedExactCases) {
  // d = {1, 2, 3}: the 8 sums are +-6, +-4, +-2, 0, 0; |T*| >= 6 for 2 of them.
  PermutationResult r = SignFlipTest(std::vector<double>{1, 2, 3});
  EXPECT_TRUE(r.exact);
  EXPECT_EQ(r.permutations, 8);
  EXPECT_NEAR(r.p_value, 0.25, 1e-12);
  EXPECT_NEAR(r.mean, 2.0, 1e-12);
  // Zeros are left out of the enumeration but count in the mean: d = {0, 2, 2}: sums +-4, 0, 0.
  r = SignFlipTest(std::vector<double>{0, 2, 2});
  EXPECT_EQ(r.permutations, 4);
  EXPECT_NEAR(r.p_value, 0.5, 1e-12);
  EXPECT_NEAR(r.mean, 4.0 / 3.0, 1e-12);
  // Four equal differences: only all-plus and all-minus reach |T| = 2.
  r = SignFlipTest(std::vector<double>{0.5, 0.5, 0.5, 0.5});
  EXPECT_NEAR(r.p_value, 2.0 / 16.0, 1e-12);
  // Ties up to rounding count: 0.1 + 0.2 - 0.3 is not exactly 0 in floating point.
  r = SignFlipTest(std::vector<double>{0.1, 0.2, -0.3});
  EXPECT_NEAR(r.p_value, 1.0, 1e-12);
  r = SignFlipTest(std::vector<double>{0, 0});
  EXPECT_EQ(r.p_value, 1.0);
  EXPECT_TRUE(std::isnan(SignFlipTest(std::vector<double>{}).mean));
}

TEST(SignFlip, MonteCarloAgreesWithExactAndIsSeeded) {
  // 14 non-zero differences: 16384 sign vectors exactly, or 4000 random ones.
  std::vector<double> d;
  CounterRng rng(9, 0, 0);
  for (int i = 0; i < 14; ++i) d.push_back(rng.Uniform(-0.5, 1.0));
  PermutationOptions exact;
  exact.permutations = 1 << 14;
  const PermutationResult e = SignFlipTest(d, exact);
  ASSERT_TRUE(e.exact);
  PermutationOptions mc;
  mc.permutations = 4000;
  mc.seed = 1;
  const PermutationResult m = SignFlipTest(d, mc);
  EXPECT_FALSE(m.exact);
  EXPECT_EQ(m.permutations, 4000);
  EXPECT_NEAR(m.p_value, e.p_value, 0.02);  // Monte Carlo standard error at p ~ 0.05 is 0.0035
  EXPECT_EQ(SignFlipTest(d, mc).p_value, m.p_value);
  mc.seed = 2;
  EXPECT_NE(SignFlipTest(d, mc).p_value, m.p_value);
}

TEST(SignFlip, RejectsAbout5PercentUnderTheNullAndFindsAShift) {
  // 300 samples of 40 symmetric differences: about 5 % get p <= 0.05 (SE 1.3 points). Shifted by 0.6 sd, most do.
  constexpr int kTrials = 300;
  PermutationOptions options;
  options.permutations = 999;
  int null_rejections = 0, shifted_rejections = 0;
  for (int t = 0; t < kTrials; ++t) {
    CounterRng rng(21, static_cast<uint64_t>(t), 0);
    std::vector<double> d(40), shifted(40);
    for (size_t i = 0; i < d.size(); ++i) {
      d[i] = rng.Uniform(-1, 1);
      shifted[i] = d[i] + 0.35;  // sd of U(-1, 1) is 0.577: a t of 3.8
    }
    options.seed = static_cast<uint64_t>(t);
    null_rejections += SignFlipTest(d, options).p_value <= 0.05 ? 1 : 0;
    shifted_rejections += SignFlipTest(shifted, options).p_value <= 0.05 ? 1 : 0;
  }
  EXPECT_GE(null_rejections, 5);   // 1.7 %
  EXPECT_LE(null_rejections, 27);  // 9 %
  EXPECT_GE(shifted_rejections, kTrials * 85 / 100);
}

}  // namespace
}  // namespace bn::stats
