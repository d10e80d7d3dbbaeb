#pragma once
// Statistics over episodes, shared by summary.json, `batchnav compare` and `batchnav study`: percentile
// bootstrap confidence intervals of a mean, the paired bootstrap of a difference, the exact McNemar test for
// paired binary outcomes and the sign-flip permutation test for paired differences.
//
// Pure functions over per-episode values. Every random draw comes from a CounterRng keyed by
// (seed, a fixed stream per procedure, resample index), so a result depends only on the values, their order
// and the options: never on threads or on what was computed before. Resampling is by position, so callers
// put the episodes in a canonical order first (results.h: by scene_id, then episode_id); two calls with
// the same n and seed resample the same positions, e.g. SR and SPL of one run, or two runs' shared episodes.
//
// A paired comparison or a contrast (a main effect, an interaction) is a mean over episodes of a per-episode
// value: build that value per episode (PairedDifferences, Contrast) and pass it to BootstrapMeanCi and
// SignFlipTest.
#include <cstdint>
#include <vector>

#include "kernels/span.h"

namespace bn::stats {

using kernels::Span;

struct BootstrapOptions {
  int64_t resamples = 2000;  // bootstrap replicates
  double confidence = 0.95;  // two-sided coverage of the interval, in (0, 1)
  uint64_t seed = 0;
};

// A statistic and its percentile-bootstrap interval. All NaN for an empty sample.
struct Interval {
  double estimate = 0;  // the statistic of the sample itself (a mean, or a mean difference)
  double lo = 0, hi = 0;
};

// The mean of `values` with the percentile interval of the means of `resamples` resamples (n draws with
// replacement). Quantiles interpolate linearly between order statistics. n = 1 gives lo = hi = the value; a
// sample without spread (every episode succeeded) gives a zero-width interval.
Interval BootstrapMeanCi(Span<const double> values, const BootstrapOptions& options = {});

// Several columns over the same episodes (all of one size), resampled jointly: the same draws for every
// column, so column k's interval equals BootstrapMeanCi(columns[k]) with the same options.
std::vector<Interval> BootstrapMeanCis(const std::vector<Span<const double>>& columns,
                                       const BootstrapOptions& options = {});

// a[i] - b[i] (same size: a and b are the same episodes under two conditions).
std::vector<double> PairedDifferences(Span<const double> a, Span<const double> b);

// The paired bootstrap of mean(a) - mean(b): episodes resampled jointly, i.e. BootstrapMeanCi of a - b.
Interval PairedBootstrapDiffCi(Span<const double> a, Span<const double> b, const BootstrapOptions& options = {});

// Per episode, sum_k weights[k] * cells[k][i]: a linear contrast over conditions that share their episodes,
// e.g. a 2x2 interaction (y11 - y10 - y01 + y00) with weights {1, -1, -1, 1}.
std::vector<double> Contrast(const std::vector<Span<const double>>& cells, Span<const double> weights);

struct McNemarResult {
  int64_t only_a = 0;  // pairs where a succeeded and b did not
  int64_t only_b = 0;  // pairs where b succeeded and a did not
  double p_value =
      1;  // exact two-sided: 2 * P(X <= min(only_a, only_b)), X ~ Binomial(only_a + only_b, 1/2), at most 1
};

// Exact McNemar test of paired binary outcomes (a value > 0.5 is a success), e.g. SR of two runs over the
// same episodes. Only the discordant pairs count; none gives p = 1.
McNemarResult McNemarExact(Span<const double> a, Span<const double> b);
double McNemarExactP(int64_t only_a, int64_t only_b);

struct PermutationOptions {
  int64_t permutations = 10000;  // random sign vectors when exact enumeration would take more than this
  uint64_t seed = 0;
};

struct PermutationResult {
  double mean = 0;           // mean of the differences (0 zeros included); NaN for an empty sample
  double p_value = 1;        // two-sided
  int64_t permutations = 0;  // sign vectors evaluated
  bool exact = false;        // all 2^m sign vectors of the m non-zero differences were enumerated
};

// Sign-flip permutation test of H0 "the paired differences are symmetric about 0", statistic |sum d|.
// Zero differences do not change the statistic and are left out of the enumeration. When 2^m is at most
// options.permutations every sign vector is enumerated and p is exact (#{|T*| >= |T|} / 2^m); otherwise
// p = (1 + #{|T*| >= |T|}) / (1 + permutations) over seeded random sign vectors, which is never 0.
// Ties are counted with a relative tolerance of 1e-12 (sums of the same numbers in another order).
PermutationResult SignFlipTest(Span<const double> differences, const PermutationOptions& options = {});

}  // namespace bn::stats
