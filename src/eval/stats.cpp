#include "src/eval/stats.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "src/core/rng.h"

namespace bn::stats {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// One stream per procedure, so a bootstrap and a permutation test with the same seed draw unrelated numbers.
constexpr uint64_t kBootstrapStream = HashString("bn::stats::bootstrap");
constexpr uint64_t kSignFlipStream = HashString("bn::stats::sign_flip");

// Linear interpolation between order statistics (R's type 7) of sorted `x`, q in [0, 1].
double SortedQuantile(const std::vector<double>& x, double q) {
  const double h = q * static_cast<double>(x.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(h));
  if (lo + 1 >= x.size()) return x.back();
  return x[lo] + (h - static_cast<double>(lo)) * (x[lo + 1] - x[lo]);
}

bool ValidOptions(const BootstrapOptions& o) { return o.resamples >= 1 && o.confidence > 0 && o.confidence < 1; }

}  // namespace

std::vector<Interval> BootstrapMeanCis(const std::vector<Span<const double>>& columns,
                                       const BootstrapOptions& options) {
  std::vector<Interval> out(columns.size(), Interval{kNaN, kNaN, kNaN});
  if (columns.empty()) return out;
  const size_t n = columns[0].size();
  for (const auto& c : columns) {
    if (c.size() != n) return out;
  }
  if (n == 0 || !ValidOptions(options)) return out;
  for (size_t k = 0; k < columns.size(); ++k) {
    double sum = 0;
    for (double v : columns[k]) sum += v;
    out[k].estimate = sum / static_cast<double>(n);
  }
  // means[k][r]: column k's mean in resample r. One index draw serves every column.
  const size_t resamples = static_cast<size_t>(options.resamples);
  std::vector<std::vector<double>> means(columns.size(), std::vector<double>(resamples));
  std::vector<double> sums(columns.size());
  for (size_t r = 0; r < resamples; ++r) {
    CounterRng rng(options.seed, kBootstrapStream, r);
    std::fill(sums.begin(), sums.end(), 0.0);
    for (size_t i = 0; i < n; ++i) {
      const uint32_t pick = rng.UniformInt(static_cast<uint32_t>(n));
      for (size_t k = 0; k < columns.size(); ++k) sums[k] += columns[k][pick];
    }
    for (size_t k = 0; k < columns.size(); ++k) means[k][r] = sums[k] / static_cast<double>(n);
  }
  const double tail = (1 - options.confidence) / 2;
  for (size_t k = 0; k < columns.size(); ++k) {
    std::sort(means[k].begin(), means[k].end());
    out[k].lo = SortedQuantile(means[k], tail);
    out[k].hi = SortedQuantile(means[k], 1 - tail);
  }
  return out;
}

Interval BootstrapMeanCi(Span<const double> values, const BootstrapOptions& options) {
  return BootstrapMeanCis({values}, options)[0];
}

std::vector<double> PairedDifferences(Span<const double> a, Span<const double> b) {
  if (a.size() != b.size()) return {};
  std::vector<double> d(a.size());
  for (size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  return d;
}

Interval PairedBootstrapDiffCi(Span<const double> a, Span<const double> b, const BootstrapOptions& options) {
  if (a.size() != b.size()) return Interval{kNaN, kNaN, kNaN};
  return BootstrapMeanCi(PairedDifferences(a, b), options);
}

std::vector<double> Contrast(const std::vector<Span<const double>>& cells, Span<const double> weights) {
  if (cells.empty() || cells.size() != weights.size()) return {};
  const size_t n = cells[0].size();
  for (const auto& c : cells) {
    if (c.size() != n) return {};
  }
  std::vector<double> out(n, 0.0);
  for (size_t k = 0; k < cells.size(); ++k) {
    for (size_t i = 0; i < n; ++i) out[i] += weights[k] * cells[k][i];
  }
  return out;
}

double McNemarExactP(int64_t only_a, int64_t only_b) {
  const int64_t n = only_a + only_b;
  if (n <= 0) return 1.0;
  const int64_t k = std::min(only_a, only_b);
  // log P(X = i) for X ~ Binomial(n, 1/2), by the recurrence C(n, i+1) = C(n, i) (n - i) / (i + 1), summed in
  // log space so that large n neither overflows nor underflows.
  std::vector<double> log_terms(static_cast<size_t>(k + 1));
  double log_term = -static_cast<double>(n) * std::log(2.0);
  for (int64_t i = 0; i <= k; ++i) {
    log_terms[static_cast<size_t>(i)] = log_term;
    log_term += std::log(static_cast<double>(n - i)) - std::log(static_cast<double>(i + 1));
  }
  const double top = *std::max_element(log_terms.begin(), log_terms.end());
  double sum = 0;
  for (double t : log_terms) sum += std::exp(t - top);
  return std::min(1.0, 2.0 * std::exp(top) * sum);
}

McNemarResult McNemarExact(Span<const double> a, Span<const double> b) {
  McNemarResult r;
  const size_t n = std::min(a.size(), b.size());
  for (size_t i = 0; i < n; ++i) {
    const bool sa = a[i] > 0.5, sb = b[i] > 0.5;
    if (sa && !sb) ++r.only_a;
    if (sb && !sa) ++r.only_b;
  }
  r.p_value = McNemarExactP(r.only_a, r.only_b);
  return r;
}

PermutationResult SignFlipTest(Span<const double> differences, const PermutationOptions& options) {
  PermutationResult r;
  if (differences.empty()) {
    r.mean = kNaN;
    return r;
  }
  std::vector<double> d;
  double sum = 0, scale = 0;
  for (double v : differences) {
    sum += v;
    scale += std::fabs(v);
    if (v != 0) d.push_back(v);
  }
  r.mean = sum / static_cast<double>(differences.size());
  const size_t m = d.size();
  if (m == 0) {
    r.exact = true;
    r.permutations = 1;
    return r;
  }
  const double observed = std::fabs(sum) - 1e-12 * scale;  // |T*| >= |T| up to rounding
  const auto extreme = [&](double t) { return std::fabs(t) >= observed; };
  const int64_t budget = std::max<int64_t>(options.permutations, 1);
  if (m < 62 && (int64_t{1} << m) <= budget) {
    const uint64_t total = uint64_t{1} << m;
    int64_t count = 0;
    for (uint64_t mask = 0; mask < total; ++mask) {
      double t = 0;
      for (size_t i = 0; i < m; ++i) t += ((mask >> i) & 1) ? -d[i] : d[i];
      count += extreme(t) ? 1 : 0;
    }
    r.exact = true;
    r.permutations = static_cast<int64_t>(total);
    r.p_value = static_cast<double>(count) / static_cast<double>(total);
    return r;
  }
  int64_t count = 0;
  for (int64_t p = 0; p < budget; ++p) {
    CounterRng rng(options.seed, kSignFlipStream, static_cast<uint64_t>(p));
    double t = 0;
    uint32_t bits = 0;
    for (size_t i = 0; i < m; ++i) {
      if (i % 32 == 0) bits = rng.NextU32();
      t += ((bits >> (i % 32)) & 1) ? -d[i] : d[i];
    }
    count += extreme(t) ? 1 : 0;
  }
  r.permutations = budget;
  r.p_value = static_cast<double>(1 + count) / static_cast<double>(1 + budget);
  return r;
}

}  // namespace bn::stats
