#include "studies/mission/mission_runner.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>
#include <utility>
#include <numbers>
#include <stdexcept>

#include "core/constants/constants.hpp"
#include "core/errors/input_error.hpp"
#include "core/elements/mean_elements.hpp"
#include "core/maneuvers/impulsive.hpp"
#include "core/relative/cw.hpp"
#include "core/time/time.hpp"
#include "studies/forces/presets.hpp"
#include "studies/mission/flight.hpp"
#include "studies/mission/guided_leg.hpp"
#include "studies/mission/leg_setup.hpp"
#include "studies/mission/mission_checkpoint.hpp"

namespace lotus::studies {

namespace {

/// A phase that cannot go on (targeting that does not converge, a flight that ends early): the
/// sequence stops there with this reason, and everything before it is kept.
struct PhaseFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

double wrap_2pi(double x) {
  x = std::fmod(x, two_pi);
  return x < 0.0 ? x + two_pi : x;
}

struct Mission {
  const Scenario& sc;
  const RunOptions& opt;
  FlightContext fc;
  double mu = 0.0, re = 0.0;
  double exhaust_m_s = 0.0;
  ForceModel fm_chaser, fm_target, fm_joined;
  std::optional<Ephemeris> target;
  bool joined = false;
  double target_a_km = 0.0;  ///< the transfer's target semi-major axis
  /// The target orbit's a, e, i, RAAN as the guided legs aim at them: the scenario's elements, or
  /// the osculating ones at the epoch of a TLE or Cartesian target.
  Keplerian<double> target_el{};
  MissionResult res;
  int phase_index = 0;
  int skipped_below_mib = 0;   ///< in the current phase
  bool mean_planning = false;  ///< scenario semi_major_axis = "mean"
  std::string forces_name;     ///< the preset in use

  Mission(const Scenario& s, const RunOptions& o) : sc(s), opt(o) {}

  void log(const std::string& line) const {
    if (opt.log) opt.log(line);
  }

  const ForceModel& chaser_forces() const { return joined ? fm_joined : fm_chaser; }

  // ---- history -----------------------------------------------------------------------------
  SampleSink sink() {
    return [this](const Body& b) { record(b); };
  }
  /// A sample of free flight (thrust angles and throttle 0: impulses are instants).
  void record(const Body& b) {
    HistoryRow row;
    row.t_s = b.t_s;
    row.phase = phase_index;
    row.chaser = b.s;
    row.chaser_elements = cartesian_to_keplerian(b.s, mu);
    row.mass_kg = b.mass_kg;
    if (!joined && target) {
      row.has_target = true;
      row.target = target->at(b.t_s);
      row.relative = relative_m(row.target, b.s);
    }
    res.history.push_back(row);
  }

  static RelativeState<double> relative_m(const CartesianState<double>& tgt, const CartesianState<double>& ch) {
    RelativeState<double> r = relative_ric(tgt.r_km, tgt.v_km_s, ch.r_km, ch.v_km_s);
    return {r.pos_ric * 1e3, r.vel_ric * 1e3};
  }

  // ---- burns -------------------------------------------------------------------------------
  /// Applies and records an impulse. One smaller than the thruster's minimum impulse bit cannot
  /// be given: it is skipped (counted in the phase's notes), as a real controller's dead band
  /// would; the closed loop then corrects later. With `rec` the states just before and just after
  /// it go into the history (two rows at the burn's time: the CCSDS OEM's segments meet there).
  BurnRecord burn(Body& b, const Vec3<double>& dv_km_s, const std::string& label, PhaseResult& pr, bool rec = true) {
    BurnRecord r;
    if (b.mass_kg * norm(dv_km_s) * 1e3 < sc.thruster.min_impulse_bit_n_s) {
      ++skipped_below_mib;
      return r;
    }
    r.label = label;
    r.t_s = b.t_s;
    r.dv_eci_m_s = dv_km_s * 1e3;
    r.dv_ric_m_s = to_ric(b.s, dv_km_s) * 1e3;
    r.dv_vnc_m_s = to_vnc(b.s, dv_km_s) * 1e3;
    r.dv_m_s = norm(dv_km_s) * 1e3;
    if (rec) record(b);
    r.propellant_kg = apply_impulse(b, dv_km_s, exhaust_m_s);
    if (rec) record(b);
    r.burn_s = r.propellant_kg * exhaust_m_s / sc.thruster.thrust_n;
    pr.burns.push_back(r);
    pr.dv_m_s += r.dv_m_s;
    pr.propellant_kg += r.propellant_kg;
    return r;
  }

  Body fly(const Body& b, double t_end, bool rec, const StopFunction& stop = {}, Outcome* out = nullptr,
           double floor_km = 0.0, double sample_s = 0.0) {
    const CoastResult c = coast(fc, chaser_forces(), b, t_end, rec ? sink() : SampleSink{},
                                sample_s > 0.0 ? sample_s : sc.output.sample_s, stop, floor_km);
    if (out) *out = c.outcome;
    if (!out && c.outcome != Outcome::time_limit && c.outcome != Outcome::event)
      throw PhaseFailure(fmt::format("free flight ended early: {}", to_string(c.outcome)));
    return c.end;
  }

  /// Flies to the next apse (perigee: r.v crosses zero upwards; apogee: downwards); `any`: the first.
  Body to_apse(const Body& b, int which /* +1 perigee, -1 apogee, 0 any */, bool rec) {
    const double period = two_pi * std::sqrt(std::pow(cartesian_to_keplerian(b.s, mu).a_km, 3) / mu);
    StopFunction rv = [](double, const CartesianState<double>& s) { return dot(s.r_km, s.v_km_s); };
    Body c = b;
    for (int k = 0; k < 3; ++k) {
      Outcome o;
      // Start just past an apse if we sit on one, so the same apse is not found again.
      if (std::abs(dot(c.s.r_km, c.s.v_km_s)) < 1e-9) c = fly(c, c.t_s + 1.0, rec);
      const double before = dot(c.s.r_km, c.s.v_km_s);
      c = fly(c, c.t_s + 1.5 * period, rec, rv, &o);
      if (o != Outcome::event) throw PhaseFailure("no apse found within 1.5 orbits (orbit too circular?)");
      const int kind = before < 0.0 ? +1 : -1;
      if (which == 0 || which == kind) return c;
    }
    throw PhaseFailure("apse not found");
  }

  /// The target's orbit normal at t (the plane the transfer aims for).
  Vec3<double> target_normal(double t) {
    const CartesianState<double> s = target->at(t);
    return unit(cross(s.r_km, s.v_km_s));
  }

  /// The orbit average of the osculating semi-major axis over the next revolution of free flight
  /// (256 samples): the mean a to first order in J2 (the short-period terms average to zero over
  /// a revolution: Brouwer 1959, Kozai 1959), in any force model; two-body: the osculating a.
  double mean_a(const Body& b, const ForceModel& fm) const {
    if (!mean_planning) return cartesian_to_keplerian(b.s, mu).a_km;
    return orbit_mean_a_km(fc, fm, b, mu);  // studies/mission/leg_setup.hpp
  }

  /// The radius and speed the Hohmann formulas take at b: the osculating ones shifted by the
  /// short-period offset of a (mean minus osculating), i.e. those of the mean orbit through b.
  /// Two-body (or osculating planning): exactly |r| and |v|.
  std::pair<double, double> effective_r_v(const Body& b) const {
    const double r = norm(b.s.r_km);
    if (!mean_planning) return {r, norm(b.s.v_km_s)};
    const double am = mean_a(b, chaser_forces());
    const double re_ = r + (am - cartesian_to_keplerian(b.s, mu).a_km);
    return {re_, std::sqrt(mu * (2.0 / re_ - 1.0 / am))};
  }

  /// Flies to the next crossing of the target's orbit plane (a node of the relative geometry).
  Body to_target_plane(const Body& b, bool rec) {
    StopFunction g = [this](double t, const CartesianState<double>& s) { return dot(s.r_km, target_normal(t)); };
    Body c = b;
    if (std::abs(g(c.t_s, c.s)) < 1e-9) c = fly(c, c.t_s + 1.0, rec);
    Outcome o;
    const double period = two_pi * std::sqrt(std::pow(norm(c.s.r_km), 3) / mu);
    c = fly(c, c.t_s + 1.5 * period, rec, g, &o);
    if (o != Outcome::event) throw PhaseFailure("the orbit does not cross the target plane within 1.5 orbits");
    return c;
  }

  /// Where the planes differ: the inclination and node differences at the plane change, the J2
  /// secular node rates of both orbits (Vallado eq. 9-41: dRAAN/dt = -3/2 n J2 (Re/p)^2 cos i)
  /// and what one more day of waiting before the plane change costs or saves.
  void node_drift_note(const Body& b, PhaseResult& pr) {
    const Keplerian<double> kc = cartesian_to_keplerian(b.s, mu);
    const Keplerian<double> kt = cartesian_to_keplerian(target->at(b.t_s), mu);
    const double j2 = fm_chaser.gravity.model.j[2];
    auto rate = [&](const Keplerian<double>& k) { return j2_node_rate_rad_s(mu, re, j2, k.a_km, k.e, k.i); };
    const double d_raan = std::remainder(kt.raan - kc.raan, two_pi);
    const double drift = rate(kt) - rate(kc);  // rad/s, of the difference
    const double v = norm(b.s.v_km_s);
    // The plane angle for (di, dRAAN) (spherical trigonometry), and its rate of change.
    auto angle = [&](double dr) {
      return std::acos(
          std::clamp(std::cos(kc.i) * std::cos(kt.i) + std::sin(kc.i) * std::sin(kt.i) * std::cos(dr), -1.0, 1.0));
    };
    const double th = angle(d_raan), th_day = angle(d_raan + drift * 86400.0);
    pr.notes.push_back(fmt::format(
        "planes at the plane change: di {:.4f} deg, dRAAN {:.4f} deg (plane angle {:.4f} deg); J2 node rates "
        "chaser {:.4f}, target {:.4f} deg/day (difference {:+.4f} deg/day); waiting one more day would change the "
        "plane change by {:+.2f} m/s",
        (kt.i - kc.i) / rad_per_deg, d_raan / rad_per_deg, th / rad_per_deg, rate(kc) * 86400.0 / rad_per_deg,
        rate(kt) * 86400.0 / rad_per_deg, drift * 86400.0 / rad_per_deg,
        2.0 * v * (std::sin(th_day / 2) - std::sin(th / 2)) * 1e3));
    log(pr.notes.back());
  }

  // ---- transfer: impulsive -----------------------------------------------------------------
  /// Hohmann to the target's radius and a plane change into the target's plane, as
  /// `plane_change` says: separate (the paper: apse-to-apse Hohmann, then a pure plane change at
  /// the next node), at-second-burn (node-to-node Hohmann with the whole change in the
  /// circularisation) or optimal-split (the change split between both burns to the least total,
  /// core/maneuvers/impulsive.hpp).
  void impulsive_transfer(Body& b, PhaseResult& pr, const std::string& plane_change, const std::string& first, bool rec,
                          bool paper_labels, int skip_nodes = 0) {
    const double at = target_a_km;
    if (plane_change == "separate") {
      if (cartesian_to_keplerian(b.s, mu).e > 1e-6) b = to_apse(b, first == "apogee" ? -1 : +1, rec);
      // Vis-viva: onto the ellipse r1 x at, then circular at at (Vallado Algorithm 36 with
      // the actual r1 and speed; with mean planning those of the mean orbit through the point).
      const auto [r1, v1] = effective_r_v(b);
      const double vp = std::sqrt(mu * (2.0 / r1 - 2.0 / (r1 + at)));
      burn(b, (vp - v1) * unit(b.s.v_km_s), paper_labels ? "paper:1 Tangent-dV1" : "Tangent-dV1", pr, rec);
      b = to_apse(b, 0, rec);
      const double dv2 = std::sqrt(mu / at) - std::sqrt(mu * (2.0 / at - 2.0 / (r1 + at)));
      const Vec3<double> rh = unit(b.s.r_km), hh = unit(cross(b.s.r_km, b.s.v_km_s));
      const Vec3<double> along = cross(hh, rh);
      if (mean_planning) {
        burn(b, dv2 * along, paper_labels ? "paper:2 Tangent-dV2" : "Tangent-dV2", pr, rec);
      } else {
        burn(b, std::sqrt(mu / norm(b.s.r_km)) * along - b.s.v_km_s,
             paper_labels ? "paper:2 Tangent-dV2" : "Tangent-dV2", pr, rec);
      }
      b = to_target_plane(b, rec);
      node_drift_note(b, pr);
      const Vec3<double> r2 = unit(b.s.r_km);
      const double vr = dot(b.s.v_km_s, r2);
      const double vh = norm(b.s.v_km_s - vr * r2);
      const Vec3<double> v_new = vr * r2 + vh * unit(cross(target_normal(b.t_s), r2));
      burn(b, v_new - b.s.v_km_s, paper_labels ? "paper:3 Non-tangent-dV3" : "Non-tangent-dV3 (plane change)", pr, rec);
      return;
    }
    if (plane_change != "at-second-burn" && plane_change != "optimal-split")
      throw InputError(sc.file, "phase.plane_change", plane_change,
                       "must be separate, at-second-burn or optimal-split");
    b = to_target_plane(b, rec);
    for (int k = 0; k < skip_nodes; ++k) b = to_target_plane(b, rec);
    const Vec3<double> rh = unit(b.s.r_km), hh = unit(cross(b.s.r_km, b.s.v_km_s));
    const Vec3<double> ht = target_normal(b.t_s);
    const double theta = std::acos(std::clamp(dot(hh, ht), -1.0, 1.0));
    const double r1 = norm(b.s.r_km);
    const double split =
        plane_change == "optimal-split" ? hohmann_plane_change_optimal(mu, r1, at, theta).di1_rad : 0.0;
    const Vec3<double> t_now = cross(hh, rh), t_tgt = cross(ht, rh);
    const Vec3<double> t_split =
        theta > 1e-12 ? (std::sin(theta - split) * t_now + std::sin(split) * t_tgt) / std::sin(theta) : t_now;
    const double vp = std::sqrt(mu * (2.0 / r1 - 2.0 / (r1 + at)));
    burn(b, vp * unit(t_split) - b.s.v_km_s,
         fmt::format("dV1 (Hohmann, {:.3f} deg of plane change)", split / rad_per_deg), pr, rec);
    b = to_target_plane(b, rec);
    const Vec3<double> r2 = unit(b.s.r_km);
    burn(b, std::sqrt(mu / norm(b.s.r_km)) * unit(cross(target_normal(b.t_s), r2)) - b.s.v_km_s,
         fmt::format("dV2 (circularise, {:.3f} deg of plane change)", (theta - split) / rad_per_deg), pr, rec);
  }

  // ---- chase -------------------------------------------------------------------------------
  /// The chaser's position relative to the target at t (m, target RIC) after the burn dv.
  Vec3<double> miss_m(const Body& b, const Vec3<double>& dv_km_s, double tf, const Vec3<double>& aim_m) {
    Body c = b;
    apply_impulse(c, dv_km_s, exhaust_m_s);
    c = coast_to(fc, chaser_forces(), c, tf);
    return relative_m(target->at(tf), c.s).pos_ric - aim_m;
  }

  /// Damped Gauss-Newton (Levenberg-Marquardt) on the nonlinear propagation: the impulse at b.t_s
  /// that puts the chaser at aim_m (target RIC, m) at tf. Jacobian by forward differences of
  /// 1 mm/s. With `radial_free` only the in-track and cross-track miss are targeted, by the
  /// in-track and cross-track components of the impulse: that is the phasing arc of whole
  /// revolutions, where one impulse cannot move the arrival's radial position (the CW matrix
  /// Phi_rv loses its radial row at t = k 2 pi / n); the radial miss is left to the next hop.
  /// The targeted miss must end below accept_m.
  Vec3<double> shoot(const Body& b, double tf, const Vec3<double>& aim_m, Vec3<double> dv, std::string_view what,
                     double accept_m, bool radial_free = false) {
    constexpr double kDelta = 1e-6;  // km/s
    const RicBasis<double> rb = ric_basis(b.s.r_km, b.s.v_km_s);
    const int n = radial_free ? 2 : 3;
    const std::array<Vec3<double>, 3> dir =
        radial_free ? std::array<Vec3<double>, 3>{rb.i_hat, rb.c_hat, rb.r_hat}
                    : std::array<Vec3<double>, 3>{Vec3<double>{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    auto residual = [&](const Vec3<double>& d) {
      const Vec3<double> m = miss_m(b, d, tf, aim_m);
      return radial_free ? Vec3<double>{m.y, m.z, 0.0} : m;
    };
    Vec3<double> f = residual(dv);
    double mu_lm = 1e-9;
    for (int it = 0; it < 30 && norm(f) > 1e-6; ++it) {
      std::array<Vec3<double>, 3> col{};
      for (int k = 0; k < n; ++k) col[k] = (residual(dv + kDelta * dir[k]) - f) / kDelta;
      if (n == 2) col[2] = {0.0, 0.0, 1.0};  // a dummy third unknown with a unit column keeps one 3x3 solve
      double a[3][3], g[3];
      for (int r = 0; r < 3; ++r) {
        g[r] = -dot(col[r], f);
        for (int c = 0; c < 3; ++c) a[r][c] = dot(col[r], col[c]);
      }
      bool improved = false;
      for (int tries = 0; tries < 12 && !improved; ++tries) {
        double m[3][3];
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) m[r][c] = a[r][c] + (r == c ? mu_lm * a[r][r] : 0.0);
        const Vec3<double> c0{m[0][0], m[1][0], m[2][0]}, c1{m[0][1], m[1][1], m[2][1]}, c2{m[0][2], m[1][2], m[2][2]};
        const Vec3<double> rhs{g[0], g[1], g[2]};
        const double det = dot(c0, cross(c1, c2));
        if (std::abs(det) > 0.0) {
          const Vec3<double> x{dot(rhs, cross(c1, c2)) / det, dot(c0, cross(rhs, c2)) / det,
                               dot(c0, cross(c1, rhs)) / det};
          Vec3<double> trial = dv;
          for (int k = 0; k < n; ++k) trial = trial + (k == 0 ? x.x : k == 1 ? x.y : x.z) * dir[k];
          const Vec3<double> ft = residual(trial);
          if (norm(ft) < norm(f)) {
            improved = true;
            dv = trial;
            f = ft;
            mu_lm = std::max(mu_lm * 0.1, 1e-12);
            continue;
          }
        }
        mu_lm *= 10.0;
      }
      if (!improved) break;
    }
    if (norm(f) <= accept_m) return dv;
    throw PhaseFailure(fmt::format("{}: targeting did not converge (miss {:.3g} m)", what, norm(f)));
  }

  /// The impulse that stops the chaser in the target's rotating RIC frame (relative velocity 0).
  Vec3<double> stop_dv(const Body& b) {
    const CartesianState<double> t = target->at(b.t_s);
    const Vec3<double> omega = cross(t.r_km, t.v_km_s) / norm2(t.r_km);
    return t.v_km_s + cross(omega, b.s.r_km - t.r_km) - b.s.v_km_s;
  }

  double target_mean_motion() const { return std::sqrt(mu / (target_a_km * target_a_km * target_a_km)); }

  /// CW two-impulse first burn from the current relative state to aim_m in tof (inertial km/s).
  Vec3<double> cw_guess(const Body& b, double tof, const Vec3<double>& aim_m) {
    const CartesianState<double> t = target->at(b.t_s);
    const RelativeState<double> rel = relative_m(t, b.s);
    const CwTransfer tr = cw_two_impulse({rel.pos_ric, rel.vel_ric}, aim_m, {0, 0, 0}, target_mean_motion(), tof);
    return ric_to_inertial(ric_basis(t.r_km, t.v_km_s), tr.dv1) * 1e-3;
  }

  /// Holds the chaser at aim_m for hold_s: every `interval` s a CW re-targeting to the aim point
  /// at the interval's end (closed loop: measured relative state, CW model), then a stop burn.
  /// Returns the largest distance from the aim point seen in the samples.
  double hold(Body& b, const Vec3<double>& aim_m, double hold_s, double interval, PhaseResult& pr,
              const std::string& what) {
    const double t_end = b.t_s + hold_s;
    double worst = 0.0;
    int n = 0;
    while (b.t_s < t_end - 1e-6) {
      const double dt = std::min(interval, t_end - b.t_s);
      const Vec3<double> dv = cw_guess(b, dt, aim_m);
      burn(b, dv, fmt::format("{} station keeping {}", what, ++n), pr);
      const std::size_t first = res.history.size();
      b = fly(b, b.t_s + dt, true);
      for (std::size_t k = first; k < res.history.size(); ++k)
        if (res.history[k].has_target) worst = std::max(worst, norm(res.history[k].relative.pos_ric - aim_m));
      burn(b, stop_dv(b), fmt::format("{} stop {}", what, n), pr);
    }
    return worst;
  }

  void chase(Body& b, const PhaseSpec& ph, PhaseResult& pr) {
    const double n_t = target_mean_motion();
    const double period = two_pi / n_t;
    const std::vector<double>& hops = ph.hops_in_track_m;
    // 1. Phasing (Vallado, sec. 6.6.1, phasing of co-orbital spacecraft): a tangential burn onto
    // a phasing orbit of period P, k revolutions, back at the burn point when the first aim point
    // (hops[0] along V-bar) arrives there: n_t k P = 2 pi m - phi, m = k (catch up from behind,
    // lower orbit) or k + 1 (wait, higher orbit). The least delta-v with perigee above 200 km.
    const CartesianState<double> t0 = target->at(b.t_s);
    const Vec3<double> hc = unit(cross(b.s.r_km, b.s.v_km_s));
    const double phi_t = std::atan2(dot(cross(b.s.r_km, t0.r_km), hc), dot(b.s.r_km, t0.r_km));
    const double phi = wrap_2pi(phi_t + hops.front() * 1e-3 / target_a_km);
    const double r = norm(b.s.r_km), v = norm(b.s.v_km_s);
    double best_dv = 1e300, best_tof = 0.0, best_vph = 0.0;
    int best_k = 0;
    for (int k = 1; k <= ph.phasing_max_revs; ++k)
      for (int m : {k, k + 1}) {
        const double p = (two_pi * m - phi) / (k * n_t);
        const double a_ph = std::cbrt(mu * std::pow(p / two_pi, 2));
        const double r_other = 2.0 * a_ph - r;
        if (r_other < re + 200.0 || r_other <= 0.0) continue;
        const double vph = std::sqrt(mu * (2.0 / r - 1.0 / a_ph));
        const double dv = 2.0 * std::abs(vph - v);
        if (dv < best_dv) {
          best_dv = dv;
          best_tof = k * p;
          best_vph = vph;
          best_k = k;
        }
      }
    if (best_k == 0) throw PhaseFailure("no phasing orbit with perigee above 200 km within phasing_max_revs");
    // The trade the user makes with phasing_max_revs: waiting against propellant.
    {
      std::string trade = "phasing trade (two-body estimate, revolutions: hours, m/s):";
      for (int k : {1, 2, 4, 6, 8, 12, 16, 20, 30, 45, 60}) {
        double dv_k = 1e300, tof_k = 0.0;
        for (int m : {k, k + 1}) {
          const double p = (two_pi * m - phi) / (k * n_t);
          const double a_ph = std::cbrt(mu * std::pow(p / two_pi, 2));
          if (2.0 * a_ph - r < re + 200.0) continue;
          const double dv = 2.0 * std::abs(std::sqrt(mu * (2.0 / r - 1.0 / a_ph)) - v);
          if (dv < dv_k) {
            dv_k = dv;
            tof_k = k * p;
          }
        }
        if (dv_k < 1e300) trade += fmt::format(" {}: {:.1f} h, {:.2f};", k, tof_k / 3600.0, dv_k * 1e3);
      }
      pr.notes.push_back(trade);
    }
    pr.notes.push_back(
        fmt::format("phasing: target {:.3f} deg ahead, {} revolutions of {:.1f} s, "
                    "two-body estimate {:.3f} m/s",
                    phi_t / rad_per_deg, best_k, best_tof / best_k, best_dv * 1e3));
    log(pr.notes.back());
    const Vec3<double> aim0{0.0, hops.front(), 0.0};
    // Phasing arc: whole revolutions, in-track and cross-track targeted (see shoot()).
    const double tf = b.t_s + best_tof;
    const Vec3<double> dv1 = shoot(b, tf, aim0, (best_vph - v) * unit(b.s.v_km_s), "phasing", 50.0, true);
    burn(b, dv1, "paper:4 Non-tangent-dV4 (phasing)", pr);
    b = fly(b, tf, true);
    // Arrival: what is left is radial (J2 gives chaser and target osculating eccentricities
    // ~1e-3 apart after the transfer: kilometres of radial offset). A hop of 0.45 orbits
    // (not 0.5: cross-track targeting is singular at half an orbit) to the hold point, its first
    // burn merged with the phasing arrival burn.
    {
      const RelativeState<double> rel = relative_m(target->at(b.t_s), b.s);
      pr.notes.push_back(
          fmt::format("phasing arrival: RIC ({:.3f}, {:.3f}, {:.3f}) m", rel.pos_ric.x, rel.pos_ric.y, rel.pos_ric.z));
      log(pr.notes.back());
      const double t_hold = b.t_s + 0.45 * period;
      const Vec3<double> dv =
          shoot(b, t_hold, aim0, cw_guess(b, 0.45 * period, aim0), "arrival at the hold point", 1e-3);
      burn(b, dv, "paper:5 Non-tangent-dV5 (phasing arrival)", pr);
      b = fly(b, t_hold, true);
      burn(b, stop_dv(b), fmt::format("stop at {} m", hops.front()), pr);
    }
    // 2. V-bar hops, each CW-initialised and targeted on the nonlinear propagator; the last one
    // closed-loop: re-targeted (CW, measured state) at eight points on the way.
    const double hop_s = ph.hop_duration_s > 0.0 ? ph.hop_duration_s : 0.4 * period;
    for (std::size_t j = 1; j < hops.size(); ++j) {
      const Vec3<double> aim{0.0, hops[j], 0.0};
      const double t_arr = b.t_s + hop_s;
      if (j + 1 < hops.size()) {
        const Vec3<double> dv =
            shoot(b, t_arr, aim, cw_guess(b, hop_s, aim), fmt::format("hop to {} m", hops[j]), 1e-3);
        burn(b, dv, fmt::format("V-bar hop {} m -> {} m", hops[j - 1], hops[j]), pr);
        b = fly(b, t_arr, true);
      } else {
        constexpr int kLegs = 8;
        for (int leg = 0; leg < kLegs; ++leg) {
          const double remaining = t_arr - b.t_s;
          const double seg = remaining / (kLegs - leg);
          burn(b, cw_guess(b, remaining, aim),
               fmt::format("terminal {} m -> {} m, correction {}", hops[j - 1], hops[j], leg + 1), pr);
          b = fly(b, b.t_s + seg, true);
        }
      }
      burn(b, stop_dv(b), fmt::format("stop at {} m", hops[j]), pr);
      const RelativeState<double> rel = relative_m(target->at(b.t_s), b.s);
      pr.notes.push_back(fmt::format("arrived at V-bar {} m: RIC ({:.4f}, {:.4f}, {:.4f}) m", hops[j], rel.pos_ric.x,
                                     rel.pos_ric.y, rel.pos_ric.z));
      log(pr.notes.back());
    }
    // 3. Hold at the last aim point.
    if (ph.hold_s > 0.0) {
      const double worst = hold(b, {0.0, hops.back(), 0.0}, ph.hold_s, ph.station_keeping_s, pr, "hold");
      pr.notes.push_back(
          fmt::format("hold {:.0f} s at {} m: largest excursion {:.4f} m", ph.hold_s, hops.back(), worst));
    }
  }

  // ---- capture -----------------------------------------------------------------------------
  double debris_mass_kg = 0.0;     ///< the scenario's, or the sweep case's
  std::optional<Body> at_capture;  ///< the chaser just before joining (for the capture sweep)

  void capture(Body& b, const PhaseSpec& ph, PhaseResult& pr, const Vec3<double>& aim_m) {
    if (ph.hold_s > 0.0) {
      const double worst = hold(b, aim_m, ph.hold_s, ph.station_keeping_s, pr, "capture hold");
      pr.notes.push_back(fmt::format("held {:.0f} s during capture: largest excursion {:.4f} m", ph.hold_s, worst));
    }
    pr.final_relative = relative_m(target->at(b.t_s), b.s);
    at_capture = b;
    record(b);  // the chaser just before the join (the join moves it to the common centre of mass)
    join(b, pr);
  }

  /// The bodies join at their centre of mass with their total momentum.
  void join(Body& b, PhaseResult& pr) { join(b, target->at(b.t_s), pr); }
  void join(Body& b, const CartesianState<double>& t, PhaseResult& pr) {
    const double mc = b.mass_kg, mt = debris_mass_kg, m = mc + mt;
    b.s.r_km = (mc * b.s.r_km + mt * t.r_km) / m;
    b.s.v_km_s = (mc * b.s.v_km_s + mt * t.v_km_s) / m;
    b.mass_kg = m;
    joined = true;
    pr.notes.push_back(
        fmt::format("joined: {:.3f} kg chaser + {:.3f} kg {} (assumed) = {:.3f} kg; drag area "
                    "{:.3f} m^2, cd {:.3f}",
                    mc, mt, sc.target.name, m, fm_joined.drag_area_m2, fm_joined.drag_cd));
  }

  // ---- de-orbit and decay ------------------------------------------------------------------
  void deorbit(Body& b, const std::string& method, const PhaseSpec& ph, PhaseResult& pr, bool rec, bool paper_labels) {
    const double r_low = re + ph.target_altitude_km;
    const auto [r, v] = effective_r_v(b);
    if (r_low >= r) throw PhaseFailure("the de-orbit altitude is above the current orbit");
    const double va = std::sqrt(mu * (2.0 / r - 2.0 / (r + r_low)));
    burn(b, (va - v) * unit(b.s.v_km_s), paper_labels ? "paper:6 Tangent-dV6" : "de-orbit dV1", pr, rec);
    // A perigee below the entry interface (any from the surface up) re-enters on the way down:
    // the time to re-entry on the de-orbit ellipse (apoapsis r, periapsis r_low) by Kepler's
    // equation, r = a (1 - e cos E), t = (E - e sin E) / n from periapsis (Vallado, 4th ed.,
    // sec. 2.2), and as flown by the propagator; a Hohmann de-orbit's circularising burn is then
    // never reached.
    const double h_entry = entry_altitude_km();
    if (ph.target_altitude_km < h_entry) {
      const double a = 0.5 * (r + r_low), e = (r - r_low) / (r + r_low), n = std::sqrt(mu / (a * a * a));
      const double cos_e = std::clamp((1.0 - (re + h_entry) / a) / e, -1.0, 1.0);
      const double ecc_anom = std::acos(cos_e);
      const double t_kepler = (pi - (ecc_anom - e * std::sin(ecc_anom))) / n;
      Outcome o;
      const Body down = fly(b, b.t_s + two_pi / n, false, {}, &o, h_entry);
      pr.reentry_s = o == Outcome::altitude_floor ? down.t_s - b.t_s : std::numeric_limits<double>::quiet_NaN();
      pr.notes.push_back(fmt::format(
          "perigee {:.1f} km is below the {:.0f} km entry interface: re-entry {:.1f} min after the burn (Kepler "
          "on the de-orbit ellipse: {:.1f} min){}",
          ph.target_altitude_km, h_entry, pr.reentry_s / 60.0, t_kepler / 60.0,
          method == "single-burn" ? "" : "; the circularising burn is not flown"));
      if (rec) log(pr.notes.back());
      return;
    }
    if (method == "single-burn") return;
    const double dv2 = std::sqrt(mu / r_low) - std::sqrt(mu * (2.0 / r_low - 2.0 / (r + r_low)));
    b = to_apse(b, +1, rec);
    const Vec3<double> rh = unit(b.s.r_km), hh = unit(cross(b.s.r_km, b.s.v_km_s));
    const Vec3<double> along = cross(hh, rh);
    if (mean_planning) {
      burn(b, dv2 * along, paper_labels ? "paper:7 Tangent-dV7" : "de-orbit dV2", pr, rec);
    } else {
      burn(b, std::sqrt(mu / norm(b.s.r_km)) * along - b.s.v_km_s,
           paper_labels ? "paper:7 Tangent-dV7" : "de-orbit dV2", pr, rec);
    }
    pr.notes.push_back(
        fmt::format("after the de-orbit: mean a {:.3f} km (mean altitude {:.3f} km), osculating a {:.3f} km",
                    mean_a(b, chaser_forces()), mean_a(b, chaser_forces()) - re, cartesian_to_keplerian(b.s, mu).a_km));
  }

  /// The entry interface: the end altitude of the scenario's first decay phase, else 120 km (the
  /// conventional interface, about NASA's 400,000 ft).
  double entry_altitude_km() const {
    for (const PhaseSpec& p : sc.phases)
      if (p.kind == "decay") return p.end_altitude_km;
    return 120.0;
  }

  void decay(Body& b, const PhaseSpec& ph, PhaseResult& pr, bool rec = true) {
    Outcome o;
    const double t0 = b.t_s;
    b = fly(b, b.t_s + ph.max_duration_s, rec, {}, &o, ph.end_altitude_km, std::max(sc.output.sample_s, 600.0));
    const double days = (b.t_s - t0) / 86400.0;
    if (o == Outcome::altitude_floor) {
      pr.notes.push_back(fmt::format("re-entry: {:.0f} km reached after {:.2f} days", ph.end_altitude_km, days));
    } else if (o == Outcome::time_limit) {
      pr.notes.push_back(fmt::format("still above {:.0f} km after {:.1f} days", ph.end_altitude_km, days));
    } else {
      throw PhaseFailure(fmt::format("decay flight ended: {}", to_string(o)));
    }
    if (rec) log(pr.notes.back());
  }

  /// The capture sweep: for each (debris mass, area) the join, de-orbit and decay again from the
  /// state at capture, without recording; a failing case is a row with its reason.
  void capture_sweep() {
    if (!at_capture || sc.sweep.debris_mass_kg.empty() || sc.sweep.debris_area_m2.empty()) return;
    const PhaseSpec* deorbit_spec = nullptr;
    const PhaseSpec* decay_spec = nullptr;
    for (const PhaseSpec& p : sc.phases) {
      if (p.kind == "deorbit" && !deorbit_spec) deorbit_spec = &p;
      if (p.kind == "decay" && !decay_spec) decay_spec = &p;
    }
    if (!deorbit_spec) return;
    // The cases are independent: each flies in its own Mission (no shared mutable state; the
    // target's state at capture is taken once here), in parallel, results by index, so the rows
    // do not depend on the thread count.
    struct Case {
      double mass, area;
      ForceModel forces;
    };
    std::vector<Case> cases;
    for (double mass : sc.sweep.debris_mass_kg)
      for (double area : sc.sweep.debris_area_m2) cases.push_back({mass, area, joined_forces(area)});
    const CartesianState<double> target_at_capture = target->at(at_capture->t_s);
    const RunOptions quiet{};
    std::vector<CaptureSweepRow> rows(cases.size());
    tbb::parallel_for(std::size_t(0), cases.size(), [&](std::size_t k) {
      Mission m(sc, quiet);
      m.fc = fc;
      m.mu = mu;
      m.re = re;
      m.exhaust_m_s = exhaust_m_s;
      m.fm_chaser = fm_chaser;
      m.fm_joined = cases[k].forces;
      m.mean_planning = mean_planning;
      m.forces_name = forces_name;
      m.debris_mass_kg = cases[k].mass;
      CaptureSweepRow& row = rows[k];
      row.debris_mass_kg = cases[k].mass;
      row.debris_area_m2 = cases[k].area;
      PhaseResult pr;
      Body c = *at_capture;
      try {
        m.join(c, target_at_capture, pr);
        m.deorbit(c, deorbit_spec->method, *deorbit_spec, pr, false, false);
        row.deorbit_dv_m_s = pr.dv_m_s;
        row.deorbit_propellant_kg = pr.propellant_kg;
        row.deorbit_impulse_n_s = pr.propellant_kg * exhaust_m_s;
        row.outcome = "de-orbited";
        if (decay_spec) {
          const double t0 = c.t_s;
          Outcome o;
          c = m.fly(c, c.t_s + decay_spec->max_duration_s, false, {}, &o, decay_spec->end_altitude_km);
          row.decay_days = (c.t_s - t0) / 86400.0;
          row.outcome = o == Outcome::altitude_floor ? "re-entered"
                                                     : fmt::format("still in orbit after {:.0f} days", row.decay_days);
        }
      } catch (const PhaseFailure& f) {
        row.outcome = std::string("failed: ") + f.what();
      }
    });
    for (const CaptureSweepRow& row : rows)
      log(fmt::format("capture sweep: debris {} kg, {} m^2: de-orbit {:.2f} m/s, {:.3f} kg, {:.0f} N s; {} ({:.2f} d)",
                      row.debris_mass_kg, row.debris_area_m2, row.deorbit_dv_m_s, row.deorbit_propellant_kg,
                      row.deorbit_impulse_n_s, row.outcome, row.decay_days));
    res.capture_sweep = std::move(rows);
  }

  /// Forces on the joined body: areas add, coefficients area-weighted.
  ForceModel joined_forces(double debris_area_m2) const {
    const double ad = sc.chaser.drag_area_m2 + debris_area_m2;
    const double as = sc.chaser.srp_area_m2 + debris_area_m2;
    const BodyProperties body{
        ad > 0 ? (sc.chaser.cd * sc.chaser.drag_area_m2 + sc.target.cd * debris_area_m2) / ad : sc.chaser.cd, ad,
        as > 0 ? (sc.chaser.cr * sc.chaser.srp_area_m2 + sc.target.cr * debris_area_m2) / as : sc.chaser.cr, as};
    return with_constants(
        force_preset(forces_name, fc.epoch_tt_s, body, sc.file + ": propagator.forces", sc.propagator.hpop_degree));
  }

  /// The scenario's GM and Re (propagator.mu_km3_s2, re_km) where given, else the preset's.
  ForceModel with_constants(ForceModel fm) const {
    if (fm.field) return fm;  // a full field's GM and Re are its file's (and the central term's)
    if (sc.propagator.mu_km3_s2 > 0.0) fm.gravity.model.mu_km3_s2 = sc.propagator.mu_km3_s2;
    if (sc.propagator.re_km > 0.0) fm.gravity.model.re_km = sc.propagator.re_km;
    return fm;
  }

  // ---- set-up ------------------------------------------------------------------------------
  CartesianState<double> initial_state(const OrbitSpec& o, const std::string& field) const {
    return studies::initial_state(sc, o, field, fc.epoch_tt_s, mu);  // studies/mission/leg_setup.hpp
  }

  void set_up() {
    fc.epoch_tt_s = iso8601_to_tt_s(sc.epoch_utc);
    fc.settings.rtol = sc.propagator.rtol;
    fc.settings.atol = sc.propagator.atol;
    if (sc.propagator.integrator != "dop853")
      throw InputError(sc.file, "propagator.integrator", sc.propagator.integrator,
                       "dop853 (the mission study's targeting and dense output use it)");
    const std::string forces = opt.forces.value_or(sc.propagator.forces);
    const std::string where = sc.file + ": propagator.forces";
    fm_chaser = with_constants(force_preset(forces, fc.epoch_tt_s,
                                            {sc.chaser.cd, sc.chaser.drag_area_m2, sc.chaser.cr, sc.chaser.srp_area_m2},
                                            where, sc.propagator.hpop_degree));
    fm_target = with_constants(force_preset(forces, fc.epoch_tt_s,
                                            {sc.target.cd, sc.target.drag_area_m2, sc.target.cr, sc.target.srp_area_m2},
                                            where, sc.propagator.hpop_degree));
    forces_name = forces;
    fm_joined = joined_forces(sc.target.drag_area_m2);
    debris_mass_kg = sc.target.mass_kg;
    mu = fm_chaser.gravity.model.mu_km3_s2;
    re = fm_chaser.gravity.model.re_km;
    exhaust_m_s = sc.thruster.isp_s * g0_m_s2;
    res.scenario_name = sc.name;
    res.scenario_file = sc.file;
    res.epoch_utc = sc.epoch_utc;
    res.epoch_tt_s = fc.epoch_tt_s;
    res.forces = forces;
    mean_planning = sc.propagator.semi_major_axis == "mean";
    const CartesianState<double> ts =
        mean_start(sc.target.orbit, initial_state(sc.target.orbit, "target.orbit"), fm_target);
    target.emplace(fc, fm_target, Body{0.0, ts, sc.target.mass_kg});
    const OrbitSpec& to = sc.target.orbit;
    const Keplerian<double> kt = cartesian_to_keplerian(ts, mu);
    target_el = to.is_elements()
                    ? Keplerian<double>{to.a_km, to.e, to.i_deg * rad_per_deg, to.raan_deg * rad_per_deg, 0.0, 0.0}
                    : Keplerian<double>{kt.a_km, kt.e, kt.i, kt.raan, 0.0, 0.0};
    target_a_km = target_el.a_km;
  }

  /// With mean planning, the osculating a at the epoch is chosen so that the orbit's mean a is
  /// the scenario's a_km (three fixed-point corrections; the map is the identity plus a
  /// short-period offset of a few km). A TLE is taken as it is.
  CartesianState<double> mean_start(const OrbitSpec& o, const CartesianState<double>& s0, const ForceModel& fm) const {
    return studies::mean_start(o, s0, fc, fm, mu, mean_planning);  // studies/mission/leg_setup.hpp
  }

  void finish_phase(PhaseResult& pr, const Body& b) {
    pr.t_end_s = b.t_s;
    pr.mass_end_kg = b.mass_kg;
    pr.final_state = b.s;
    pr.final_elements = cartesian_to_keplerian(b.s, mu);
    if (!joined && target && !pr.final_relative) pr.final_relative = relative_m(target->at(b.t_s), b.s);
    if (pr.outcome.empty()) pr.outcome = "completed";
  }

  /// The result of a `compare` method of phase `ph`, before it is flown.
  static PhaseResult alternative_of(const PhaseSpec& ph, const std::string& method, double t_start_s) {
    PhaseResult alt;
    alt.name = ph.name + " (" + method + ")";
    alt.kind = ph.kind;
    alt.method = method;
    alt.t_start_s = t_start_s;
    return alt;
  }

  void alternative_transfers(const PhaseSpec& ph, const Body& start, const PhaseResult& primary) {
    for (const std::string& m : ph.compare) {
      log(fmt::format("transfer alternative: {}", m));
      PhaseResult alt = alternative_of(ph, m, start.t_s);
      Body b = start;
      try {
        if (m == "separate" || m == "at-second-burn" || m == "optimal-split") {
          alt.method = "impulsive " + m;
          if (m == "separate") {
            impulsive_transfer(b, alt, m, ph.first_burn, false, false);
          } else {
            // Node to node: the first or the second crossing of the debris's plane, whichever
            // costs less (with e = 0.00472 they differ by ~0.3 m/s in two-body; lotus optimize
            // finds the same preference for the second node).
            PhaseResult best;
            Body best_b;
            for (int skip : {0, 1}) {
              PhaseResult trial = alt;
              Body c = start;
              impulsive_transfer(c, trial, m, ph.first_burn, false, false, skip);
              trial.notes.push_back(
                  fmt::format("first burn at the {} crossing of the debris's plane", skip == 0 ? "first" : "second"));
              if (skip == 0 || trial.dv_m_s < best.dv_m_s) {
                best = trial;
                best_b = c;
              }
            }
            alt = best;
            b = best_b;
          }
          finish_phase(alt, b);
        } else {
          // Aim at the debris's plane where it will be: its node at the leg's start and its J2
          // secular rate (Vallado eq. 9-41), when the forces have J2 (two-body: fixed). The Q-law
          // only: the DAG's moving-node flight converges under J2 alone (test_guided_leg) but at
          // full fidelity its last re-flight still ends at the step limit (measured: 687.9 m/s,
          // 1.97 d, plane 0.011 deg off at the limit), so the DAG keeps its a, e, i targets here
          // and its plane error is reported.
          // (studies/mission/leg_setup.hpp moving_node_target; lotus pareto aims its Q-law the same way.)
          const NodeTarget nt = moving_node_target(target_el, target->at(start.t_s), fm_chaser);
          LegOutput leg =
              fly_transfer_leg(m, ph, fm_chaser, fc.epoch_tt_s, sc.thruster, {start.t_s, start.s, start.mass_kg},
                               nt.target, primary.burns, sc.output.sample_s, 30.0,
                               m == "qlaw" ? nt.raan_rate_rad_s : std::numeric_limits<double>::quiet_NaN(),
                               leg_tolerances(sc.propagator));
          alt = leg.result;
          alt.name = ph.name + " (" + m + ")";
        }
      } catch (const PhaseFailure& f) {
        alt.outcome = std::string("failed: ") + f.what();
      }
      res.transfer_alternatives.push_back(alt);
    }
  }

  void feasibility() {
    double propellant = 0.0, dv = 0.0;
    for (const PhaseResult& p : res.phases) {
      propellant += p.propellant_kg;
      dv += p.dv_m_s;
    }
    res.dv_m_s = dv;
    res.propellant_kg = propellant;
    res.total_impulse_n_s = propellant * exhaust_m_s;
    std::vector<std::string>& why = res.infeasible_reasons;
    if (res.total_impulse_n_s > sc.thruster.total_impulse_n_s)
      why.push_back(fmt::format(
          "total impulse {:.0f} N s needed, the thruster delivers {:.0f} N s ({:.1f} x short; "
          "{:.0f} N s missing)",
          res.total_impulse_n_s, sc.thruster.total_impulse_n_s, res.total_impulse_n_s / sc.thruster.total_impulse_n_s,
          res.total_impulse_n_s - sc.thruster.total_impulse_n_s));
    if (propellant > sc.chaser.propellant_kg)
      why.push_back(fmt::format("propellant {:.3f} kg needed at Isp {:.0f} s, {:.3f} kg on board", propellant,
                                sc.thruster.isp_s, sc.chaser.propellant_kg));
    // Impulsive burns are a model: a burn much longer than an orbit's tenth is not impulsive. The
    // test applies to burns planned as impulses only: a transfer flown by a guided law or as
    // finite burns (any transfer method but "impulsive") thrusts over arcs in the propagation
    // itself, and is feasible when its propellant and total impulse fit (above) and its thrust
    // time fits in the leg's flight.
    for (const PhaseResult& p : res.phases) {
      const bool finite_arcs = p.kind == "transfer" && p.method != "impulsive";
      for (const BurnRecord& b : p.burns) {
        const double period = two_pi * std::sqrt(std::pow(std::max(p.final_elements.a_km, re), 3) / mu);
        if (!finite_arcs && b.burn_s > 0.1 * period)
          why.push_back(
              fmt::format("{}: {:.2f} m/s takes {:.0f} s at {:.3f} N ({:.2f} orbits): not an impulse; the "
                          "finite-burn transfer shows the cost",
                          b.label, b.dv_m_s, b.burn_s, sc.thruster.thrust_n, b.burn_s / period));
        if (finite_arcs && b.burn_s > (p.t_end_s - p.t_start_s) + 1.0)
          why.push_back(fmt::format("{}: {:.0f} s of thrust at {:.3f} N do not fit in the leg's {:.0f} s", b.label,
                                    b.burn_s, sc.thruster.thrust_n, p.t_end_s - p.t_start_s));
        const double impulse = b.propellant_kg * exhaust_m_s;
        if (b.dv_m_s > 0.0 && impulse < sc.thruster.min_impulse_bit_n_s)
          why.push_back(fmt::format("{}: impulse {:.3g} N s below the minimum impulse bit {:.3g} N s", b.label, impulse,
                                    sc.thruster.min_impulse_bit_n_s));
      }
    }
    res.feasible = why.empty() && res.status == "completed";
    if (res.total_impulse_n_s > sc.thruster.total_impulse_n_s || propellant > sc.chaser.propellant_kg) {
      // What the propulsion can do, and what would make the mission feasible. The propellant the
      // mission needs if the tank were sized for it (it must also carry that propellant):
      // backwards from an empty tank, m_before = m_after exp(dv / c) phase by phase, less the
      // debris before the capture (Tsiolkovsky).
      const double m0 = sc.chaser.dry_mass_kg + sc.chaser.propellant_kg;
      const double dv_available = exhaust_m_s * std::log(m0 / sc.chaser.dry_mass_kg);
      auto propellant_at = [&](double isp) {
        const double c = isp * g0_m_s2;
        double m = sc.chaser.dry_mass_kg + (joined ? debris_mass_kg : 0.0);
        for (auto p = res.phases.rbegin(); p != res.phases.rend(); ++p) {
          if (p->kind == "capture") m -= debris_mass_kg;
          m *= std::exp(p->dv_m_s / c);
        }
        return m - sc.chaser.dry_mass_kg;
      };
      const double mp_sized = propellant_at(sc.thruster.isp_s);
      // The Isp that would fly it with the propellant on board (bisection).
      double isp_lo = sc.thruster.isp_s, isp_hi = 1e5;
      for (int it = 0; it < 100; ++it) {
        const double mid = 0.5 * (isp_lo + isp_hi);
        (propellant_at(mid) > sc.chaser.propellant_kg ? isp_lo : isp_hi) = mid;
      }
      why.push_back(
          fmt::format("the {:.3f} kg on board give the {:.2f} kg chaser {:.1f} m/s in all; the sequence "
                      "needs {:.1f} m/s ({:.1f} x)",
                      sc.chaser.propellant_kg, m0, dv_available, res.dv_m_s, res.dv_m_s / dv_available));
      why.push_back(
          fmt::format("to be feasible: a tank of {:.2f} kg at Isp {:.0f} s ({:.0f} N s; the dry chaser "
                      "{:.2f} kg, start mass {:.2f} kg), or Isp {:.0f} s with the {:.3f} kg on board "
                      "(electric propulsion; its thrust then sets the time)",
                      mp_sized, sc.thruster.isp_s, mp_sized * exhaust_m_s, sc.chaser.dry_mass_kg,
                      sc.chaser.dry_mass_kg + mp_sized, isp_hi, sc.chaser.propellant_kg));
    }
  }

  void run() {
    set_up();
    Body b;
    res.status = "completed";
    Vec3<double> hold_aim{0.0, 0.0, 0.0};
    // --resume (studies/mission/mission_checkpoint.hpp): the stored phases restored, the rest flown.
    std::size_t first = 0;
    std::size_t history_mark = 0, alternatives_mark = 0;
    if (opt.resume_from.empty()) {
      b = {0.0, mean_start(sc.chaser.orbit, initial_state(sc.chaser.orbit, "chaser.orbit"), fm_chaser),
           sc.chaser.dry_mass_kg + sc.chaser.propellant_kg};
      record(b);
    } else {
      for (const std::string& payload : opt.resume_from) {
        MissionCheckpoint c = decode_checkpoint(payload);
        res.history.insert(res.history.end(), c.history.begin(), c.history.end());
        res.transfer_alternatives.insert(res.transfer_alternatives.end(), c.alternatives.begin(), c.alternatives.end());
        log(fmt::format("phase {}: stored (dv {:.3f} m/s, propellant {:.4f} kg)", c.phase.name, c.phase.dv_m_s,
                        c.phase.propellant_kg));
        res.phases.push_back(std::move(c.phase));
        b = c.body;
        hold_aim = c.hold_aim;
        joined = c.joined;
        at_capture = c.at_capture;
      }
      first = opt.resume_from.size();
      history_mark = res.history.size();
      alternatives_mark = res.transfer_alternatives.size();
    }
    for (std::size_t i = first; i < sc.phases.size(); ++i) {
      const PhaseSpec& ph = sc.phases[i];
      phase_index = static_cast<int>(i);
      PhaseResult pr;
      pr.name = ph.name;
      pr.kind = ph.kind;
      pr.method = ph.method;
      pr.t_start_s = b.t_s;
      log(fmt::format("phase {}: {} ({})", ph.name, ph.kind, ph.method));
      try {
        if (ph.coast_before_s > 0.0) b = fly(b, b.t_s + ph.coast_before_s, true);
        if (ph.kind == "transfer") {
          const Body start = b;
          if (ph.method == "impulsive") {
            impulsive_transfer(b, pr, ph.plane_change, ph.first_burn, true, ph.plane_change == "separate");
          } else {
            // With [target.orbit] raan = "free" the Q-law, which always steers towards a plane (its h, k
            // hold the node), aims at the plane whose node starts at the chaser's and moves at the
            // target orbit's J2 rate (leg_setup.hpp moving_node_target), rather than holding the
            // epoch's node against the J2 drift; the DAG leaves the node free in any case.
            const bool free_node = sc.target.orbit.raan == "free" && ph.method == "qlaw";
            const NodeTarget nt = moving_node_target(target_el, target->at(b.t_s), fm_chaser);
            const Keplerian<double> tgt = free_node ? nt.target : target_el;
            // A finite-burn transfer replaces the impulses of the impulsive plan (planned, not flown).
            PhaseResult plan;
            if (ph.method == "finite-burn") {
              Body c = b;
              impulsive_transfer(c, plan, ph.plane_change, ph.first_burn, false, false);
            }
            LegOutput leg = fly_transfer_leg(ph.method, ph, fm_chaser, fc.epoch_tt_s, sc.thruster,
                                             {b.t_s, b.s, b.mass_kg}, tgt, plan.burns, sc.output.sample_s, 30.0,
                                             free_node ? nt.raan_rate_rad_s : std::numeric_limits<double>::quiet_NaN(),
                                             leg_tolerances(sc.propagator));
            for (HistoryRow& row : leg.history) {
              row.phase = phase_index;
              if (target) {
                row.has_target = true;
                row.target = target->at(row.t_s);
                row.relative = relative_m(row.target, row.chaser);
              }
              res.history.push_back(row);
            }
            const std::string name = pr.name;
            pr = leg.result;
            pr.name = name;
            b = {pr.t_end_s, pr.final_state, pr.mass_end_kg};
            if (pr.outcome != "completed") throw PhaseFailure(pr.outcome);
          }
          if (opt.alternatives) alternative_transfers(ph, start, pr);
        } else if (ph.kind == "chase") {
          chase(b, ph, pr);
          hold_aim = {0.0, ph.hops_in_track_m.back(), 0.0};
        } else if (ph.kind == "capture") {
          capture(b, ph, pr, hold_aim);
        } else if (ph.kind == "deorbit") {
          const Body start = b;
          deorbit(b, ph.method, ph, pr, true, ph.method == "hohmann");
          for (const std::string& m : ph.compare) {
            PhaseResult alt = alternative_of(ph, m, start.t_s);
            Body c = start;
            try {
              deorbit(c, m, ph, alt, false, false);
              finish_phase(alt, c);
            } catch (const PhaseFailure& f) {
              alt.outcome = std::string("failed: ") + f.what();
            }
            res.transfer_alternatives.push_back(alt);
          }
        } else if (ph.kind == "decay") {
          decay(b, ph, pr);
        } else {
          throw InputError(sc.file, fmt::format("phase[{}].kind", i), ph.kind,
                           "transfer, chase, capture, deorbit or decay");
        }
      } catch (const PhaseFailure& f) {
        pr.outcome = std::string("failed: ") + f.what();
        finish_phase(pr, b);
        res.phases.push_back(pr);
        res.status = fmt::format("failed: {}: {}", ph.name, f.what());
        log(res.status);
        break;
      }
      if (skipped_below_mib > 0)
        pr.notes.push_back(fmt::format("{} corrections below the minimum impulse bit ({} N s) skipped",
                                       skipped_below_mib, sc.thruster.min_impulse_bit_n_s));
      skipped_below_mib = 0;
      finish_phase(pr, b);
      record(b);
      res.phases.push_back(pr);
      log(fmt::format("  {}: dv {:.3f} m/s, propellant {:.4f} kg, ends {}", ph.name, pr.dv_m_s, pr.propellant_kg,
                      format_iso8601_tt_s(fc.epoch_tt_s + pr.t_end_s, 0)));
      if (opt.phase_done) {
        // the phase's checkpoint: what it added to the result and where the next phase starts
        MissionCheckpoint c{pr,
                            {res.history.begin() + static_cast<std::ptrdiff_t>(history_mark), res.history.end()},
                            {res.transfer_alternatives.begin() + static_cast<std::ptrdiff_t>(alternatives_mark),
                             res.transfer_alternatives.end()},
                            b,
                            hold_aim,
                            joined,
                            at_capture};
        history_mark = res.history.size();
        alternatives_mark = res.transfer_alternatives.size();
        if (!opt.phase_done(i, encode_checkpoint(c))) throw MissionStopped(i + 1);
      }
    }
    feasibility();
    if (res.status == "completed") capture_sweep();
  }
};
}  // namespace

MissionResult run_mission(const Scenario& scenario, const RunOptions& options) {
  Mission m(scenario, options);
  m.run();
  return std::move(m.res);
}

}  // namespace lotus::studies
