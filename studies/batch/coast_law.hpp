#pragma once
// The `law = "coast"` of a batch case (studies/batch/batch_file.hpp): a guidance law in the sense
// of core/guidance/guidance.hpp that never thrusts and never converges, so that a coasting case
// flies the same GuidedSystem, schemes and batch engine as the guided ones and ends at its time
// limit (or its altitude floor). Its coasting switch is a constant -1: the lane's law mode is off
// from the start and, having no zero crossing, never toggles (no event, no chatter).
#include "core/guidance/guidance.hpp"

namespace lotus::studies {

struct CoastLaw {
  double mu_km3_s2 = 1.0;

  double mu() const { return mu_km3_s2; }

  template <class T>
  GuidanceCommand<T> command(const CartesianState<T>&, const T&, const T&) const {
    return {{T(0.0), T(1.0), T(0.0)}, T(-1.0)};
  }
  template <class T>
  Vec3<T> direction(const CartesianState<T>&, const T&, const T&) const {
    return {T(0.0), T(1.0), T(0.0)};
  }
  /// Always > 0: a coast has no target.
  template <class T>
  T convergence(const CartesianState<T>&) const {
    return T(1.0);
  }
};

}  // namespace lotus::studies
