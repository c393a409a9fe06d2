// The Halton low-discrepancy sequence in the unit cube (bases 2, 3, 5, ...): deterministic start points
// and candidate sets for the optimiser wrapper, the Gaussian-process fit and the surrogate.
#pragma once

#include <cstddef>

namespace calib {

// The index-th element (index >= 1) of the van der Corput sequence in `base`.
inline double halton(int index, int base) {
  double f = 1.0, r = 0.0;
  for (int i = index; i > 0; i /= base) {
    f /= base;
    r += f * (i % base);
  }
  return r;
}

// Coordinate k of the index-th Halton point (the k-th prime as base, cycling after 14 dimensions).
inline double halton_coordinate(int index, std::size_t k) {
  constexpr int kPrimes[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43};
  return halton(index, kPrimes[k % 14]);
}

}  // namespace calib
