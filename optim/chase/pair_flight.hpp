#pragma once
// Two bodies flown together in the nonlinear force model: the chaser and the debris of a
// rendezvous, each with its own ForceModel (their drag and SRP areas differ), integrated as one
// 14-dimensional System by the generic Runge-Kutta engine (DOP853 with dense output), so that the
// relative state is known at any time of a step to the integrator's order. Free flight only (no
// thrust): the chase's burns are impulses between flights.
//
// The System is a template on the lane type (batch first, DEVELOPERS.md): PairSystem<double>
// flies one pair, PairSystem<dvec> four; fly_pair below is the scalar driver the chase problem uses.
#include <functional>

#include "core/dynamics/orbit_system.hpp"
#include "core/elements/elements.hpp"
#include "core/frames/ric.hpp"
#include "core/integrators/rk_engine.hpp"

namespace lotus::optim {

template <class T>
struct PairSystem {
  using lane_type = T;
  static constexpr int dim = 14;  ///< chaser (x, y, z, vx, vy, vz, m), then the debris's
  static constexpr int n_events = 0;
  OrbitSystem<T> chaser, target;

  void rhs(const T& t, const ode::Vec<T, dim>& y, ode::Vec<T, dim>& dy) const {
    ode::Vec<T, 7> a, b, da, db;
    for (int q = 0; q < 7; ++q) {
      a[q] = y[q];
      b[q] = y[q + 7];
    }
    chaser.rhs(t, a, da);
    target.rhs(t, b, db);
    for (int q = 0; q < 7; ++q) {
      dy[q] = da[q];
      dy[q + 7] = db[q];
    }
  }
  void on_start(const mask_t<T>& m, const T& t, const ode::Vec<T, dim>& y) {
    ode::Vec<T, 7> a, b;
    for (int q = 0; q < 7; ++q) {
      a[q] = y[q];
      b[q] = y[q + 7];
    }
    chaser.on_start(m, t, a);
    target.on_start(m, t, b);
  }
  void events(const T&, const ode::Vec<T, dim>&, ode::Vec<T, 1>&) const {}
  ode::EventSpec event_spec(int) const { return {}; }
  void on_event(int, const mask_t<T>&, const T&, ode::Vec<T, dim>&) {}
};

/// One body's state for the pair flight.
struct PairBody {
  CartesianState<double> s{};
  double mass_kg = 0.0;
};

/// Chaser and debris at time t_s (s from the force models' epoch).
struct PairState {
  double t_s = 0.0;
  PairBody chaser, target;
};

/// How the pair is flown: each body's forces, the epoch (TT s past J2000) and DOP853's settings.
struct PairFlight {
  ForceModel chaser_forces{}, target_forces{};
  double epoch_tt_s = 0.0;
  ode::Settings settings{};
};

/// The chaser relative to the debris in the debris's rotating RIC frame, in metres and m/s
/// (core/frames/ric.hpp relative_ric, Schaub & Junkins sec. 14.1).
RelativeState<double> relative_m(const PairState& s);

/// Called at each sample time of a flight with the relative state (m, m/s).
using RelativeSink = std::function<void(double t_s, const RelativeState<double>& rel_m)>;

/// Free flight of the pair to t_end_s (> s.t_s). When sample_s > 0 and `sink` is set, `sink` is
/// called at s.t_s + k sample_s (k = 0, 1, ...; and at t_end_s) from the dense output. Throws
/// std::runtime_error when the flight ends early (step limit, non-finite state).
PairState fly_pair(const PairFlight& flight, const PairState& s, double t_end_s, double sample_s = 0.0,
                   const RelativeSink& sink = {});

}  // namespace lotus::optim
