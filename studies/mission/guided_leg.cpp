#include "studies/mission/guided_leg.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "core/constants/constants.hpp"
#include "core/dynamics/guided_system.hpp"
#include "core/errors/input_error.hpp"
#include "core/frames/ric.hpp"
#include "core/guidance/arc_burn.hpp"
#include "core/guidance/dag.hpp"
#include "core/guidance/mean_convergence.hpp"
#include "core/guidance/qlaw.hpp"
#include "core/integrators/rk_engine.hpp"
#include "core/maneuvers/impulsive.hpp"
#include "studies/legs/leg_laws.hpp"
#include "studies/mission/flight.hpp"

namespace lotus::studies {

namespace {
constexpr const char* kWhere = "fly_transfer_leg";
using Y = std::array<double, 7>;

Y y_of(const CartesianState<double>& s, double m) {
  return {s.r_km.x, s.r_km.y, s.r_km.z, s.v_km_s.x, s.v_km_s.y, s.v_km_s.z, m};
}
CartesianState<double> state_of(const Y& y) { return {{y[0], y[1], y[2]}, {y[3], y[4], y[5]}}; }

/// The global sample grid: t = k dt from the epoch, k = next, next + 1, ...
struct Grid {
  double dt;
  long next;
  std::vector<HistoryRow>* rows;
  double t() const { return static_cast<double>(next) * dt; }
};

struct Span {
  double t0, t1;
};

struct FlightEnd {
  Outcome outcome = Outcome::running;
  double t_s = 0.0;
  Y y{};
  std::vector<Span> thrust;  ///< intervals of thrust (throttle 1)
  long steps = 0;
};

HistoryRow row_of(const GuidedSample& g) {
  HistoryRow r;
  r.t_s = g.t_s;
  r.chaser = g.state;
  r.chaser_elements = g.elements;
  r.mass_kg = g.mass_kg;
  r.alpha_rad = g.alpha_rad;
  r.beta_rad = g.beta_rad;
  r.throttle = g.throttle;
  return r;
}

/// Flies `sys` from (t0, y0) to t_end or its terminal event, sampling on the grid (dense output,
/// with the modes in force during each step) and recording the thrust intervals.
template <class Law>
FlightEnd fly(GuidedSystem<double, Law>& sys, double t0, const Y& y0, double t_end, Grid& grid,
              const ode::Settings& settings) {
  using Sys = GuidedSystem<double, Law>;
  ode::Engine<ode::Dop853, Sys, double> eng(sys, settings);
  eng.start(t0, y0, t_end);
  FlightEnd out;
  while (grid.t() < t0) ++grid.next;
  if (grid.t() == t0) {
    grid.rows->push_back(row_of(sys.sample(t0, eng.y())));
    ++grid.next;
  }
  double t_on = t0;
  bool on = sys.throttle() > 0.5;
  while (eng.any_active()) {
    const double law_on = sys.law_on, sun_on = sys.sun_on, duty_on = sys.duty_on;
    const long accepted = eng.steps();
    eng.step();
    if (eng.steps() == accepted) continue;
    const double ts = eng.last_step_start(), h = eng.last_step_size(), t1 = eng.t();
    if (grid.t() <= t1) {
      // The samples inside the step see the modes of the step (a restart switches them at its end).
      const double l1 = sys.law_on, s1 = sys.sun_on, d1 = sys.duty_on;
      sys.law_on = law_on;
      sys.sun_on = sun_on;
      sys.duty_on = duty_on;
      const auto& dense = eng.dense();
      for (; grid.t() <= t1; ++grid.next)
        grid.rows->push_back(row_of(sys.sample(grid.t(), dense.eval((grid.t() - ts) / h))));
      sys.law_on = l1;
      sys.sun_on = s1;
      sys.duty_on = d1;
    }
    const bool now_on = sys.throttle() > 0.5;
    if (now_on != on) {
      if (now_on) {
        t_on = t1;
      } else {
        out.thrust.push_back({t_on, t1});
      }
      on = now_on;
    }
  }
  out.outcome = eng.outcome();
  out.t_s = eng.t();
  for (int q = 0; q < 7; ++q) out.y[q] = eng.y()[q];
  if (on && out.t_s > t_on) out.thrust.push_back({t_on, out.t_s});
  out.steps = eng.steps();
  return out;
}

template <class Law>
void set_up(GuidedSystem<double, Law>& sys, const ForceModel& forces, double epoch_tt_s, const ThrusterSpec& th,
            double t0) {
  sys.forces = forces;
  sys.epoch_tt_s = epoch_tt_s;
  sys.thrust_n = th.thrust_n;
  sys.mdot_kg_s = th.thrust_n / (th.isp_s * g0_m_s2);
  sys.coasting = true;
  if (th.duty_on_s > 0.0 && th.duty_off_s > 0.0) sys.duty = {th.duty_on_s, th.duty_off_s, t0};
}

double thrust_time(const std::vector<Span>& s) {
  double t = 0.0;
  for (const Span& x : s) t += x.t1 - x.t0;
  return t;
}

std::string elements_text(const Keplerian<double>& k) {
  return fmt::format("a {:.3f} km, e {:.5f}, i {:.4f} deg", k.a_km, k.e, k.i * deg_per_rad);
}

/// Osculating elements averaged over one revolution of free flight under the leg's forces (64
/// samples evenly spaced in time): removes the short-period terms (J2: +-9 km in a on the mission
/// orbit), so that orbits met at different places of their revolution compare fairly. Also the
/// half-ranges of the osculating a and e over that revolution (the natural oscillation).
struct MeanOrbit {
  double a_km = 0.0;
  Vec3<double> e_vec{}, h_hat{};
  double e = 0.0, i = 0.0;
  double a_half_range_km = 0.0, e_half_range = 0.0, i_half_range = 0.0;
};
MeanOrbit mean_orbit(const FlightContext& ctx, const ForceModel& fm, const Body& b, double mu) {
  const double a0 = cartesian_to_keplerian(b.s, mu).a_km;
  const double period = two_pi * std::sqrt(a0 * a0 * a0 / mu);
  MeanOrbit m;
  int n = 0;
  double a_lo = 1e300, a_hi = -1e300, e_lo = 1e300, e_hi = -1e300, i_lo = 1e300, i_hi = -1e300;
  const SampleSink sink = [&](const Body& x) {
    const Vec3<double> h = cross(x.s.r_km, x.s.v_km_s);
    const Vec3<double> ev = cross(x.s.v_km_s, h) * (1.0 / mu) - x.s.r_km / norm(x.s.r_km);
    const Keplerian<double> k = cartesian_to_keplerian(x.s, mu);
    const double a = k.a_km, e = norm(ev);
    m.a_km += a;
    m.e_vec += ev;
    m.h_hat += unit(h);
    a_lo = std::min(a_lo, a), a_hi = std::max(a_hi, a), e_lo = std::min(e_lo, e), e_hi = std::max(e_hi, e);
    i_lo = std::min(i_lo, k.i), i_hi = std::max(i_hi, k.i);
    ++n;
  };
  coast(ctx, fm, b, b.t_s + period * (1.0 - 1e-9), sink, period / 64.0);
  if (n == 0) sink(b);
  m.a_km /= n;
  m.e_vec = m.e_vec * (1.0 / n);
  m.h_hat = unit(m.h_hat);
  m.e = norm(m.e_vec);
  m.i = std::atan2(std::hypot(m.h_hat.x, m.h_hat.y), m.h_hat.z);
  m.a_half_range_km = 0.5 * (a_hi - a_lo);
  m.e_half_range = 0.5 * (e_hi - e_lo);
  m.i_half_range = 0.5 * (i_hi - i_lo);
  return m;
}

/// The least impulsive delta-v [m/s] that would remove the differences of (a, e, i) between an
/// orbit and the target, to first order on a near-circular orbit at speed v: in-plane
/// (v/2) max(|da|/a, |de|) (two tangential burns; |de| is a lower bound of the e-vector change),
/// out-of-plane v |di| (the RAAN is free), combined as sqrt(in^2 + out^2) (Minkowski: burns can
/// do both at once, so this is a lower bound).
double residual_dv_m_s(const MeanOrbit& k, const Keplerian<double>& t, double mu) {
  const double v = std::sqrt(mu / t.a_km) * 1e3;
  const double in = 0.5 * v * std::max(std::abs(k.a_km - t.a_km) / t.a_km, std::abs(k.e - t.e));
  const double out = v * std::abs(k.i - t.i);
  return std::hypot(in, out);
}

/// The same between two orbits at the same time (the finite-burn orbit and the impulsive plan's),
/// with the whole e vector and the whole plane: in-plane (v/2) max(|da|/a, |de_vec|), plane
/// 2 v sin(theta/2) (theta between the orbit normals).
struct Correction {
  double dv_m_s, in_m_s, plane_m_s, da_km, de, theta_rad;
};
Correction correction(const MeanOrbit& from, const MeanOrbit& to, double mu) {
  Correction c;
  c.da_km = from.a_km - to.a_km;
  c.de = norm(from.e_vec - to.e_vec);
  c.theta_rad = std::atan2(norm(cross(from.h_hat, to.h_hat)), dot(from.h_hat, to.h_hat));
  const double v = std::sqrt(mu / to.a_km) * 1e3;
  c.in_m_s = 0.5 * v * std::max(std::abs(c.da_km) / to.a_km, c.de);
  c.plane_m_s = 2.0 * v * std::sin(0.5 * c.theta_rad);
  c.dv_m_s = std::hypot(c.in_m_s, c.plane_m_s);
  return c;
}

/// Secular J2 rate of the RAAN [rad/s] of the first-order mean orbit of s: -3/2 n J2 (Re/p)^2 cos i
/// (the secular J2 nodal rate: Brouwer 1959; Vallado, 4th ed., ch. 9), with the mean a, e, i.
double node_rate_j2(const CartesianState<double>& s, double mu, double re_km, double j2) {
  const MeanElementsJ2<double> m = mean_aei_j2(s, mu, re_km, j2);
  return j2_node_rate_rad_s(mu, re_km, j2, m.a_km, m.e, m.i_rad);
}

/// One impulse of the plan, located on the impulsive reference flight.
struct Replacement {
  std::string label;
  double t_imp_s;    ///< the impulse's time
  double u_rad;      ///< its argument of latitude
  Vec3<double> dir;  ///< unit direction in the burn's middle RIC frame
  double dv_m_s;
  bool alternate;  ///< plane-change burn: node arcs
};

void fill_common(PhaseResult& r, const LegStart& start, const FlightEnd& f, double mu, double c_m_s) {
  r.t_start_s = start.t_s;
  r.t_end_s = f.t_s;
  r.mass_end_kg = f.y[6];
  r.propellant_kg = start.mass_kg - f.y[6];
  r.dv_m_s = c_m_s * std::log(start.mass_kg / f.y[6]);
  r.final_state = state_of(f.y);
  r.final_elements = cartesian_to_keplerian(r.final_state, mu);
}

}  // namespace

ode::Settings leg_integrator_settings(const LegTolerances& tol) {
  ode::Settings st;
  st.rtol = tol.rtol;
  st.atol = tol.atol;
  // A leg that converges takes ~1,300 steps (DAG and Q-law on the mission leg); one that cannot
  // (osculating tolerances below the forces' short-period oscillation) chatters at ~10 steps a
  // minute: 500,000 steps (~2 s) end it with Outcome::step_limit instead of minutes.
  st.max_steps = 500'000;
  st.validate("leg integrator settings (propagator.rtol, propagator.atol)");
  return st;
}

LegTolerances leg_tolerances(const PropagatorSpec& p) { return {p.rtol, p.atol}; }

LegOutput fly_transfer_leg(const std::string& method, const PhaseSpec& phase, const ForceModel& forces,
                           double epoch_tt_s, const ThrusterSpec& thruster, const LegStart& start,
                           const Keplerian<double>& target, const std::vector<BurnRecord>& plan, double sample_s,
                           double finite_half_arc_deg, double target_raan_rate_rad_s, const LegTolerances& tol) {
  const auto leg_settings = [&tol] { return leg_integrator_settings(tol); };
  // ---- input ----
  if (!is_leg_law(method) && method != "finite-burn")
    throw InputError(kWhere, "method", method, "must be dag | qlaw | qlaw-keplerian | kluever | finite-burn");
  require_positive(kWhere, "sample_s", sample_s);
  require_positive(kWhere, "thruster.thrust_n", thruster.thrust_n);
  require_positive(kWhere, "thruster.isp_s", thruster.isp_s);
  require_positive(kWhere, "start.mass_kg", start.mass_kg);
  require_finite(kWhere, "start.t_s", start.t_s);
  require_finite(kWhere, "epoch_tt_s", epoch_tt_s);
  validate_state(std::string(kWhere) + ": start.state", start.state);
  forces.validate(kWhere);
  require_positive(kWhere, "target.a_km", target.a_km);
  require_in_range(kWhere, "target.e", target.e, 0.0, 1.0 - 1e-6, "must lie in [0, 1)");
  require_in_range(kWhere, "target.i", target.i, 0.0, pi, "must lie in [0, pi] rad");
  require_finite(kWhere, "target.raan", target.raan);
  const LawSpec& law = phase.law;
  require_positive(kWhere, "law.max_duration_s", law.max_duration_s);

  const double mu = forces.gravity.model.mu_km3_s2;
  const double c_m_s = thruster.isp_s * g0_m_s2;
  const double mdot = thruster.thrust_n / c_m_s;
  const double t_end = start.t_s + law.max_duration_s;
  const Keplerian<double> k0 = cartesian_to_keplerian(start.state, mu);

  LegOutput out;
  PhaseResult& r = out.result;
  r.name = phase.name;
  r.kind = phase.kind;
  r.method = method;
  r.t_start_s = start.t_s;
  Grid grid{sample_s, static_cast<long>(std::ceil(start.t_s / sample_s)) - 1, &out.history};
  const Y y0 = y_of(start.state, start.mass_kg);

  if (is_leg_law(method)) {
    // The law spec (the phase's [phase.law.<law>] table or its shorthand, leg_laws.hpp), chosen
    // once by the method's name; from here on the variant says which law flies.
    const LawSettings spec = leg_law_settings(law, method);
    const bool is_dag = std::holds_alternative<DagSpec>(spec);
    const bool is_qlaw = std::holds_alternative<QLawSpec>(spec);
    const bool holds_raan = is_qlaw || std::holds_alternative<QLawKeplerianSpec>(spec);
    require_positive(kWhere, "law.a_tol_km", law.a_tol_km);
    require_positive(kWhere, "law.e_tol", law.e_tol);
    require_positive(kWhere, "law.i_tol_deg", law.i_tol_deg);
    const double i_tol = law.i_tol_deg * rad_per_deg;
    // Under J2 (zonal n_max >= 2, or a full field of degree >= 2) the laws steer on the first-order
    // J2 mean orbit (MeanSteering) and the stop tests its a, e, i (MeanConvergence; both in
    // core/guidance/mean_convergence.hpp; J2 and Re of forces.gravity.model, which the presets keep
    // equal to the field's model): see guided_leg.hpp.
    const bool mean_stop = forces.field ? forces.field->gravity->degree() >= 2 : forces.gravity.n_max >= 2;
    const double j2 = forces.gravity.model.j[2], re_km = forces.gravity.model.re_km;
    const bool moving = std::isfinite(target_raan_rate_rad_s);
    // One flight of the law. raan_on: the RAAN is also targeted (DAG raan element) and tested at
    // the stop (mean RAAN under J2, osculating otherwise), at raan_t, with the i tolerance; the
    // Q-law steers towards the plane at raan_t in any case. raan_on = false, raan_t = target.raan:
    // the leg as without the moving node (bit for bit).
    const auto flight = [&](double raan_t, bool raan_on, std::vector<HistoryRow>& hist) -> FlightEnd {
      Grid g{sample_s, static_cast<long>(std::ceil(start.t_s / sample_s)) - 1, &hist};
      // The law object (leg_laws.hpp with_leg_law): under J2 the mean steering and stop; without
      // J2 the DAG and Kluever with their own stop, the Q-laws inside LegStop.
      // With raan_on the DAG also targets the RAAN, with the efficiency-weighted blend (leg_laws.hpp
      // aim_law). Why: with i and RAAN both targeted the published blend's out-of-plane part is
      // R_i sgn(cos u) + R_RAAN sgn(sin u): it jumps at four points of each revolution and,
      // measured on the mission leg under J2, chattered to the step limit (288,000 steps,
      // 1.12 d). The efficiency-weighted blend makes it R_i cos u + R_RAAN sin u (eta_i =
      // |cos u|, eta_RAAN = |sin u| near a circle): continuous, the thrust of a plane rotation
      // about the combined node line (dag.hpp, DagBlend). Measured (J2, mission leg)
      // with that blend alone: flight 2 (RAAN 142.2131 deg) chattered to the step limit at 1.823 d,
      // 782.57 m/s, mean i 0.019 deg short, plane angle 0.0189 deg (hold_band 0.5 and 2 the same).
      // Cause: a, e converged, the command is pure cross-track, +-C with the sign of
      // R_i cos u + R_RAAN sin u; the thrust turns the plane error and so moves that zero, and
      // once the plane error is below (f / v) / n (0.03 deg here) the zero attracts from both
      // sides: a sliding mode (beta flipping every step) that rotates the error with u at constant
      // size. Fix: coast where the blend efficiency is below kBlendEtaMin (DagParams::
      // blend_eta_min). Measured: 3 re-flights, stop settled, 1.973 d, 689.84 m/s, 1,388 steps,
      // plane angle 0.0134 deg (0.5: 644.21 m/s, 2.243 d; 0.7: 630.51 m/s, 2.920 d: more coasting,
      // less delta-v, later).
      const LegAim aim{mu, k0, target, raan_t, raan_on};
      FlightEnd end;
      with_leg_law(spec, LegForm{mean_stop, re_km, j2}, [&](auto make) {
        auto flown = make(aim_law(spec, aim), law, aim);
        GuidedSystem<double, decltype(flown)> sys;
        set_up(sys, forces, epoch_tt_s, thruster, start.t_s);
        sys.law = std::move(flown);
        sys.dry_mass_kg = 1e-3 * start.mass_kg;
        end = fly(sys, start.t_s, y0, t_end, g, leg_settings());
      });
      return end;
    };
    if (is_qlaw && !(target.i < pi - 1e-3))
      throw InputError(kWhere, "target.i", to_text(target.i),
                       "must be < pi - 1e-3 rad for the qlaw (prograde equinoctial elements, singular at 180 deg)");
    if (moving && is_dag && std::sin(target.i) <= std::sin(std::min(i_tol, 0.5 * pi)))
      throw InputError(kWhere, "target_raan_rate_rad_s", to_text(target_raan_rate_rad_s),
                       "needs a non-equatorial target (its RAAN is undefined): leave it NaN");
    // Fixed-point iteration on the arrival time (moving node): flight 0 as without it; then the
    // RAAN targeted at raan(t_guess) = target.raan + rate (t_guess - t_start), t_guess the stop of
    // the previous flight, until the stop moves by < 60 s (at most kMaxIter re-flights).
    constexpr int kMaxIter = 6;
    constexpr double kStopTolS = 60.0;
    FlightEnd f = flight(target.raan, false, out.history);
    double raan_used = target.raan;
    int iterations = 0;
    bool settled = !moving;
    std::string iter_text;
    if (moving) {
      iter_text = fmt::format("flight 0 (RAAN {}) stop {:.1f} s", holds_raan ? "held" : "free", f.t_s);
      for (int k = 1; k <= kMaxIter && f.outcome == Outcome::converged; ++k) {
        const double t_guess = f.t_s;
        raan_used = target.raan + target_raan_rate_rad_s * (t_guess - start.t_s);
        std::vector<HistoryRow> hist;
        f = flight(raan_used, true, hist);
        out.history = std::move(hist);
        iterations = k;
        iter_text += fmt::format("; {}: RAAN {:.4f} deg -> stop {:.1f} s ({:+.1f} s)", k, raan_used * deg_per_rad,
                                 f.t_s, f.t_s - t_guess);
        if (std::abs(f.t_s - t_guess) < kStopTolS) {
          settled = true;
          break;
        }
      }
    }
    if (holds_raan) {
      const Keplerian<double> kf = cartesian_to_keplerian(state_of(f.y), mu);
      r.notes.push_back(fmt::format(
          "Q-law steers towards the target plane at RAAN {:.3f} deg (holds it); RAAN at the "
          "stop {:.3f} deg ({:+.4f} deg)",
          raan_used * deg_per_rad, kf.raan * deg_per_rad, elements_detail::wrap_pi(kf.raan - raan_used) * deg_per_rad));
      if (mean_stop) {
        const double drift = 0.5 *
                             (node_rate_j2(start.state, mu, re_km, j2) + node_rate_j2(state_of(f.y), mu, re_km, j2)) *
                             (f.t_s - start.t_s);
        r.notes.push_back(fmt::format(
            "J2 secular node drift over the leg ~{:+.3f} deg (mean orbits at the start and the "
            "stop): holding the RAAN, the Q-law cancels it by thrust, an extra plane "
            "rotation of ~{:.3f} deg besides the {:.3f} deg of inclination (the DAG leaves "
            "the RAAN free)",
            drift * deg_per_rad,
            std::abs(std::sin(target.i) * (drift - elements_detail::wrap_pi(kf.raan - k0.raan))) * deg_per_rad,
            std::abs(target.i - k0.i) * deg_per_rad));
      }
    }
    if (moving) {
      // The debris's plane at the stop (its node moved at the rate) against the chaser's (mean
      // plane under J2, osculating otherwise), and the impulsive plane change 2 v sin(theta/2).
      const CartesianState<double> sf = state_of(f.y);
      const CartesianState<double> sp = mean_stop ? mean_state_j2(sf, mu, re_km, j2) : sf;
      const Vec3<double> hc = unit(cross(sp.r_km, sp.v_km_s));
      const double node = target.raan + target_raan_rate_rad_s * (f.t_s - start.t_s);
      const Vec3<double> hd{std::sin(target.i) * std::sin(node), -std::sin(target.i) * std::cos(node),
                            std::cos(target.i)};
      const double theta = std::atan2(norm(cross(hc, hd)), dot(hc, hd));
      const double v = std::sqrt(mu / target.a_km) * 1e3;
      r.notes.push_back(fmt::format(
          "moving target node ({:+.4f} deg/day from {:.3f} deg): {} after {} re-flight(s), RAAN targeted {:.4f} deg "
          "(tolerance {:g} deg), debris node at the stop {:.4f} deg; plane angle to the debris's plane at the stop "
          "{:.5f} deg ({} plane; impulsive fix {:.2f} m/s). Iterations: {}",
          target_raan_rate_rad_s * 86400.0 * deg_per_rad, target.raan * deg_per_rad,
          settled ? "stop time settled (< 60 s)" : "stop time NOT settled", iterations, raan_used * deg_per_rad,
          law.i_tol_deg, node * deg_per_rad, theta * deg_per_rad, mean_stop ? "mean" : "osculating",
          2.0 * v * std::sin(0.5 * theta), iter_text));
    }
    fill_common(r, start, f, mu, c_m_s);
    r.outcome = f.outcome == Outcome::converged ? "completed" : std::string(to_string(f.outcome));
    BurnRecord b;
    b.label = "low-thrust arc";
    b.t_s = start.t_s;
    b.dv_m_s = r.dv_m_s;
    b.propellant_kg = r.propellant_kg;
    b.burn_s = r.propellant_kg / mdot;
    r.burns.push_back(b);
    const double di = std::abs(target.i - k0.i);
    const double edel = edelbaum_dv(mu, k0.a_km, target.a_km, di) * 1e3;
    const double imp = hohmann_plane_change_optimal(mu, k0.a_km, target.a_km, di).total_km_s() * 1e3;
    const double days = (f.t_s - start.t_s) / 86400.0;
    r.notes.push_back(
        fmt::format("{} after {:.3f} d ({:.0f} s of thrust, {} steps); dv {:.2f} m/s; Edelbaum bound "
                    "{:.2f} m/s; impulsive {:.2f} m/s (Hohmann, optimal plane-change split)",
                    f.outcome == Outcome::converged ? "converged" : std::string(to_string(f.outcome)), days,
                    thrust_time(f.thrust), f.steps, r.dv_m_s, edel, imp));
    r.notes.push_back(fmt::format("final {} against the target a {:.3f} km, e {:.5f}, i {:.4f} deg",
                                  elements_text(r.final_elements), target.a_km, target.e, target.i * deg_per_rad));
    if (mean_stop) {
      const MeanElementsJ2<double> mean_end = mean_aei_j2(r.final_state, mu, re_km, j2);
      r.notes.push_back(fmt::format(
          "stop on first-order J2 mean elements (Brouwer-Lyddane short-period terms removed, "
          "core/elements/mean_elements.hpp; J2 {:.6e}, Re {:.4f} km), and the law steers on the mean orbit "
          "(MeanSteering): the osculating elements swing by more than the tolerances under J2. Final mean a "
          "{:.3f} km, e {:.5f}, i {:.4f} deg (tolerances {:g} km, {:g}, {:g} deg)",
          j2, re_km, mean_end.a_km, mean_end.e, mean_end.i_rad * deg_per_rad, law.a_tol_km, law.e_tol, law.i_tol_deg));
    }
    if (f.outcome != Outcome::converged) {
      // Why it may never converge: without J2 (mean_stop off) the laws steer on and stop at
      // osculating elements, whose natural short-period oscillation can exceed the tolerances;
      // then a, e, i are never all within them at once. (Under J2 the oscillation is printed for
      // reference: the mean stop does not depend on it.)
      FlightContext ctx;
      ctx.epoch_tt_s = epoch_tt_s;
      ctx.settings = leg_settings();
      const MeanOrbit m = mean_orbit(ctx, forces, {f.t_s, r.final_state, r.mass_end_kg}, mu);
      const bool beyond =
          !mean_stop && (m.a_half_range_km > law.a_tol_km || m.e_half_range > law.e_tol || m.i_half_range > i_tol);
      r.notes.push_back(fmt::format(
          "natural oscillation of the osculating elements over one revolution from the final "
          "state (no thrust): a +-{:.3f} km, e +-{:.2e}, i +-{:.4f} deg against the "
          "tolerances {:g} km, {:g}, {:g} deg{}",
          m.a_half_range_km, m.e_half_range, m.i_half_range * deg_per_rad, law.a_tol_km, law.e_tol, law.i_tol_deg,
          beyond ? ": a law on osculating elements cannot meet them under these forces "
                   "(wider tolerances or mean-element targets needed)"
                 : ""));
    }
    return out;
  }

  // ---- finite-burn ----
  if (plan.empty()) throw InputError(kWhere, "plan", "empty", "finite-burn needs the impulsive burns it replaces");
  require_in_range(kWhere, "finite_half_arc_deg", finite_half_arc_deg, 1e-6, 180.0, "must lie in (0, 180] deg");
  const double half = finite_half_arc_deg * rad_per_deg;
  std::vector<BurnRecord> burns = plan;
  std::stable_sort(burns.begin(), burns.end(), [](const BurnRecord& a, const BurnRecord& b) { return a.t_s < b.t_s; });

  // The impulsive reference: where each impulse was, and where the plan ends.
  FlightContext ctx;
  ctx.epoch_tt_s = epoch_tt_s;
  ctx.settings = leg_settings();
  Body ref{start.t_s, start.state, start.mass_kg};
  std::vector<Replacement> reps;
  double dv_plan = 0.0;
  for (std::size_t k = 0; k < burns.size(); ++k) {
    const BurnRecord& b = burns[k];
    const std::string field = "plan[" + std::to_string(k) + "]";
    require_in_range(kWhere, field + ".t_s", b.t_s, start.t_s - 1e-6, 1e300, "must not lie before the leg's start");
    const double mag = b.dv_m_s > 0.0 ? b.dv_m_s : norm(b.dv_ric_m_s);
    require_in_range(kWhere, field + ".dv_m_s", mag, 0.0, 1e6, "must be a finite delta-v >= 0");
    if (!(mag > 0.0)) continue;
    if (!(norm(b.dv_ric_m_s) > 0.0))
      throw InputError(kWhere, field + ".dv_ric_m_s", "(0, 0, 0)", "the direction of a burn with dv_m_s > 0");
    ref = coast_to(ctx, forces, ref, std::max(b.t_s, ref.t_s));
    const Vec3<double> dv_km_s =
        ric_to_inertial(ric_basis(ref.s.r_km, ref.s.v_km_s), unit(b.dv_ric_m_s)) * (mag * 1e-3);
    const Vec3<double> dir = unit(inertial_to_ric(ric_basis(ref.s.r_km, ref.s.v_km_s + 0.5 * dv_km_s), dv_km_s));
    const ArcPhase<double> ph = arc_phase(ref.s, ArcAbout::node, mu);
    // A pure plane change (in-plane part below 1 % in the middle frame; a rotation of v about r is
    // exactly cross-track there) flies alternate node arcs; a combined burn keeps one arc per
    // revolution, since its in-plane part on the opposite arc would undo its e change.
    const bool alt = std::hypot(dir.x, dir.y) < 0.01;
    if (alt && !(half < 0.5 * pi))
      throw InputError(kWhere, "finite_half_arc_deg", to_text(finite_half_arc_deg),
                       "must be < 90 deg: " + b.label + " is a plane change, flown on alternate node arcs");
    reps.push_back({b.label, b.t_s, std::atan2(ph.sin_phi, ph.cos_phi), dir, mag, alt});
    apply_impulse(ref, dv_km_s, c_m_s);
    dv_plan += mag;
  }
  if (reps.empty()) throw InputError(kWhere, "plan", "no burn with dv_m_s > 0", "finite-burn needs a burn to replace");
  const Keplerian<double> k_imp = cartesian_to_keplerian(ref.s, mu);

  double t = start.t_s;
  Y y = y0;
  Outcome stop = Outcome::propellant_exhausted;
  long steps = 0;
  int total_arcs = 0;
  for (const Replacement& rp : reps) {
    GuidedSystem<double, ArcBurn> sys;
    set_up(sys, forces, epoch_tt_s, thruster, start.t_s);
    sys.law = arc_burn_at_latitude(mu, rp.dir, rp.u_rad, half, rp.alternate);
    // The arc switch moves with the orbit, not with the thrust: no sliding, so a band far below
    // the guidance laws' 1e-3 (it shifts each arc edge by band / sin(half) rad).
    sys.coast_band = 1e-9;
    const double m_start = y[6];
    sys.dry_mass_kg = m_start * std::exp(-rp.dv_m_s / c_m_s);
    const CartesianState<double> s_start = state_of(y);
    const FlightEnd f = fly(sys, t, y, t_end, grid, leg_settings());
    steps += f.steps;
    const double burn_s = thrust_time(f.thrust);
    double centroid = t;
    if (burn_s > 0.0) {
      double acc = 0.0;
      for (const Span& s : f.thrust) acc += 0.5 * (s.t0 + s.t1) * (s.t1 - s.t0);
      centroid = acc / burn_s;
    }
    BurnRecord b;
    b.label = rp.label + " (finite)";
    b.t_s = centroid;
    b.dv_m_s = c_m_s * std::log(m_start / f.y[6]);
    b.dv_ric_m_s = rp.dir * b.dv_m_s;
    b.dv_vnc_m_s = to_vnc(s_start, ric_to_inertial(ric_basis(s_start.r_km, s_start.v_km_s), b.dv_ric_m_s));
    b.propellant_kg = m_start - f.y[6];
    b.burn_s = b.propellant_kg / mdot;
    r.burns.push_back(b);
    const int arcs = static_cast<int>(f.thrust.size());
    total_arcs += arcs;
    r.notes.push_back(fmt::format(
        "{}: {:.3f} of {:.3f} m/s in {} arcs of +-{:g} deg about u = {:.2f} deg{} "
        "(impulse at t = {:.1f} s), {:.0f} s of thrust over {:.2f} h, centred at t = {:.1f} s",
        b.label, b.dv_m_s, rp.dv_m_s, arcs, finite_half_arc_deg, std::fmod(rp.u_rad * deg_per_rad + 360.0, 360.0),
        rp.alternate ? " and u + 180 deg (node arcs, cross-track flipped)" : "", rp.t_imp_s, burn_s,
        (f.t_s - t) / 3600.0, centroid));
    t = f.t_s;
    y = f.y;
    if (f.outcome != Outcome::propellant_exhausted) {
      stop = f.outcome;
      break;
    }
  }
  FlightEnd fe;
  fe.t_s = t;
  fe.y = y;
  fill_common(r, start, fe, mu, c_m_s);
  r.outcome = stop == Outcome::propellant_exhausted ? "completed" : std::string(to_string(stop));
  // The impulsive plan's orbit at the same time (same forces, so natural drifts cancel), both
  // averaged over their next revolution.
  const Body ref_end = t > ref.t_s ? coast_to(ctx, forces, ref, t) : ref;
  const MeanOrbit m_fin = mean_orbit(ctx, forces, {t, r.final_state, r.mass_end_kg}, mu);
  const MeanOrbit m_imp = mean_orbit(ctx, forces, ref_end, mu);
  const Correction loss = correction(m_fin, m_imp, mu);
  const double res_fin = residual_dv_m_s(m_fin, target, mu), res_imp = residual_dv_m_s(m_imp, target, mu);
  r.notes.push_back(fmt::format(
      "{} after {:.3f} d ({} arcs, {} steps); dv {:.2f} m/s against the impulsive plan's "
      "{:.2f} m/s",
      stop == Outcome::propellant_exhausted ? "all impulses delivered" : "stopped: " + std::string(to_string(stop)),
      (t - start.t_s) / 86400.0, total_arcs, steps, r.dv_m_s, dv_plan));
  r.notes.push_back(fmt::format(
      "final {} against the target a {:.3f} km, e {:.5f}, i {:.4f} deg; the impulsive plan "
      "ends at {}",
      elements_text(r.final_elements), target.a_km, target.e, target.i * deg_per_rad, elements_text(k_imp)));
  r.notes.push_back(
      fmt::format("finite-burn losses: {:.2f} m/s against the impulsive plan (least impulsive dv from the "
                  "finite-burn orbit to the impulsive plan's at t = {:.0f} s, orbit-averaged, first "
                  "order: in-plane "
                  "{:.2f} m/s for da {:.3f} km, de {:.2e}; plane {:.2f} m/s for {:.4f} deg)",
                  loss.dv_m_s, t, loss.in_m_s, loss.da_km, loss.de, loss.plane_m_s, loss.theta_rad * deg_per_rad));
  r.notes.push_back(fmt::format(
      "least impulsive dv still needed to reach the target's a, e, i (orbit-averaged, first "
      "order): {:.2f} m/s after the finite burns (a {:.3f} km, e {:.5f}, i {:.4f} deg), "
      "{:.2f} m/s after the impulses (a {:.3f} km, e {:.5f}, i {:.4f} deg)",
      res_fin, m_fin.a_km, m_fin.e, m_fin.i * deg_per_rad, res_imp, m_imp.a_km, m_imp.e, m_imp.i * deg_per_rad));
  return out;
}

}  // namespace lotus::studies
