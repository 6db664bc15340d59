#include "core/propagation/propagate.hpp"

#include <string>

#include "core/errors/input_error.hpp"
#include "core/integrators/rkn_engine.hpp"

namespace lotus {

Method parse_method(std::string_view name, std::string_view where) {
  if (name == "rk4") return Method::rk4;
  if (name == "dopri5") return Method::dopri5;
  if (name == "dop853") return Method::dop853;
  if (name == "dprkn12") return Method::dprkn12;
  throw InputError(std::string(where), "method", std::string(name), "must be one of rk4, dopri5, dop853, dprkn12");
}

std::string_view to_string(Method m) {
  switch (m) {
    case Method::rk4: return "rk4";
    case Method::dopri5: return "dopri5";
    case Method::dop853: return "dop853";
    case Method::dprkn12: return "dprkn12";
  }
  return "unknown";
}

namespace {
template <class Tab>
PropagationResult run(const OrbitSystem<double>& sys_in, const std::array<double, 7>& y0, double t0, double t1,
                      const ode::Settings& s, const StepObserver& on_step) {
  OrbitSystem<double> sys = sys_in;
  ode::engine_t<Tab, OrbitSystem<double>, double> eng(sys, s);
  eng.start(t0, y0, t1);
  if (on_step) {
    on_step(t0, y0);
    std::array<double, 7> y{};
    while (eng.any_active()) {  // what eng.run() does, one step at a time
      const long accepted = eng.steps();
      eng.step();
      if (eng.steps() == accepted) continue;
      for (int q = 0; q < 7; ++q) y[q] = eng.y()[q];
      on_step(eng.t(), y);
    }
  } else {
    eng.run();
  }
  PropagationResult r;
  for (int q = 0; q < 7; ++q) r.y[q] = eng.y()[q];
  r.t_s = eng.t();
  r.outcome = eng.outcome();
  r.steps = eng.steps();
  r.rejected = eng.rejected();
  r.fevals = eng.fevals();
  return r;
}
}  // namespace

PropagationResult propagate(const OrbitSystem<double>& sys, const std::array<double, 7>& y0, double t0_s, double t1_s,
                            Method method, const ode::Settings& settings) {
  return propagate(sys, y0, t0_s, t1_s, method, settings, StepObserver{});
}

PropagationResult propagate(const OrbitSystem<double>& sys, const std::array<double, 7>& y0, double t0_s, double t1_s,
                            Method method, const ode::Settings& settings, const StepObserver& on_step) {
  for (int q = 0; q < 7; ++q) require_finite("propagate", "initial state[" + std::to_string(q) + "]", y0[q]);
  require_positive("propagate", "initial mass_kg", y0[6]);
  require_finite("propagate", "t0_s", t0_s);
  require_finite("propagate", "t1_s", t1_s);
  switch (method) {
    case Method::rk4: return run<ode::Rk4>(sys, y0, t0_s, t1_s, settings, on_step);
    case Method::dopri5: return run<ode::Dopri5>(sys, y0, t0_s, t1_s, settings, on_step);
    case Method::dop853: return run<ode::Dop853>(sys, y0, t0_s, t1_s, settings, on_step);
    case Method::dprkn12: return run<ode::Dprkn12>(sys, y0, t0_s, t1_s, settings, on_step);
  }
  return {};
}

}  // namespace lotus
