#include "core/radiosity/gauss_legendre.h"

#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include "core/util/error.h"

namespace illum {
namespace {

struct Tables {
  // Rule n occupies [n(n-1)/2, n(n+1)/2) of both arrays.
  std::array<double, kMaxGaussLegendreOrder*(kMaxGaussLegendreOrder + 1) / 2> nodes{}, weights{};

  Tables() {
    for (int n = 1; n <= kMaxGaussLegendreOrder; ++n) {
      const int base = n * (n - 1) / 2;
      for (int i = 0; i < n; ++i) {
        // Root i of P_n on [-1, 1], starting from Tricomi's approximation
        // cos(pi (i + 3/4) / (n + 1/2)), refined by Newton's method on the
        // three-term recurrence (k+1) P_{k+1} = (2k+1) x P_k - k P_{k-1}.
        double x = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5));
        double dp = 1.0;
        for (int iter = 0; iter < 100; ++iter) {
          double p0 = 1.0, p1 = x;
          for (int k = 1; k < n; ++k) {
            const double p2 = ((2.0 * k + 1.0) * x * p1 - k * p0) / (k + 1.0);
            p0 = p1;
            p1 = p2;
          }
          // P_n' = n (x P_n - P_{n-1}) / (x^2 - 1)
          dp = n * (x * p1 - p0) / (x * x - 1.0);
          const double step = p1 / dp;
          x -= step;
          if (std::abs(step) < 1e-16) break;
        }
        // Weight on [-1, 1]: 2 / ((1 - x^2) P_n'(x)^2); halved for [0, 1].
        const double w = 2.0 / ((1.0 - x * x) * dp * dp);
        // cos() runs from +1 down, so store mirrored to make nodes increase.
        nodes[base + i] = 0.5 * (1.0 - x);
        weights[base + i] = 0.5 * w;
      }
    }
  }
};

const Tables& tables() {
  static const Tables t;
  return t;
}

}  // namespace

GaussLegendreRule gauss_legendre(int n) {
  if (n < 1 || n > kMaxGaussLegendreOrder)
    throw Error(Status::invalid_argument, "gauss_legendre",
                "order " + std::to_string(n) + " is outside [1, " +
                    std::to_string(kMaxGaussLegendreOrder) + "]");
  const Tables& t = tables();
  const std::size_t base = static_cast<std::size_t>(n) * (n - 1) / 2;
  return {std::span<const double>(t.nodes.data() + base, n),
          std::span<const double>(t.weights.data() + base, n)};
}

}  // namespace illum
