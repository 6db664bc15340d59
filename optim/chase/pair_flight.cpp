#include "optim/chase/pair_flight.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace lotus::optim {

namespace {
using Sys = PairSystem<double>;
using Eng = ode::Engine<ode::Dop853, Sys, double>;

std::array<double, 14> y_of(const PairState& s) {
  const CartesianState<double>& c = s.chaser.s;
  const CartesianState<double>& t = s.target.s;
  return {c.r_km.x, c.r_km.y, c.r_km.z, c.v_km_s.x, c.v_km_s.y, c.v_km_s.z, s.chaser.mass_kg,
          t.r_km.x, t.r_km.y, t.r_km.z, t.v_km_s.x, t.v_km_s.y, t.v_km_s.z, s.target.mass_kg};
}

PairState state_of(double t, const ode::Vec<double, 14>& y) {
  PairState s;
  s.t_s = t;
  s.chaser = {{{y[0], y[1], y[2]}, {y[3], y[4], y[5]}}, y[6]};
  s.target = {{{y[7], y[8], y[9]}, {y[10], y[11], y[12]}}, y[13]};
  return s;
}
}  // namespace

RelativeState<double> relative_m(const PairState& s) {
  const RelativeState<double> r = relative_ric(s.target.s.r_km, s.target.s.v_km_s, s.chaser.s.r_km, s.chaser.s.v_km_s);
  return {r.pos_ric * 1e3, r.vel_ric * 1e3};
}

PairState fly_pair(const PairFlight& flight, const PairState& s, double t_end_s, double sample_s,
                   const RelativeSink& sink) {
  const bool sampling = sink && sample_s > 0.0;
  if (t_end_s <= s.t_s) {
    if (sampling) sink(s.t_s, relative_m(s));
    return s;
  }
  Sys sys;
  sys.chaser.forces = flight.chaser_forces;
  sys.target.forces = flight.target_forces;
  sys.chaser.epoch_tt_s = flight.epoch_tt_s;
  sys.target.epoch_tt_s = flight.epoch_tt_s;
  Eng eng(sys, flight.settings);
  eng.start(s.t_s, y_of(s), t_end_s);
  // Samples at s.t_s + k sample_s, counted by k (not accumulated) so that the grid is exact.
  long k = 0;
  auto next_t = [&] { return s.t_s + static_cast<double>(k) * sample_s; };
  if (sampling) {
    sink(s.t_s, relative_m(s));
    ++k;
  }
  while (eng.any_active()) {
    const long accepted = eng.steps();
    eng.step();
    if (eng.steps() == accepted) continue;
    if (sampling) {
      const double t0 = eng.last_step_start(), h = eng.last_step_size(), t1 = eng.t();
      const auto& dense = eng.dense();
      for (; next_t() <= t1 && next_t() < t_end_s; ++k)
        sink(next_t(), relative_m(state_of(next_t(), dense.eval((next_t() - t0) / h))));
    }
  }
  if (eng.outcome() != Outcome::time_limit)
    throw std::runtime_error("pair flight ended early: " + std::string(to_string(eng.outcome())));
  const PairState end = state_of(eng.t(), eng.y());
  if (sampling) sink(end.t_s, relative_m(end));
  return end;
}

}  // namespace lotus::optim
