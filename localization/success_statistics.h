// Statistics of success rates over trials.
#pragma once

#include <utility>
#include <vector>

namespace semloc {

// The Wilson score interval for a binomial proportion (Wilson 1927; Brown, Cai & DasGupta
// 2001 recommend it over the normal approximation for small n or p near 0 and 1):
//   centre = (p + z^2 / 2n) / (1 + z^2 / n),
//   half   = z / (1 + z^2 / n) * sqrt(p (1 - p) / n + z^2 / 4n^2),
// with p = successes / n; z = 1.959964 for 95 %. n = 0 gives [0, 1].
std::pair<double, double> WilsonInterval(int successes, int n, double z = 1.959963984540054);

// The median (mean of the middle two for an even count); NaN for an empty set.
double Median(std::vector<double> values);

}  // namespace semloc
