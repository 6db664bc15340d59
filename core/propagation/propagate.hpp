#pragma once
// One trajectory, one call: the integrator chosen at run time. (The batch engine flies many at
// once with the same templated system and engine.)
#include <array>
#include <functional>
#include <string_view>

#include "core/dynamics/orbit_system.hpp"
#include "core/integrators/rk_engine.hpp"

namespace lotus {

/// dprkn12: the Runge-Kutta-Nystrom 12(10) pair (core/integrators/rkn_engine.hpp), for force
/// models that do not depend on the velocity (no drag, no thrust: an InputError otherwise); at
/// equal error it takes ~4x fewer steps than dop853 on LEO orbits (results/bench/README.md).
enum class Method { rk4, dopri5, dop853, dprkn12 };

/// "rk4", "dopri5", "dop853" or "dprkn12"; anything else is an InputError naming the field `where`.
Method parse_method(std::string_view name, std::string_view where = "integrator");
std::string_view to_string(Method m);

struct PropagationResult {
  std::array<double, 7> y{};  ///< final (x, y, z km, vx, vy, vz km/s, m kg)
  double t_s = 0.0;           ///< final time (s from epoch)
  Outcome outcome = Outcome::running;
  long steps = 0, rejected = 0, fevals = 0;
};

/// Propagates y0 from t0_s to t1_s (either direction) under `sys`.
PropagationResult propagate(const OrbitSystem<double>& sys, const std::array<double, 7>& y0, double t0_s, double t1_s,
                            Method method, const ode::Settings& settings);

/// Called with the start and then after every accepted step: time (s from the epoch) and state.
using StepObserver = std::function<void(double t_s, const std::array<double, 7>& y)>;
/// The same, telling `on_step` each accepted step; the steps are those of the call above (the
/// observer only looks), so the result is the same bit for bit.
PropagationResult propagate(const OrbitSystem<double>& sys, const std::array<double, 7>& y0, double t0_s, double t1_s,
                            Method method, const ode::Settings& settings, const StepObserver& on_step);

}  // namespace lotus
