// One status enum for every kernel entry point. The binding maps each value to a
// Python exception (illustrator/errors.py); kernel code never throws.
#pragma once

namespace illustrator {

enum class Status : int {
  ok = 0,
  // The iteration cap ended the call before every interval converged; results found
  // so far are returned, the rest of the domain was not resolved.
  iteration_cap = 1,
  // NaN or infinite coefficients, non-positive weights, an empty interval.
  invalid_input = 2,
  // More control points than the fixed-size work arrays hold (kMaxDegree).
  degree_too_high = 3,
  // Every coefficient is zero: every parameter is a root, no finite answer exists.
  zero_polynomial = 4,
};

// The worse of two statuses, so a batch reports the first failure that matters.
constexpr Status worse(Status a, Status b) {
  return static_cast<int>(a) >= static_cast<int>(b) ? a : b;
}

}  // namespace illustrator
