#pragma once
// Gauss–Legendre quadrature on [0, 1]: the outer integral of the form factor
// (issue 5, step 2). An n-point rule integrates polynomials of degree 2n - 1
// exactly (Abramowitz & Stegun 25.4.29, mapped from [-1, 1] to [0, 1]).
#include <span>

namespace illum {

// The largest supported order.
inline constexpr int kMaxGaussLegendreOrder = 32;

struct GaussLegendreRule {
  std::span<const double> nodes;    // in (0, 1), increasing
  std::span<const double> weights;  // positive, summing to 1
};

// The n-point rule, 1 <= n <= kMaxGaussLegendreOrder (throws Error otherwise).
// Computed once (Newton's method on the Legendre polynomial P_n) and shared;
// safe to call from any thread.
GaussLegendreRule gauss_legendre(int n);

}  // namespace illum
