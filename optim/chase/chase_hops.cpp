#include "optim/chase/chase_hops.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/constants/constants.hpp"
#include "core/errors/input_error.hpp"
#include "core/relative/cw.hpp"

namespace lotus::optim {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr const char* kWhere = "solve_chase";

/// The CW free motion as x(t) = A + B t + C cos(nt) + D sin(nt) + E t^2 per component (the state
/// transition matrix of core/relative/cw.hpp regrouped; Clohessy & Wiltshire 1960), with a
/// constant in-track acceleration f (the differential drag) added by its particular solution
/// x_f = (2 f / n^2)(nt - sin nt), y_f = (f / n^2)(4 (1 - cos nt) - 3/2 n^2 t^2) (zero at t = 0 with
/// zero rate; substituted into the CW equations it leaves f on the in-track one):
///   x = (4 x0 + 2 vy0/n) - (3 x0 + 2 vy0/n) cos + (vx0/n) sin
///   y = (y0 - 2 vx0/n) - (6 n x0 + 3 vy0) t + (2 vx0/n) cos + (6 x0 + 4 vy0/n) sin
///   z = z0 cos + (vz0/n) sin
struct CwCurve {
  Vec3<double> a, b, c, d, e;
  CwCurve(const Vec3<double>& r, const Vec3<double>& v, double n, double f = 0.0)
      : a{4 * r.x + 2 * v.y / n, r.y - 2 * v.x / n + 4 * f / (n * n), 0.0},
        b{2 * f / n, -6 * n * r.x - 3 * v.y, 0.0},
        c{-3 * r.x - 2 * v.y / n, 2 * v.x / n - 4 * f / (n * n), r.z},
        d{v.x / n - 2 * f / (n * n), 6 * r.x + 4 * v.y / n, v.z / n},
        e{0.0, -1.5 * f, 0.0} {}
  Vec3<double> at(double t, double cs, double sn) const { return a + t * b + cs * c + sn * d + (t * t) * e; }
  Vec3<double> at(double t, double n) const { return at(t, std::cos(n * t), std::sin(n * t)); }
};

/// v0+ of the in-plane CW two-impulse transfer r0 -> r1 in t (Phi_rv^-1 (r1 - Phi_rr r0)); z by
/// its own equation (0 when sin(nt) = 0 and no change is asked). NaN when singular.
Vec3<double> cw_departure(const Vec3<double>& r0, const Vec3<double>& r1, double n, double t, double v0z = 0.0) {
  const CwStm m = cw_stm(n, t);
  const Vec3<double> rhs = r1 - mul(m.rr, r0);
  const double a = m.rv[0][0], b = m.rv[0][1], c = m.rv[1][0], d = m.rv[1][1];
  const double det = a * d - b * c;
  if (!(std::abs(det) > 1e-14 * (a * a + b * b + c * c + d * d))) return {kNaN, kNaN, kNaN};
  // Cross-track: by its own equation where sin(nt) is not small (at half an orbit one impulse
  // cannot move the arrival's z); else no cross-track change (v0z kept).
  const double vz = std::abs(std::sin(n * t)) > 0.05 ? rhs.z / m.rv[2][2] : v0z;
  return {(d * rhs.x - b * rhs.y) / det, (-c * rhs.x + a * rhs.y) / det, vz};
}

double smooth_norm(const Vec3<double>& v) {
  // sqrt(|v|^2 + eps^2), eps = 1e-6 m/s: differentiable at 0, at most 1e-6 m/s per burn above |v|.
  return std::sqrt(norm2(v) + 1e-12);
}

struct Layout {
  int n_hops, n_out, n_in, n_holds;  // holds: the N - 1 free hold points
  std::size_t dim() const { return static_cast<std::size_t>(n_holds + n_hops); }
  std::size_t n_ineq() const { return static_cast<std::size_t>(std::max(n_holds - 1, 0) + 1 + n_out + n_in); }
};

Layout layout_of(const ChaseConfig& c) { return {c.hops(), c.hops_outside, c.hops_inside, c.hops() - 1}; }

void validate(const ChaseConfig& c, const ChaseSettings& s) {
  if (c.hops_outside < 1 || c.hops_outside > 10)
    throw InputError(kWhere, "hops_outside", std::to_string(c.hops_outside), "1 ... 10");
  if (c.hops_inside < 0 || c.hops_inside > 10)
    throw InputError(kWhere, "hops_inside", std::to_string(c.hops_inside), "0 ... 10");
  require_positive(kWhere, "final_m", s.final_m);
  if (!(s.start_m > s.final_m * s.min_ratio))
    throw InputError(kWhere, "start_m", to_text(s.start_m), "above final_m x min_ratio");
  if (!(s.keep_out_m >= 0.0)) throw InputError(kWhere, "keep_out_m", to_text(s.keep_out_m), ">= 0");
  if (s.keep_out_m > 0.0) {
    if (!(s.keep_out_m < s.start_m / s.min_ratio && s.keep_out_m > s.final_m * s.min_ratio))
      throw InputError(kWhere, "keep_out_m", to_text(s.keep_out_m),
                       "between final_m and start_m (by min_ratio), or 0 for no keep-out sphere");
    if (c.hops_inside < 1)
      throw InputError(kWhere, "hops_inside", "0", ">= 1 with a keep-out sphere (the final point is inside it)");
  } else if (c.hops_inside != 0) {
    throw InputError(kWhere, "hops_inside", std::to_string(c.hops_inside), "0 without a keep-out sphere");
  }
  if (!(s.corridor_half_angle_deg > 0.0 && s.corridor_half_angle_deg < 90.0))
    throw InputError(kWhere, "corridor_half_angle_deg", to_text(s.corridor_half_angle_deg), "in (0, 90) deg");
  if (!(s.min_ratio > 1.0)) throw InputError(kWhere, "min_ratio", to_text(s.min_ratio), "> 1");
  if (!(s.min_hop_orbits > 0.0 && s.min_hop_orbits < s.max_hop_orbits && s.max_hop_orbits < 1.0))
    throw InputError(kWhere, "min_hop_orbits, max_hop_orbits",
                     to_text(s.min_hop_orbits) + ", " + to_text(s.max_hop_orbits), "0 < min < max < 1");
  if (!(s.abort_horizon_s >= 0.0)) throw InputError(kWhere, "abort_horizon_s", to_text(s.abort_horizon_s), ">= 0");
  require_positive(kWhere, "max_time_s", s.max_time_s);
  require_positive(kWhere, "nl_sample_s", s.nl_sample_s);
  if (s.cw_samples_per_orbit < 16)
    throw InputError(kWhere, "cw_samples_per_orbit", std::to_string(s.cw_samples_per_orbit), ">= 16");
}

/// Hold points s_0 ... s_N from the decision vector.
std::vector<double> holds_of(const Layout& l, const ChaseSettings& s, std::span<const double> x) {
  std::vector<double> h(static_cast<std::size_t>(l.n_hops + 1));
  h.front() = s.start_m;
  for (int k = 1; k < l.n_hops; ++k) h[static_cast<std::size_t>(k)] = std::exp(x[static_cast<std::size_t>(k - 1)]);
  h.back() = s.final_m;
  return h;
}

/// The CW legs of a plan: departure position and velocity and arrival velocity of each hop.
struct CwLeg {
  Vec3<double> r0, v_dep, r1, v_arr, dv;
};

std::vector<CwLeg> cw_legs(const std::vector<double>& holds, const std::vector<double>& tau_s, const Vec3<double>& e,
                           double n) {
  std::vector<CwLeg> legs(tau_s.size());
  Vec3<double> v_in{0.0, 0.0, 0.0};  // at rest at the start
  for (std::size_t k = 0; k < tau_s.size(); ++k) {
    CwLeg& g = legs[k];
    g.r0 = holds[k] * e;
    g.r1 = holds[k + 1] * e;
    g.v_dep = cw_departure(g.r0, g.r1, n, tau_s[k]);
    g.v_arr = cw_propagate({g.r0, g.v_dep}, n, tau_s[k]).v;
    g.dv = g.v_dep - v_in;
    v_in = g.v_arr;
  }
  return legs;
}

/// The soft maximum (rho = 200) over the path, sampled, of (off-axis - tan(angle) along-axis) /
/// scale: a smooth upper bound of the largest value.
double corridor_value(const CwCurve& cv, double n, double tau, const Vec3<double>& e, double tan_a, double scale) {
  constexpr int kSamples = 64;
  constexpr double kRho = 200.0;
  std::array<double, kSamples + 1> v{};
  double worst = -std::numeric_limits<double>::infinity();
  for (int j = 0; j <= kSamples; ++j) {
    const Vec3<double> r = cv.at(tau * j / kSamples, n);
    const double along = dot(r, e);
    const double off = std::sqrt(norm2(r - along * e) + 1e-12 * scale * scale);
    v[static_cast<std::size_t>(j)] = (off - tan_a * along) / scale;
    worst = std::max(worst, v[static_cast<std::size_t>(j)]);
  }
  double sum = 0.0;
  for (double x : v) sum += std::exp(kRho * (x - worst));
  return worst + std::log(sum) / kRho;
}

}  // namespace

std::string_view to_string(Approach a) {
  switch (a) {
    case Approach::vbar_behind: return "vbar-behind";
    case Approach::vbar_ahead: return "vbar-ahead";
    case Approach::rbar_below: return "rbar-below";
  }
  return "?";
}

Approach parse_approach(std::string_view name, const std::string& where) {
  for (Approach a : {Approach::vbar_behind, Approach::vbar_ahead, Approach::rbar_below})
    if (name == to_string(a)) return a;
  throw InputError(where, "approach", std::string(name), "vbar-behind, vbar-ahead or rbar-below");
}

Vec3<double> approach_axis(Approach a) {
  switch (a) {
    case Approach::vbar_behind: return {0.0, -1.0, 0.0};
    case Approach::vbar_ahead: return {0.0, 1.0, 0.0};
    case Approach::rbar_below: return {-1.0, 0.0, 0.0};
  }
  return {0.0, -1.0, 0.0};
}

namespace {

struct DriftDistance {
  double min_m = 0.0;       ///< least distance (samples refined by golden section)
  double soft_min_m = 0.0;  ///< smooth lower bound: -1/rho ln sum exp(-rho d_j) over the samples
};

/// The CW free drift from (r0, v0) with in-track acceleration f over [0, span_s]: its least
/// distance and the soft minimum (Kreisselmeier-Steinhauser aggregate) the smooth problem takes.
DriftDistance cw_drift_distance(const Vec3<double>& r0_m, const Vec3<double>& v0_m_s, double n_rad_s, double f_m_s2,
                                double span_s, int samples_per_orbit, double rho_per_m) {
  const CwCurve cv(r0_m, v0_m_s, n_rad_s, f_m_s2);
  const double period = two_pi / n_rad_s;
  const int m = std::max(2, static_cast<int>(std::ceil(span_s / period * samples_per_orbit)));
  const double dt = span_s / m;
  // cos and sin of n j dt by the rotation recurrence, re-seeded every 64 samples.
  const double cd = std::cos(n_rad_s * dt), sd = std::sin(n_rad_s * dt);
  thread_local std::vector<double> dist;
  dist.resize(static_cast<std::size_t>(m + 1));
  double best = std::numeric_limits<double>::infinity();
  int jbest = 0;
  double cs = 1.0, sn = 0.0;
  for (int j = 0; j <= m; ++j) {
    if (j % 64 == 0) {
      cs = std::cos(n_rad_s * j * dt);
      sn = std::sin(n_rad_s * j * dt);
    }
    const double dj = norm(cv.at(j * dt, cs, sn));
    dist[static_cast<std::size_t>(j)] = dj;
    if (dj < best) {
      best = dj;
      jbest = j;
    }
    const double c2 = cs * cd - sn * sd;
    sn = sn * cd + cs * sd;
    cs = c2;
  }
  DriftDistance out;
  double sum = 0.0;
  for (double dj : dist) {
    const double z = rho_per_m * (dj - best);
    if (z < 40.0) sum += std::exp(-z);
  }
  out.soft_min_m = best - std::log(sum) / rho_per_m;
  // Golden section on the exact curve over the bracket of the best sample.
  double lo = std::max(0.0, (jbest - 1) * dt), hi = std::min(span_s, (jbest + 1) * dt);
  auto fn = [&](double t) { return norm2(cv.at(t, n_rad_s)); };
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo), f1 = fn(x1), f2 = fn(x2);
  for (int it = 0; it < 40; ++it) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = fn(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = fn(x2);
    }
  }
  out.min_m = std::sqrt(std::min({best * best, f1, f2}));
  return out;
}

}  // namespace

double cw_min_distance_m(const Vec3<double>& r0_m, const Vec3<double>& v0_m_s, double n_rad_s, double span_s,
                         int samples_per_orbit, double f_m_s2) {
  return cw_drift_distance(r0_m, v0_m_s, n_rad_s, f_m_s2, span_s, samples_per_orbit, 1.0).min_m;
}

double differential_in_track_m_s2(const ChaseStart& start) {
  // Both bodies' accelerations at the debris's state, each with its own forces and mass: the
  // gravity terms cancel, what is left is the difference of the surface forces (drag, SRP).
  auto accel = [&](const ForceModel& fm, double mass) {
    OrbitSystem<double> sys;
    sys.forces = fm;
    sys.epoch_tt_s = start.flight.epoch_tt_s;
    const ode::Vec<double, 7> y{start.target.r_km.x,
                                start.target.r_km.y,
                                start.target.r_km.z,
                                start.target.v_km_s.x,
                                start.target.v_km_s.y,
                                start.target.v_km_s.z,
                                mass};
    sys.on_start(true, start.t_s, y);
    ode::Vec<double, 7> dy{};
    sys.rhs(start.t_s, y, dy);
    return Vec3<double>{dy[3], dy[4], dy[5]};
  };
  const Vec3<double> da =
      accel(start.flight.chaser_forces, start.chaser_mass_kg) - accel(start.flight.target_forces, start.target_mass_kg);
  return dot(da, ric_basis(start.target.r_km, start.target.v_km_s).i_hat) * 1e3;
}

std::vector<double> chase_initial_guess(const ChaseConfig& config, const ChaseSettings& s, int variant) {
  if (variant < 0 || variant >= kStarts)
    throw InputError("chase_initial_guess", "variant", std::to_string(variant), "0 ... " + std::to_string(kStarts - 1));
  constexpr double kOut[kStarts] = {0.5, 0.35, 0.7}, kIn[kStarts] = {0.1, 0.06, 0.15};
  const Layout l = layout_of(config);
  std::vector<double> x(l.dim());
  const bool kos = s.keep_out_m > 0.0;
  // Outside: geometric from start_m down to 1.2 R; inside: from R / 1.2 down to final_m.
  const double out_end = kos ? 1.2 * s.keep_out_m : s.final_m;
  for (int k = 1; k < l.n_hops; ++k) {
    double h;
    if (k <= l.n_out) {
      const double f = static_cast<double>(k) / l.n_out;
      h = s.start_m * std::pow(out_end / s.start_m, f);
    } else {
      const double in_start = s.keep_out_m / 1.2;
      h = in_start * std::pow(s.final_m / in_start, static_cast<double>(k - l.n_out - 1) / l.n_in);
    }
    x[static_cast<std::size_t>(k - 1)] = std::log(h);
  }
  for (int k = 0; k < l.n_hops; ++k)
    x[static_cast<std::size_t>(l.n_holds + k)] =
        std::clamp(k < l.n_out ? kOut[variant] : kIn[variant], s.min_hop_orbits, s.max_hop_orbits);
  return x;
}

Problem chase_cw_problem(const ChaseConfig& config, const ChaseSettings& s, double n_rad_s, double f_in_track_m_s2,
                         const std::vector<double>& abort_offset_m, const std::vector<double>& corridor_offset) {
  validate(config, s);
  require_positive(kWhere, "n_rad_s", n_rad_s);
  const Layout l = layout_of(config);
  const double period = two_pi / n_rad_s;
  const bool kos = s.keep_out_m > 0.0;
  const double ln_ratio = std::log(s.min_ratio);
  ProblemDefinition d;
  d.name = "chase hops";
  for (int k = 1; k < l.n_hops; ++k) {
    if (!kos) {
      d.lower.push_back(std::log(s.final_m) + ln_ratio);
      d.upper.push_back(std::log(s.start_m) - ln_ratio);
    } else if (k <= l.n_out) {
      d.lower.push_back(std::log(s.keep_out_m));
      d.upper.push_back(std::log(s.start_m) - ln_ratio);
    } else {
      d.lower.push_back(std::log(s.final_m) + ln_ratio);
      d.upper.push_back(std::log(s.keep_out_m));
    }
  }
  for (int k = 0; k < l.n_hops; ++k) {
    d.lower.push_back(s.min_hop_orbits);
    d.upper.push_back(s.max_hop_orbits);
  }
  d.n_inequalities = l.n_ineq();
  const Vec3<double> e = approach_axis(config.approach);
  const double tan_a = std::tan(s.corridor_half_angle_deg * std::numbers::pi / 180.0);
  const double rho_abort = kos ? 50.0 / s.keep_out_m : 1.0;
  std::vector<double> ab = abort_offset_m, co = corridor_offset;
  ab.resize(static_cast<std::size_t>(l.n_out), 0.0);
  co.resize(static_cast<std::size_t>(l.n_in), 0.0);
  d.fitness = [=](std::span<const double> x) {
    const std::vector<double> holds = holds_of(l, s, x);
    std::vector<double> tau(static_cast<std::size_t>(l.n_hops));
    for (int k = 0; k < l.n_hops; ++k)
      tau[static_cast<std::size_t>(k)] = x[static_cast<std::size_t>(l.n_holds + k)] * period;
    const std::vector<CwLeg> legs = cw_legs(holds, tau, e, n_rad_s);
    std::vector<double> f;
    f.reserve(1 + l.n_ineq());
    double dv = 0.0;
    for (const CwLeg& g : legs) dv += smooth_norm(g.dv);
    dv += smooth_norm(legs.back().v_arr);  // the stop at the final point
    f.push_back(dv);
    for (int k = 1; k + 1 < l.n_hops; ++k)  // ln s_{k+1} - ln s_k <= -ln(min_ratio)
      f.push_back(x[static_cast<std::size_t>(k)] - x[static_cast<std::size_t>(k - 1)] + ln_ratio);
    double total = 0.0;
    for (double t : tau) total += t;
    f.push_back((total - s.max_time_s) / period);
    for (int k = 0; k < l.n_out; ++k) {
      const CwLeg& g = legs[static_cast<std::size_t>(k)];
      const double span = tau[static_cast<std::size_t>(k)] + s.abort_horizon_s;
      const double dmin =
          kos ? cw_drift_distance(g.r0, g.v_dep, n_rad_s, f_in_track_m_s2, span, s.cw_samples_per_orbit, rho_abort)
                    .soft_min_m
              : 0.0;
      f.push_back(kos ? (s.keep_out_m + ab[static_cast<std::size_t>(k)] - dmin) / s.keep_out_m : -1.0);
    }
    for (int k = l.n_out; k < l.n_hops; ++k) {
      const CwLeg& g = legs[static_cast<std::size_t>(k)];
      const CwCurve cv(g.r0, g.v_dep, n_rad_s);
      f.push_back(
          corridor_value(cv, n_rad_s, tau[static_cast<std::size_t>(k)], e, tan_a, holds[static_cast<std::size_t>(k)]) +
          co[static_cast<std::size_t>(k - l.n_out)]);
    }
    return f;
  };
  return Problem(std::move(d));
}

CartesianState<double> at_rest_relative(const CartesianState<double>& target, const Vec3<double>& pos_m) {
  const RicBasis<double> b = ric_basis(target.r_km, target.v_km_s);
  const Vec3<double> dr = ric_to_inertial(b, pos_m) * 1e-3;
  const Vec3<double> omega = cross(target.r_km, target.v_km_s) / norm2(target.r_km);
  return {target.r_km + dr, target.v_km_s + cross(omega, dr)};
}

namespace {

/// The inertial impulse (km/s) that changes the relative velocity (debris RIC, m/s) by dv_ric.
Vec3<double> inertial_of(const PairState& s, const Vec3<double>& dv_ric_m_s) {
  return ric_to_inertial(ric_basis(s.target.s.r_km, s.target.s.v_km_s), dv_ric_m_s) * 1e-3;
}

/// Least distance of a sampled flight: the smallest sample, refined by the parabola through it
/// and its neighbours (in d^2 against t).
struct MinTracker {
  double t[3] = {0, 0, 0}, d2[3] = {0, 0, 0};
  int count = 0;
  double best = std::numeric_limits<double>::infinity();
  void add(double tt, double dd2) {
    t[0] = t[1];
    t[1] = t[2];
    t[2] = tt;
    d2[0] = d2[1];
    d2[1] = d2[2];
    d2[2] = dd2;
    ++count;
    best = std::min(best, dd2);
    if (count >= 3 && d2[1] <= d2[0] && d2[1] <= d2[2]) {
      // vertex of the parabola through three equally spaced samples
      const double den = d2[0] - 2.0 * d2[1] + d2[2];
      if (den > 0.0) {
        const double v = d2[1] - (d2[2] - d2[0]) * (d2[2] - d2[0]) / (8.0 * den);
        best = std::min(best, std::max(v, 0.0));
      }
    }
  }
  double min_m() const { return std::sqrt(best); }
};

}  // namespace

ChasePlan fly_chase_plan(const ChaseStart& start, const ChaseConfig& config, const ChaseSettings& s,
                         const std::vector<double>& hold_m, const std::vector<double>& duration_s) {
  validate(config, s);
  const std::size_t nh = static_cast<std::size_t>(config.hops());
  if (hold_m.size() != nh + 1 || duration_s.size() != nh)
    throw InputError("fly_chase_plan", "hold_m, duration_s",
                     std::to_string(hold_m.size()) + ", " + std::to_string(duration_s.size()),
                     "hops + 1 and hops entries");
  ChasePlan plan;
  plan.config = config;
  plan.settings = s;
  plan.hold_m = hold_m;
  plan.duration_s = duration_s;
  const double a = cartesian_to_keplerian(start.target, start.mu_km3_s2).a_km;
  const double n = std::sqrt(start.mu_km3_s2 / (a * a * a));
  plan.period_s = two_pi / n;
  plan.f_in_track_m_s2 = differential_in_track_m_s2(start);
  const Vec3<double> e = approach_axis(config.approach);
  const double tan_a = std::tan(s.corridor_half_angle_deg * std::numbers::pi / 180.0);
  const bool kos = s.keep_out_m > 0.0;
  PairState st;
  st.t_s = start.t_s;
  st.target = {start.target, start.target_mass_kg};
  st.chaser = {at_rest_relative(start.target, hold_m[0] * e), start.chaser_mass_kg};
  plan.abort_safe = true;
  plan.corridor_met = true;
  for (std::size_t k = 0; k < nh; ++k) {
    HopRecord h;
    h.t_start_s = st.t_s;
    h.duration_s = duration_s[k];
    h.from_m = hold_m[k];
    h.to_m = hold_m[k + 1];
    h.inside = kos && static_cast<int>(k) >= config.hops_outside;
    const double tf = st.t_s + duration_s[k];
    const Vec3<double> aim = hold_m[k + 1] * e;
    const RelativeState<double> rel0 = relative_m(st);
    // First guess: CW from the measured relative state.
    const Vec3<double> v_dep = cw_departure(rel0.pos_ric, aim, n, duration_s[k], rel0.vel_ric.z);
    Vec3<double> dv_ric = v_dep - rel0.vel_ric;
    const CwStm m = cw_stm(n, duration_s[k]);
    const bool fix_z = std::abs(std::sin(n * duration_s[k])) > 0.05;
    PairState arrived;
    for (int it = 0; it < 10; ++it) {
      PairState burned = st;
      burned.chaser.s.v_km_s += inertial_of(st, dv_ric);
      arrived = fly_pair(start.flight, burned, tf);
      const Vec3<double> miss = relative_m(arrived).pos_ric - aim;
      h.arrival_miss_m = norm(miss);
      h.newton_iterations = it + 1;
      // Converged at 0.1 mm (in-plane only where z cannot be targeted: sin(n tau) small).
      if ((fix_z ? h.arrival_miss_m : std::hypot(miss.x, miss.y)) < 1e-4) break;
      // Newton step with the CW Jacobian d r(tf) / d v0 = Phi_rv (in-plane 2x2, z alone).
      const double aa = m.rv[0][0], bb = m.rv[0][1], cc = m.rv[1][0], dd = m.rv[1][1];
      const double det = aa * dd - bb * cc;
      dv_ric -= Vec3<double>{(dd * miss.x - bb * miss.y) / det, (-cc * miss.x + aa * miss.y) / det,
                             fix_z ? miss.z / m.rv[2][2] : 0.0};
    }
    h.dv_ric_m_s = dv_ric;
    h.dv_m_s = norm(dv_ric);
    PairState burned = st;
    burned.chaser.s.v_km_s += inertial_of(st, dv_ric);
    if (!h.inside && kos) {
      // Abort: the burn at tf fails; the drift goes on for abort_horizon_s.
      MinTracker mt;
      fly_pair(start.flight, burned, tf + s.abort_horizon_s, s.nl_sample_s,
               [&](double t, const RelativeState<double>& r) { mt.add(t, norm2(r.pos_ric)); });
      h.abort_min_m = mt.min_m();
      h.abort_min_cw_m = cw_min_distance_m(rel0.pos_ric, rel0.vel_ric + dv_ric, n, duration_s[k] + s.abort_horizon_s,
                                           s.cw_samples_per_orbit, plan.f_in_track_m_s2);
      if (h.abort_min_m < s.keep_out_m) plan.abort_safe = false;
    }
    if (h.inside) {
      double worst = -std::numeric_limits<double>::infinity();
      const double dt = std::min(s.nl_sample_s, duration_s[k] / 64.0);
      fly_pair(start.flight, burned, tf, dt, [&](double, const RelativeState<double>& r) {
        const double along = dot(r.pos_ric, e);
        worst = std::max(worst, (norm(r.pos_ric - along * e) - tan_a * along) / hold_m[k]);
      });
      h.corridor = worst;
      if (worst > 0.0) plan.corridor_met = false;
    }
    st = arrived;
    plan.dv_m_s += h.dv_m_s;
    plan.time_s += duration_s[k];
    plan.hops.push_back(h);
  }
  // Stop: the relative velocity to zero.
  const RelativeState<double> rel = relative_m(st);
  plan.stop_dv_m_s = norm(rel.vel_ric);
  st.chaser.s.v_km_s += inertial_of(st, -1.0 * rel.vel_ric);
  plan.dv_m_s += plan.stop_dv_m_s;
  const RelativeState<double> fin = relative_m(st);
  plan.final_pos_m = fin.pos_ric;
  plan.final_vel_m_s = fin.vel_ric;
  const double along = dot(fin.pos_ric, e);
  plan.box_met = std::abs(along - s.final_m) <= s.box_axis_tol_m && norm(fin.pos_ric - along * e) <= s.box_off_axis_m &&
                 norm(fin.vel_ric) <= s.box_speed_m_s;
  return plan;
}

std::vector<double> decision_vector(const ChasePlan& plan) {
  std::vector<double> x;
  for (std::size_t k = 1; k + 1 < plan.hold_m.size(); ++k) x.push_back(std::log(plan.hold_m[k]));
  for (double d : plan.duration_s) x.push_back(d / plan.period_s);
  return x;
}

ChasePlan solve_chase(const ChaseStart& start, const ChaseConfig& config, const ChaseSettings& s) {
  validate(config, s);
  require_positive(kWhere, "mu_km3_s2", start.mu_km3_s2);
  require_positive(kWhere, "chaser_mass_kg", start.chaser_mass_kg);
  require_positive(kWhere, "target_mass_kg", start.target_mass_kg);
  const double a = cartesian_to_keplerian(start.target, start.mu_km3_s2).a_km;
  const double n = std::sqrt(start.mu_km3_s2 / (a * a * a));
  const double period = two_pi / n;
  const double f = differential_in_track_m_s2(start);
  const Layout l = layout_of(config);
  std::size_t iterations = 0;
  // One start: Ipopt on the CW problem, the nonlinear flight, and the corrections.
  auto from = [&](int variant) {
    std::vector<double> ab(static_cast<std::size_t>(l.n_out), 0.0), co(static_cast<std::size_t>(l.n_in), 0.0);
    IpoptOptions io;
    io.x0 = variant < kStarts ? chase_initial_guess(config, s, variant) : s.warm_start;
    if (variant == kStarts) {  // clamp the warm start into this problem's box
      const Problem box = chase_cw_problem(config, s, n, f);
      for (std::size_t k = 0; k < io.x0.size(); ++k) io.x0[k] = std::clamp(io.x0[k], box.lower()[k], box.upper()[k]);
    }
    io.tol = 1e-7;
    io.constr_viol_tol = 1e-4;  // the rows are normalised: 2 cm of abort distance at R = 200 m
    io.max_iter = s.max_iter;
    io.print_level = s.print_level;
    ChasePlan plan;
    for (int pass = 0; pass <= s.max_corrections; ++pass) {
      const Problem p = chase_cw_problem(config, s, n, f, ab, co);
      const IpoptResult r = ipopt_solve(p, io);
      iterations += r.iterations;
      const std::vector<double> holds = holds_of(l, s, r.x);
      std::vector<double> tau(static_cast<std::size_t>(l.n_hops));
      for (int k = 0; k < l.n_hops; ++k)
        tau[static_cast<std::size_t>(k)] = r.x[static_cast<std::size_t>(l.n_holds + k)] * period;
      plan = fly_chase_plan(start, config, s, holds, tau);
      plan.status = r.feasible ? r.status : (converged(r.status) ? IpoptStatus::infeasible_problem_detected : r.status);
      plan.dv_cw_m_s = r.fitness.empty() ? kNaN : r.fitness[0];
      plan.corrections = pass;
      if (!converged(plan.status)) {
        plan.message = std::string("ipopt: ") + std::string(to_string(plan.status));
        break;
      }
      if (plan.abort_safe && plan.corridor_met) break;
      // Tighten what the nonlinear flight violated, by the shortfall plus the margin.
      bool changed = false;
      for (int k = 0; k < l.n_out; ++k) {
        const HopRecord& h = plan.hops[static_cast<std::size_t>(k)];
        if (s.keep_out_m > 0.0 && h.abort_min_m < s.keep_out_m) {
          ab[static_cast<std::size_t>(k)] += s.keep_out_m - h.abort_min_m + s.margin_m;
          changed = true;
        }
      }
      for (int k = 0; k < l.n_in; ++k) {
        const HopRecord& h = plan.hops[static_cast<std::size_t>(l.n_out + k)];
        if (h.corridor > 0.0) {
          co[static_cast<std::size_t>(k)] += h.corridor + 1e-3;
          changed = true;
        }
      }
      io.x0 = r.x;
      plan.message = "nonlinear check violated after the last correction";
      if (!changed) break;
    }
    if (plan.accepted())
      plan.message = "accepted";
    else if (plan.message.empty())
      plan.message = !plan.box_met ? "final box missed" : "constraint violated";
    return plan;
  };
  // The problem has local optima and kinks (the drift's closest approach can jump from one
  // revolution to another): three starts, the cheapest accepted plan kept (else the first).
  ChasePlan best;
  if (!s.warm_start.empty() && s.warm_start.size() != l.dim())
    throw InputError(kWhere, "warm_start", std::to_string(s.warm_start.size()) + " entries",
                     std::to_string(l.dim()) + " (the decision vector of this configuration)");
  const int starts = kStarts + (s.warm_start.empty() ? 0 : 1);
  for (int variant = 0; variant < starts; ++variant) {
    ChasePlan p = from(variant);
    if (variant == 0 || (p.accepted() && (!best.accepted() || p.dv_m_s < best.dv_m_s))) best = std::move(p);
  }
  best.iterations = iterations;
  return best;
}

}  // namespace lotus::optim
