// Order statistics of a sample, one definition for every report: the q-quantile
// interpolates linearly between the two nearest order statistics (q * (n - 1) from the
// smallest; NumPy's default), so the median of an even count is the mean of the middle two.
#pragma once

#include <vector>

namespace v2v {

// q in [0, 1]; 0 for an empty sample. Non-finite values sort as std::sort leaves them.
double Quantile(std::vector<double> values, double q);
inline double Median(std::vector<double> values) { return Quantile(std::move(values), 0.5); }
// The arithmetic mean; 0 for an empty sample.
double Mean(const std::vector<double>& values);

}  // namespace v2v
