// The Q-law (core/guidance/qlaw.hpp, qlaw_keplerian.hpp, core/dynamics/guided_system.hpp): analytic gradient and
// thrust direction against brute force, maximum rates, the singularities, the GTO-GEO (pyqlaw) and
// Petropoulos case-A references, a property test over random LEO transfers, SIMD lanes and input
// validation. Each assertion names its source and tolerance; each test prints what it measured.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include "core/dynamics/guided_system.hpp"
#include "core/frames/ric.hpp"
#include "core/guidance/qlaw.hpp"
#include "core/dynamics/guided_system.hpp"
#include "core/guidance/qlaw_keplerian.hpp"
#include "core/integrators/held_engine.hpp"
#include "core/maneuvers/impulsive.hpp"
#include "core/propulsion/thruster.hpp"

using namespace lotus;

namespace {

constexpr double kMuEarth = 398600.4418;
constexpr double kRe = 6378.137;

CartesianState<double> from_mee_a(const MeeA<double>& m, double mu) { return mee_to_cartesian(mee_a_to_mee(m), mu); }

std::array<double, 7> y_of(const CartesianState<double>& s, double m) {
  return {s.r_km.x, s.r_km.y, s.r_km.z, s.v_km_s.x, s.v_km_s.y, s.v_km_s.z, m};
}

CartesianState<double> state_of(const ode::Vec<double, 7>& y) { return {{y[0], y[1], y[2]}, {y[3], y[4], y[5]}}; }

/// dQn/dv . u (u inertial, unit) by a central difference of Q over the Cartesian velocity: the
/// direct definition of "dQ/dt per unit thrust acceleration along u", independent of the law's
/// Gauss equations and of its gradient.
template <class Law>
double qdot_fd(const Law& law, const CartesianState<double>& s, const Vec3<double>& u) {
  const double eps = 1e-6 * norm(s.v_km_s);
  const CartesianState<double> sp{s.r_km, s.v_km_s + eps * u}, sm{s.r_km, s.v_km_s - eps * u};
  return (law.value(law.elements(sp)).q - law.value(law.elements(sm)).q) / (2.0 * eps);
}

/// Richardson-extrapolated central difference (4th order) of f at x with step h.
template <class F>
double rich(F&& f, double h) {
  const double d1 = (f(h) - f(-h)) / (2.0 * h);
  const double d2 = (f(0.5 * h) - f(-0.5 * h)) / h;
  return (4.0 * d2 - d1) / 3.0;
}

/// The GTO-GEO case (canonical units, mu = 1, 1 length unit = GEO radius): pyqlaw's
/// examples/test_GTO2GEO.py (Y. Shimane), with lotus's names.
QLawConfig gto_geo_config(int samples) {
  QLawConfig c;
  c.mu_km3_s2 = 1.0;
  c.target = {1.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  c.weights = {3.0, 1.0, 1.0, 1.0, 1.0};
  c.tolerances = {1e-3, 1e-3, 1e-3, 1e-3, 1e-3};
  c.shaping = {3.0, 4.0, 2.0, 0.01, 1.0, 1.0, 0.1};
  c.coasting = {0.2, 0.3, samples};
  return c;
}

const Keplerian<double> kGto0{0.578004933118300, 0.730089040252759, 0.401425727958696,
                              1.745329251994330, 4.712388980384690, 0.401425727958696};

}  // namespace

// ---- 1. analytic gradient ------------------------------------------------------------------

TEST(QLawGradient, EquinoctialMatchesCentralDifference) {
  // Source: the definition dQ/dz (Q as written in qlaw.hpp). Tolerance 1e-6 relative to
  // max(|dQ/dz_i|, 1e-3 max_j |dQ/dz_j|) (the 1e-6); 4th-order central differences with
  // step 1e-4 (a relative, f..k absolute) are accurate to ~1e-10.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 24; ++trial) {
    QLawConfig c;
    c.mu_km3_s2 = 1.0;
    c.target = {1.0 + 0.3 * u(rng), 0.05 * u(rng), 0.05 * u(rng), 0.1 * u(rng), 0.1 * u(rng), 0.0};
    for (auto& w : c.weights) w = 1.5 + u(rng);
    c.shaping = {3.0, 4.0, 2.0, 0.01, 3.0, 1.0, 0.4};  // the periapsis penalty is active
    c.exact_hk_max = (trial % 2) == 1;
    const QLaw law(c);
    const double e = 0.7 * (0.5 + 0.5 * u(rng)), w = 3.0 * u(rng);
    const MeeA<double> m{1.0 + 0.5 * u(rng), e * std::cos(w), e * std::sin(w),
                         0.4 * u(rng),       0.4 * u(rng),    3.0 * u(rng)};
    const auto an = law.value(QLaw::elements(m)).grad;
    const double z0[5] = {m.a_km, m.f, m.g, m.h, m.k};
    double fd[5], gmax = 0.0;
    for (int i = 0; i < 5; ++i) {
      auto q = [&](double dz) {
        double z[5] = {z0[0], z0[1], z0[2], z0[3], z0[4]};
        z[i] += dz;
        return law.value(QLaw::elements(MeeA<double>{z[0], z[1], z[2], z[3], z[4], m.L})).q;
      };
      fd[i] = rich(q, i == 0 ? 1e-4 * m.a_km : 1e-4);
      gmax = std::max(gmax, std::abs(fd[i]));
    }
    for (int i = 0; i < 5; ++i) {
      const double rel = std::abs(an[i] - fd[i]) / std::max(std::abs(fd[i]), 1e-3 * gmax);
      worst = std::max(worst, rel);
      EXPECT_LT(rel, 1e-6) << "trial " << trial << " element " << i << ": analytic " << an[i] << " difference "
                           << fd[i];
    }
  }
  std::printf("equinoctial Q gradient: worst relative difference to 4th-order FD %.2e (24 states)\n", worst);
}

TEST(QLawGradient, KeplerianMatchesCentralDifference) {
  // As above for the classical variant (the cubic for the argp rate included), at states away
  // from the kinks of |cos argp|, |sin argp|, |raan - raan_t|, |argp - argp_t| and from the floors.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  int done = 0;
  while (done < 24) {
    QLawKeplerianConfig c;
    c.mu_km3_s2 = 1.0;
    c.target = {1.0 + 0.3 * u(rng), 0.2 + 0.1 * u(rng), 1.0 + 0.5 * u(rng), 3.0 * u(rng), 3.0 * u(rng), 0.0};
    for (auto& w : c.weights) w = 1.5 + u(rng);
    c.shaping = {3.0, 4.0, 2.0, 0.05, 3.0, 1.0, 0.4};
    const QLawKeplerian law(c);
    const Keplerian<double> k{1.0 + 0.5 * u(rng), 0.4 + 0.35 * u(rng), 1.5 + 1.3 * u(rng),
                              3.0 * u(rng),       3.0 * u(rng),        3.0 * u(rng)};
    const double kink =
        std::min({std::abs(std::cos(k.argp)), std::abs(std::sin(k.argp)), std::abs(std::sin(k.raan - c.target.raan)),
                  std::abs(std::sin(k.argp - c.target.argp)), std::abs(std::cos(k.i))});
    if (kink < 0.05) continue;
    ++done;
    const auto an = law.value(QLawKeplerian::elements(k)).grad;
    const double z0[5] = {k.a_km, k.e, k.i, k.raan, k.argp};
    double fd[5], gmax = 0.0;
    for (int i = 0; i < 5; ++i) {
      auto q = [&](double dz) {
        double z[5] = {z0[0], z0[1], z0[2], z0[3], z0[4]};
        z[i] += dz;
        return law.value(QLawKeplerian::elements(Keplerian<double>{z[0], z[1], z[2], z[3], z[4], k.ta})).q;
      };
      fd[i] = rich(q, i == 0 ? 1e-4 * k.a_km : 1e-4);
      gmax = std::max(gmax, std::abs(fd[i]));
    }
    for (int i = 0; i < 5; ++i) {
      const double rel = std::abs(an[i] - fd[i]) / std::max(std::abs(fd[i]), 1e-3 * gmax);
      worst = std::max(worst, rel);
      EXPECT_LT(rel, 1e-6) << "state " << done << " element " << i << ": analytic " << an[i] << " difference " << fd[i];
    }
  }
  std::printf("classical Q gradient: worst relative difference to 4th-order FD %.2e (24 states)\n", worst);
}

// ---- 1b. thrust direction ------------------------------------------------------------------

namespace {
/// Checks, for one law and state: D against dQ/dv by differences along R, I, C; the law's
/// direction against a 1-degree (alpha, beta) grid of directional derivatives; the angle
/// convention of ric_direction_from_angles. Returns the margin (grid min - law) / |grid min|.
template <class Law, class Oe>
double check_direction(const Law& law, const CartesianState<double>& s, const Oe& oe, double& d_err) {
  const RicBasis<double> b = ric_basis(s.r_km, s.v_km_s);
  const Vec3<double> d = law.d_vector(oe);
  const Vec3<double> d_fd{qdot_fd(law, s, b.r_hat), qdot_fd(law, s, b.i_hat), qdot_fd(law, s, b.c_hat)};
  d_err = std::max(d_err, norm(d - d_fd) / norm(d));
  const Vec3<double> u = law.command(s, 1.0, 1.0).dir_ric;
  // alpha = atan2(-D_R, -D_I), beta = atan(-D_C / sqrt(D_R^2 + D_I^2)) give the same unit vector
  const double alpha = std::atan2(-d.x, -d.y), beta = std::atan(-d.z / std::hypot(d.x, d.y));
  const Vec3<double> ua = ric_direction_from_angles(alpha, beta);
  EXPECT_LT(norm(ua - u), 1e-12);  // same vector up to rounding
  const double q_law = qdot_fd(law, s, ric_to_inertial(b, u));
  double q_min = std::numeric_limits<double>::infinity();
  for (int ia = 0; ia < 360; ++ia)
    for (int ib = 0; ib <= 180; ++ib) {
      const double al = (ia - 180) * rad_per_deg, be = (ib - 90) * rad_per_deg;
      q_min = std::min(q_min, qdot_fd(law, s, ric_to_inertial(b, ric_direction_from_angles(al, be))));
    }
  // the law's direction is the exact minimiser: never above the grid minimum (tolerance 1e-6 of
  // |dQ/dt|, far above the differences' noise of ~1e-10)
  EXPECT_LE(q_law, q_min + 1e-6 * std::abs(q_min));
  return (q_min - q_law) / std::abs(q_min);
}
}  // namespace

TEST(QLawDirection, MinimisesQdotAgainstBruteForceGrid) {
  // Source: Petropoulos 2004 eq. 8-9: dQ/dt = F (D . u) is least at u = -D/|D|. D is checked
  // against dQ/dv by central differences of Q along R, I, C (1e-6 relative: it validates the
  // Gauss equations and the gradient together), the direction against 65160 grid directions.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double d_err = 0.0, margin_min = 1.0;
  QLawConfig c = gto_geo_config(36);
  c.target = {1.0, 0.02, -0.01, 0.05, -0.03, 0.0};
  c.weights = {3.0, 1.0, 2.0, 1.0, 0.5};
  const QLaw law(c);
  for (int t = 0; t < 5; ++t) {
    const double e = 0.6 * (0.5 + 0.5 * u(rng)), w = 3.0 * u(rng);
    const MeeA<double> m{0.8 + 0.4 * u(rng), e * std::cos(w), e * std::sin(w),
                         0.3 * u(rng),       0.3 * u(rng),    3.0 * u(rng)};
    const CartesianState<double> s = from_mee_a(m, 1.0);
    margin_min = std::min(margin_min, check_direction(law, s, law.elements(s), d_err));
  }
  QLawKeplerianConfig kc;
  kc.mu_km3_s2 = 1.0;
  kc.target = {1.2, 0.1, 0.6, 1.0, 2.0, 0.0};
  kc.weights = {1.0, 2.0, 1.0, 0.5, 0.5};
  kc.shaping = c.shaping;
  const QLawKeplerian klaw(kc);
  for (int t = 0; t < 5; ++t) {
    const Keplerian<double> k{0.8 + 0.4 * u(rng), 0.4 + 0.3 * u(rng), 1.0 + 0.8 * u(rng),
                              3.0 * u(rng),       3.0 * u(rng),       3.0 * u(rng)};
    const CartesianState<double> s = keplerian_to_cartesian(k, 1.0);
    margin_min = std::min(margin_min, check_direction(klaw, s, klaw.elements(s), d_err));
  }
  std::printf(
      "direction: |D - D_fd| / |D| <= %.2e; law's dQ/dt below the 1-deg grid minimum by "
      ">= %.2e of |dQ/dt| (10 states, both variants)\n",
      d_err, margin_min);
  EXPECT_LT(d_err, 1e-6);
}

// ---- maximum rates -------------------------------------------------------------------------

TEST(QLawMaxRates, EquinoctialAgainstBruteForceOverLongitude) {
  // Source: the definition of oedot_xx (max over thrust direction and L; Petropoulos 2004 sec. II).
  // Brute force: 7200 longitudes (one at periapsis), rates by differences of the elements over the
  // velocity. adot_xx is exact (1e-7); hdot_xx and kdot_xx with exact_hk_max are exact (1e-5, the
  // grid's resolution); Varga & Perez's h, k values can only be smaller (their denominator
  // sqrt(1 - g^2) + f >= sqrt(1 - g^2) - |f|); their f, g value 2 sqrt(p/mu) is exact at e = 0
  // (1e-6) and an underestimate that grows with e (measured, bounded here by 50 % up to e = 0.9).
  QLawConfig c;
  c.mu_km3_s2 = 1.0;
  c.target = {1.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  c.exact_hk_max = true;
  const QLaw exact(c);
  c.exact_hk_max = false;
  const QLaw varga(c);
  for (double e : {0.0, 0.1, 0.5, 0.73, 0.9}) {
    const double lp = 0.7;  // longitude of periapsis
    MeeA<double> m{1.3, e * std::cos(lp), e * std::sin(lp), 0.2, -0.1, 0.0};
    double best[5] = {0, 0, 0, 0, 0};
    const int n = 7200;
    for (int j = 0; j < n; ++j) {
      m.L = lp + two_pi * j / n;
      const CartesianState<double> s = from_mee_a(m, 1.0);
      const RicBasis<double> b = ric_basis(s.r_km, s.v_km_s);
      double rows[5][3];
      const Vec3<double> axes[3] = {b.r_hat, b.i_hat, b.c_hat};
      for (int ax = 0; ax < 3; ++ax) {
        const double eps = 1e-7 * norm(s.v_km_s);
        const auto ep = exact.elements(CartesianState<double>{s.r_km, s.v_km_s + eps * axes[ax]});
        const auto em = exact.elements(CartesianState<double>{s.r_km, s.v_km_s - eps * axes[ax]});
        const double zp[5] = {ep.a_km, ep.f, ep.g, ep.h, ep.k}, zm[5] = {em.a_km, em.f, em.g, em.h, em.k};
        for (int i = 0; i < 5; ++i) rows[i][ax] = (zp[i] - zm[i]) / (2.0 * eps);
      }
      for (int i = 0; i < 5; ++i)
        best[i] =
            std::max(best[i], std::sqrt(rows[i][0] * rows[i][0] + rows[i][1] * rows[i][1] + rows[i][2] * rows[i][2]));
    }
    const auto xe = exact.value(QLaw::elements(m)).xx;
    const auto xv = varga.value(QLaw::elements(m)).xx;
    std::printf(
        "e = %.2f: brute/analytic a %.8f, h %.7f, k %.7f (exact_hk_max); f %.4f, g %.4f; "
        "Varga h, k / exact %.4f, %.4f\n",
        e, best[0] / xe[0], best[3] / xe[3], best[4] / xe[4], best[1] / xe[1], best[2] / xe[2], xv[3] / xe[3],
        xv[4] / xe[4]);
    EXPECT_NEAR(best[0] / xe[0], 1.0, 1e-7);
    EXPECT_NEAR(best[3] / xe[3], 1.0, 1e-5);
    EXPECT_NEAR(best[4] / xe[4], 1.0, 1e-5);
    EXPECT_LE(xv[3], xe[3] * (1.0 + 1e-15));
    EXPECT_LE(xv[4], xe[4] * (1.0 + 1e-15));
    if (e == 0.0) {
      EXPECT_NEAR(best[1] / xe[1], 1.0, 1e-6);
      EXPECT_NEAR(best[2] / xe[2], 1.0, 1e-6);
    }
    EXPECT_GE(best[1] / xe[1], 1.0 - 1e-6);
    EXPECT_LE(best[1] / xe[1], 1.5);
    EXPECT_GE(best[2] / xe[2], 1.0 - 1e-6);
    EXPECT_LE(best[2] / xe[2], 1.5);
  }
}

TEST(QLawMaxRates, KeplerianAgainstBruteForceOverTrueAnomaly) {
  // Source: Petropoulos 2004 eq. 14-18 (adot, edot, idot, raandot maxima; argpdot_xi from the real
  // root of the cubic) against 7200 true anomalies with rates by differences of the classical
  // elements (the argp rate: its in-plane part, b = 0). Tolerance 1e-5 (grid resolution).
  QLawKeplerianConfig c;
  c.mu_km3_s2 = 1.0;
  c.target = {1.0, 0.1, 0.5, 1.0, 1.0, 0.0};
  c.shaping.b = 0.0;
  c.shaping.rp_min_km = 0.1;
  const QLawKeplerian law(c);
  for (double e : {0.05, 0.3, 0.7}) {
    Keplerian<double> k{1.3, e, 0.7, 0.4, 1.1, 0.0};
    double best[5] = {0, 0, 0, 0, 0};
    const int n = 7200;
    for (int j = 0; j < n; ++j) {
      k.ta = two_pi * j / n;
      const CartesianState<double> s = keplerian_to_cartesian(k, 1.0);
      const RicBasis<double> b = ric_basis(s.r_km, s.v_km_s);
      const Vec3<double> axes[3] = {b.r_hat, b.i_hat, b.c_hat};
      double rows[5][3];
      for (int ax = 0; ax < 3; ++ax) {
        const double eps = 1e-7 * norm(s.v_km_s);
        const auto kp = cartesian_to_keplerian(CartesianState<double>{s.r_km, s.v_km_s + eps * axes[ax]}, 1.0);
        const auto km = cartesian_to_keplerian(CartesianState<double>{s.r_km, s.v_km_s - eps * axes[ax]}, 1.0);
        const double zp[5] = {kp.a_km, kp.e, kp.i, kp.raan, kp.argp}, zm[5] = {km.a_km, km.e, km.i, km.raan, km.argp};
        for (int i = 0; i < 5; ++i) rows[i][ax] = (zp[i] - zm[i]) / (2.0 * eps);
      }
      for (int i = 0; i < 5; ++i) {
        const double r2 = rows[i][0] * rows[i][0] + rows[i][1] * rows[i][1];
        best[i] = std::max(best[i], std::sqrt(i == 4 ? r2 : r2 + rows[i][2] * rows[i][2]));
      }
    }
    k.ta = 0.0;
    const auto x = law.value(QLawKeplerian::elements(k)).xx;
    std::printf("classical e = %.2f: brute/analytic a %.7f e %.7f i %.7f raan %.7f argp %.7f\n", e, best[0] / x[0],
                best[1] / x[1], best[2] / x[2], best[3] / x[3], best[4] / x[4]);
    for (int i = 0; i < 5; ++i) EXPECT_NEAR(best[i] / x[i], 1.0, 1e-5) << "element " << i;
  }
}

// ---- singularities -------------------------------------------------------------------------

TEST(QLawSingularities, KeplerianAtZeroEccentricityAndInclination) {
  // Petropoulos's classical rates at e = 0 and i = 0 as they stand: argpdot_xx = NaN (the cubic's
  // 1/e^3 gives inf - inf) and raandot_xx = inf. The law floors e (1e-4) and sin i (1e-4) there
  // and returns a finite unit direction and finite switches (e = 0 and i = 0 states below).
  // What remains is the geometry: wherever Q depends on e = |e_vec| through a cone, the gradient
  // has no limit at e = 0 and the thrust direction jumps between e = 0 and e = 1e-8.
  //  * classical law, e targeted (e_t = 0.05): (e - e_t)^2 is a cone in e_vec; the periapsis it
  //    uses at e = 0 is the convention's (argp = 0): a jump (> 0.01 rad, measured 0.76);
  //  * equinoctial law with the same target as (f_t, g_t), a at its target and no penalty: Q is
  //    smooth in (f, g) and the direction is continuous (< 1e-6 rad, measured 5e-8);
  //  * equinoctial law with a away from its target (or the penalty active): adot_xx ~
  //    sqrt((1+e)/(1-e)) and r_p = a (1 - e) put the cone back, and it jumps too (measured 0.11
  //    rad; printed) - a property of Petropoulos's Q, not of the elements.
  QLawKeplerianConfig kc;
  kc.mu_km3_s2 = 1.0;
  kc.target = {1.0, 0.05, 0.3, 0.5, 1.0, 0.0};
  kc.weights = {1.0, 1.0, 1.0, 1.0, 1.0};
  kc.shaping.w_p = 0.0;
  kc.coasting = {0.1, 0.2, 36};
  const QLawKeplerian kl(kc);
  QLawConfig mc;
  mc.mu_km3_s2 = 1.0;
  const ModifiedEquinoctial<double> tm = keplerian_to_mee(kc.target);
  mc.target = {1.0, tm.f, tm.g, tm.h, tm.k, 0.0};
  mc.shaping.w_p = 0.0;
  mc.coasting = {0.1, 0.2, 36};
  const QLaw ml(mc);
  QLawConfig mc_off = mc;
  mc_off.target.a_km = 1.2;
  mc_off.shaping.w_p = 1.0;
  mc_off.shaping.rp_min_km = 0.1;
  const QLaw ml_off(mc_off);

  const auto raw0 = kl.max_rates_raw(QLawKeplerian::elements(Keplerian<double>{1.0, 0.0, 0.2, 0.4, 0.0, 1.3}));
  const auto raw_i0 = kl.max_rates_raw(QLawKeplerian::elements(Keplerian<double>{1.0, 0.1, 0.0, 0.0, 0.9, 1.3}));
  std::printf("raw classical rates: e = 0 -> argp rate %g; i = 0 -> raan rate %g\n", raw0[4], raw_i0[3]);
  EXPECT_FALSE(std::isfinite(raw0[4]));    // Petropoulos's argp rate is undefined at e = 0
  EXPECT_FALSE(std::isfinite(raw_i0[3]));  // and the raan rate at i = 0

  Vec3<double> d0[3];
  double jump[3] = {0.0, 0.0, 0.0};
  for (double e : {0.0, 1e-8}) {
    for (double i : {0.2, 0.0}) {
      const CartesianState<double> s = keplerian_to_cartesian(Keplerian<double>{1.0, e, i, 0.4, 0.9, 1.3}, 1.0);
      const GuidanceCommand<double> c[3] = {kl.command(s, 1.0, 0.01), ml.command(s, 1.0, 0.01),
                                            ml_off.command(s, 1.0, 0.01)};
      for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(norm(c[j].dir_ric), 1.0, 1e-14);
        EXPECT_TRUE(std::isfinite(c[j].coast_switch));
        if (i != 0.2) continue;
        if (e == 0.0)
          d0[j] = c[j].dir_ric;
        else
          jump[j] = std::acos(std::min(1.0, dot(d0[j], c[j].dir_ric)));
      }
      EXPECT_TRUE(std::isfinite(kl.convergence(s)));
      EXPECT_TRUE(std::isfinite(ml.convergence(s)));
    }
  }
  std::printf(
      "direction change from e = 0 to e = 1e-8: classical %.3e rad, equinoctial %.3e rad "
      "(a at target, no penalty), %.3e rad (a off target, penalty on)\n",
      jump[0], jump[1], jump[2]);
  EXPECT_GT(jump[0], 0.01);  // the classical law's jump is real, not a rounding effect
  EXPECT_LT(jump[1], 1e-6);  // a smooth Q in (f, g): continuous across e = 0
}

TEST(QLawSingularities, NoNanForDegenerateFiniteStates) {
  // The guards of qlaw.hpp / qlaw_keplerian.hpp: e = 0, i = 0, e -> 1, hyperbolic, i = 180 deg,
  // rectilinear (r x v = 0): finite unit direction, finite coasting and convergence functions.
  QLawConfig mc;
  mc.mu_km3_s2 = 1.0;
  mc.target = {1.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  mc.shaping.rp_min_km = 0.1;
  mc.coasting = {0.2, 0.3, 36};
  const QLaw ml(mc);
  QLawKeplerianConfig kc;
  kc.mu_km3_s2 = 1.0;
  kc.target = {1.0, 0.1, 0.1, 0.1, 0.1, 0.0};
  kc.weights = {1.0, 1.0, 1.0, 1.0, 1.0};
  kc.shaping.rp_min_km = 0.1;
  kc.coasting = {0.2, 0.3, 36};
  const QLawKeplerian kl(kc);
  const CartesianState<double> states[] = {
      {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}},                     // circular, equatorial
      {{1.0, 0.0, 0.0}, {0.0, std::sqrt(2.0) - 1e-12, 0.0}},  // e = 1 - 1e-12
      {{1.0, 0.0, 0.0}, {0.0, std::sqrt(2.0), 0.0}},          // parabolic
      {{1.0, 0.0, 0.0}, {0.3, 2.0, 0.1}},                     // hyperbolic
      {{1.0, 0.0, 0.0}, {0.0, -1.0, 0.0}},                    // i = 180 deg
      {{1.0, 0.0, 0.0}, {0.5, 0.0, 0.0}},                     // rectilinear
      {{1.0, 1e-300, 0.0}, {1e-300, 1.0, 1e-300}},            // tiny components
  };
  for (const auto& s : states) {
    for (const auto& c : {ml.command(s, 1.0, 0.01), kl.command(s, 1.0, 0.01)}) {
      EXPECT_TRUE(std::isfinite(c.dir_ric.x) && std::isfinite(c.dir_ric.y) && std::isfinite(c.dir_ric.z));
      EXPECT_NEAR(norm(c.dir_ric), 1.0, 1e-14);
      EXPECT_TRUE(std::isfinite(c.coast_switch));
    }
    EXPECT_TRUE(std::isfinite(ml.convergence(s)));
    EXPECT_TRUE(std::isfinite(kl.convergence(s)));
  }
  std::printf("degenerate states: all finite\n");
}

// ---- building blocks -----------------------------------------------------------------------

TEST(QLawElements, AgreeWithCartesianToMee) {
  // The law's trig-free element extraction against core/elements (Walker et al. 1985): 1e-12.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  QLawConfig cfg;
  cfg.mu_km3_s2 = kMuEarth;  // the mu of the states below (the default is EGM96's own, 398600.4415)
  const QLaw law(cfg);
  double worst = 0.0;
  for (int t = 0; t < 200; ++t) {
    const double e = 0.9 * (0.5 + 0.5 * u(rng)), w = 3.0 * u(rng);
    const MeeA<double> m{
        7000.0 + 30000.0 * (0.5 + 0.5 * u(rng)), e * std::cos(w), e * std::sin(w), u(rng), u(rng), 3.0 * u(rng)};
    const CartesianState<double> s = from_mee_a(m, kMuEarth);
    const MeeA<double> r = mee_to_mee_a(cartesian_to_mee(s, kMuEarth));
    const QLawElements<double> o = law.elements(s);
    const double d[7] = {o.a_km / r.a_km - 1.0,  o.f - r.f, o.g - r.g, o.h - r.h, o.k - r.k, o.cos_l - std::cos(r.L),
                         o.sin_l - std::sin(r.L)};
    for (double x : d) worst = std::max(worst, std::abs(x));
  }
  std::printf("law elements vs cartesian_to_mee: max difference %.2e\n", worst);
  EXPECT_LT(worst, 1e-12);
}

TEST(QLawSwitches, ConvergenceAndCoastSwitchAreContinuous) {
  // convergence(): max_i |err_i| / tol_i - 1 (summed: sum - 1), exactly, at a state with known
  // errors (the definition, 1e-12). coast_switch over one revolution at fixed slow elements: its
  // largest jump between neighbouring longitudes shrinks tenfold with a tenfold finer spacing
  // (Lipschitz, i.e. continuous; ratio within 10 +- 1.5), it stays inside [-1, 1], and
  // eta_abs <= 1 + 1e-3 (the sampled best can miss the true best by the grid's resolution).
  QLawConfig c = gto_geo_config(36);
  c.tolerances = {2e-3, 1e-3, 1e-3, 5e-4, 1e-3};
  const QLaw law(c);
  const MeeA<double> m{1.004, 0.0005, -0.0002, 0.001, 0.0, 0.3};
  const CartesianState<double> s = from_mee_a(m, 1.0);
  const QLawElements<double> o = law.elements(s);
  const double expect = std::max({std::abs(o.a_km - 1.0) / 2e-3, std::abs(o.f) / 1e-3, std::abs(o.g) / 1e-3,
                                  std::abs(o.h) / 5e-4, std::abs(o.k) / 1e-3}) -
                        1.0;
  std::printf("convergence %.15f (expected %.15f)\n", law.convergence(s), expect);
  EXPECT_NEAR(law.convergence(s), expect, 1e-12);
  c.convergence = QLawConvergence::sum_ratio;
  const QLaw law_sum(c);
  const double expect_sum = std::abs(o.a_km - 1.0) / 2e-3 + std::abs(o.f) / 1e-3 + std::abs(o.g) / 1e-3 +
                            std::abs(o.h) / 5e-4 + std::abs(o.k) / 1e-3 - 1.0;
  EXPECT_NEAR(law_sum.convergence(s), expect_sum, 1e-12);

  const QLaw gto(gto_geo_config(36));
  const MeeA<double> mid{0.8, 0.3, 0.1, 0.1, 0.02, 0.0};
  double jump[2] = {0.0, 0.0}, lo = 1e9, hi = -1e9, ea_max = 0.0;
  for (int pass = 0; pass < 2; ++pass) {
    const int n = pass == 0 ? 3600 : 36000;
    double prev = 0.0;
    for (int j = 0; j <= n; ++j) {
      MeeA<double> mj = mid;
      mj.L = two_pi * j / n;
      const CartesianState<double> sj = from_mee_a(mj, 1.0);
      const double cs = gto.command(sj, 1.0, 0.01).coast_switch;
      ea_max = std::max(ea_max, gto.effectivity(gto.elements(sj)).eta_abs);
      lo = std::min(lo, cs);
      hi = std::max(hi, cs);
      if (j > 0) jump[pass] = std::max(jump[pass], std::abs(cs - prev));
      prev = cs;
    }
  }
  std::printf(
      "coast switch over one orbit: range [%.4f, %.4f], largest step %.3e (dL = 0.1 deg), "
      "%.3e (0.01 deg), ratio %.2f; eta_abs max %.6f\n",
      lo, hi, jump[0], jump[1], jump[0] / jump[1], ea_max);
  EXPECT_NEAR(jump[0] / jump[1], 10.0, 1.5);
  EXPECT_GE(lo, -1.0);
  EXPECT_LE(hi, 1.0);
  EXPECT_LE(ea_max, 1.0 + 1e-3);
}

// ---- 2. GTO-GEO ----------------------------------------------------------------------------

TEST(QLawFlight, GtoToGeoAgainstPyqlaw) {
  // Reference: pyqlaw examples/test_GTO2GEO.py (Y. Shimane; RKF45 with 5-deg eccentric-anomaly
  // steps): 107.82 TU, final mass 0.82246, 20.48 revolutions. Flown here with DOP853 at
  // rtol = atol = 1e-10 on the Cartesian state, the law at every stage, coasting switches located
  // as events (GuidedSystem, band 1e-3: GuidedSystem alone stalls in a sliding mode at
  // t = 53.4 TU, see core/dynamics/guided_system.hpp), 36 longitude samples, converged when |a - 1|, |f|, |g|, |h|,
  // |k| < 1e-3.
  //  * final mass within 0.3 % of 0.82246 (the tolerance);
  //  * time of flight: NOT asserted. The acceptance target is 2 % of 107.82 TU; this flight takes
  //    115.6 TU (+7.2 %), with the same propellant (the extra time is coasting), so the target is
  //    not met and the Q-law issue stays open on it rather than carrying a loosened tolerance.
  //    What is known (README_qlaw.md, "GTO-GEO"): pyqlaw holds the Gauss matrix and the control over
  //    each 5-deg step and stops at a relaxed criterion; a replica of that scheme with this law
  //    converges to 115.6-118.6 TU as the step shrinks, and the exact h/k maxima give 106.2 TU, so
  //    the difference lies in the law's maximum-rate and effectivity details, not the integrator.
  //  * revolutions: printed only (21.7 vs 20.48, the same end-game difference).
  GuidedSystem<double, QLaw> sys;
  sys.forces.gravity = {GravityModel{1.0, 0.0, {}}, 0};
  sys.law = QLaw(gto_geo_config(36));
  sys.thrust_n = 14.9;  // 14.9e-3 / 1 kg = 0.0149 canonical
  sys.mdot_kg_s = 0.0031;
  sys.dry_mass_kg = 0.1;
  sys.altitude_floor_km = 0.05;
  sys.coast_band = 1e-3;
  ode::Settings st;
  st.rtol = st.atol = 1e-10;
  ode::Engine<ode::Dop853, GuidedSystem<double, QLaw>, double> eng(sys, st);
  eng.start(0.0, y_of(keplerian_to_cartesian(kGto0, 1.0), 1.0), 1000.0);
  double l_prev = std::atan2(sys.law.elements(state_of(eng.y())).sin_l, sys.law.elements(state_of(eng.y())).cos_l);
  double turns = 0.0;
  while (eng.any_active()) {
    eng.step();
    const QLawElements<double> o = sys.law.elements(state_of(eng.y()));
    const double l = std::atan2(o.sin_l, o.cos_l);
    turns += std::remainder(l - l_prev, two_pi) / two_pi;
    l_prev = l;
  }
  const double tof = eng.t(), mf = eng.y()[6];
  std::printf(
      "GTO-GEO: %s, time of flight %.3f TU (pyqlaw 107.82, %+.2f %%), final mass %.5f "
      "(pyqlaw 0.82246, %+.3f %%), %.2f revolutions (pyqlaw 20.48), thrust time %.2f TU, "
      "%ld steps, %ld rejected\n",
      std::string(to_string(eng.outcome())).c_str(), tof, 100.0 * (tof / 107.82 - 1.0), mf,
      100.0 * (mf / 0.82246 - 1.0), turns, (1.0 - mf) / 0.0031, eng.steps(), eng.rejected());
  EXPECT_EQ(eng.outcome(), Outcome::converged);
  EXPECT_NEAR(mf / 0.82246, 1.0, 0.003);  // issue: 0.3 %
}

// ---- 3. Petropoulos case A -----------------------------------------------------------------

namespace {
struct CaseAResult {
  double t_days, dv_km_s, e, i_deg;
  Outcome outcome;
};

/// Always-on flight (GuidedSystem, coasting off) until a first comes within 60 km of 42000 km.
template <class Law>
CaseAResult fly_case_a(const Law& law) {
  const double mu = 398600.49, isp = 3100.0, m0 = 300.0;
  GuidedSystem<double, Law> sys;
  sys.forces.gravity = {GravityModel{mu, kRe, {}}, 0};
  sys.law = law;
  sys.thrust_n = 1.0;
  sys.mdot_kg_s = 1.0 / (isp * g0_m_s2);
  sys.dry_mass_kg = 100.0;
  sys.altitude_floor_km = 100.0;
  sys.coasting = false;
  ode::Settings st;
  st.rtol = st.atol = 1e-10;
  st.max_steps = 200000;
  ode::Engine<ode::Dop853, GuidedSystem<double, Law>, double> eng(sys, st);
  eng.start(0.0,
            y_of(keplerian_to_cartesian(Keplerian<double>{7000.0, 0.01, 0.05 * rad_per_deg, 0.0, 0.0, 0.0}, mu), m0),
            30.0 * 86400.0);
  // The first instant a comes within 60 km of 42000 km, located inside the step on the dense
  // output (a step near GEO can move a by more than the 120 km window, so checking step ends only
  // would depend on the step sequence): bisection for a = 41940 km, a rising under thrust.
  while (eng.any_active()) {
    const long accepted = eng.steps();
    eng.step();
    if (eng.steps() == accepted) continue;
    const Keplerian<double> k_end = cartesian_to_keplerian(state_of(eng.y()), mu);
    if (k_end.a_km < 42000.0 - 60.0) continue;
    const auto& dense = eng.dense();
    const double t0 = eng.last_step_start(), h = eng.last_step_size();
    auto a_at = [&](double th) { return cartesian_to_keplerian(state_of(dense.eval(th)), mu).a_km; };
    double lo = 0.0, hi = (eng.t() - t0) / h;
    if (a_at(lo) >= 42000.0 - 60.0) hi = lo;
    for (int it = 0; it < 60 && hi > lo; ++it) {
      const double mid = 0.5 * (lo + hi);
      (a_at(mid) >= 42000.0 - 60.0 ? hi : lo) = mid;
    }
    const auto y = dense.eval(hi);
    const Keplerian<double> k = cartesian_to_keplerian(state_of(y), mu);
    return {(t0 + hi * h) / 86400.0, isp * g0_m_s2 * std::log(m0 / y[6]) * 1e-3, k.e, k.i / rad_per_deg,
            Outcome::running};
  }
  return {eng.t() / 86400.0, 0.0, 0.0, 0.0, eng.outcome()};
}
}  // namespace

TEST(QLawFlight, PetropoulosCaseA) {
  // Reference: Petropoulos 2004 case A as run by the open-source OSTk QLaw validation test
  // (open-space-toolkit-astrodynamics, QLaw_Paper_Case_A): mu = 398600.49, 7000 km, e = 0.01,
  // i = 0.05 deg -> 42000 km, e = 0.01; W_a = W_e = 1, m = 3, n = 4, r = 2, b = 0.01, k = 100,
  // W_p = 1, r_p,min = 6578 km; 1 N, Isp 3100 s, 300 kg; always-on thrust (no coasting); at
  // 14.86522 days a is within 60 km of 42000 km, which always-on thrust pays with 42.25 kg
  // (4.614 km/s). "Reaches the target" = the same criterion (a within 60 km; e is not targeted
  // tightly before a arrives: printed). Tolerances (the issue's): flight time 3 % of 14.865 d,
  // delta-v within 5 % of 4.614 km/s and never below Edelbaum's 4.4654 km/s.
  //  * classical variant: exactly the reference's Q (a, e);
  //  * equinoctial variant: e = 0.01 targeted as (f, g) = (0.01, 0) (argp = 0, so the target also
  //    fixes the periapsis direction), i held by targeting (h, k) of the initial orbit (W = 1).
  const double edel = edelbaum_dv(398600.49, 7000.0, 42000.0, 0.0);
  const QLawShaping sh{3.0, 4.0, 2.0, 0.01, 100.0, 1.0, 6578.0};
  QLawKeplerianConfig kc;
  kc.mu_km3_s2 = 398600.49;
  kc.target = {42000.0, 0.01, 0.05 * rad_per_deg, 0.0, 0.0, 0.0};
  kc.weights = {1.0, 1.0, 0.0, 0.0, 0.0};
  kc.tolerances = {0.1, 1e-3, 1e-3, 1e-3, 1e-3};
  kc.shaping = sh;
  QLawConfig mc;
  mc.mu_km3_s2 = 398600.49;
  mc.target = {42000.0, 0.01, 0.0, std::tan(0.025 * rad_per_deg), 0.0, 0.0};
  mc.weights = {1.0, 1.0, 1.0, 1.0, 1.0};
  mc.tolerances = {0.1, 1e-3, 1e-3, 1e-3, 1e-3};
  mc.shaping = sh;
  const CaseAResult rk = fly_case_a(QLawKeplerian(kc));
  const CaseAResult rm = fly_case_a(QLaw(mc));
  const std::pair<const char*, CaseAResult> runs[2] = {{"classical", rk}, {"equinoctial", rm}};
  for (const auto& [name, r] : runs) {
    std::printf(
        "case A (%s): a within 60 km after %.5f d (reference 14.86522, %+.3f %%), dv %.4f "
        "km/s (4.614, %+.2f %%; Edelbaum %.4f), e %.4f, i %.4f deg\n",
        name, r.t_days, 100.0 * (r.t_days / 14.86522 - 1.0), r.dv_km_s, 100.0 * (r.dv_km_s / 4.614 - 1.0), edel, r.e,
        r.i_deg);
    EXPECT_EQ(r.outcome, Outcome::running);  // stopped by the arrival criterion, not by an event
    EXPECT_NEAR(r.t_days / 14.865, 1.0, 0.03);
    EXPECT_NEAR(r.dv_km_s / 4.614, 1.0, 0.05);
    EXPECT_GE(r.dv_km_s, edel);
  }
}

// ---- 4. property test ----------------------------------------------------------------------

TEST(QLawProperty, RandomLeoTransfersRespectTheImpulsiveBound) {
  // 20 random circle-to-circle LEO changes (a 6900..7300 km by 20..150 km up or down, i 5..95 deg
  // by up to 0.3 deg, raan by up to 0.2 deg), random weights in [0.5, 3], random coasting
  // thresholds (eta_abs in [0.01, 0.1]: never fully always-on, see README "Sliding modes"),
  // 0.5 N, Isp 1500 s, 200 kg, tolerances 1 km and 1e-4. Some cases are made to end otherwise:
  // 20 g of propellant (propellant exhausted), a 1 h limit (time limit), a target 100 km up with
  // no periapsis penalty and a 150 km floor (altitude floor).
  // Assertions: a definite outcome (converged, time limit, propellant exhausted, altitude floor),
  // a finite state; for converged runs the delta-v is never below the impulsive optimum between
  // the initial circle and the achieved orbit (Hohmann with the optimal split of the plane change,
  // Vallado sec. 6.4.3; to first order in the final e <= 1.4e-4 an ellipse costs the same), nor
  // below the rigorous |Delta H| / r_max (|dH/dt| = |r x F| <= r F). Edelbaum's value is printed:
  // with coasting the law can beat it (it assumes thrust all round the orbit).
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int outcomes[10] = {};
  double min_ratio = 1e9, min_edel = 1e9, max_edel = 0.0;
  for (int c = 0; c < 20; ++c) {
    const double a0 = 6900.0 + 400.0 * u(rng);
    double da = (u(rng) < 0.5 ? -1.0 : 1.0) * (20.0 + 130.0 * u(rng));
    const double i0 = (5.0 + 90.0 * u(rng)) * rad_per_deg, di = 0.3 * u(rng) * rad_per_deg;
    const double raan0 = two_pi * u(rng), draan = 0.2 * u(rng) * rad_per_deg, u0 = two_pi * u(rng);
    const double ea = 0.01 + 0.09 * u(rng), er = u(rng) < 0.3 ? 0.0 : 0.3 * u(rng);
    const int kind = c % 10;  // 7: propellant, 8: time limit, 9: altitude floor
    double a_start = a0, floor_km = 150.0;
    if (kind == 9) {
      a_start = kRe + 220.0;
      da = -120.0;
    }
    QLawConfig cfg;
    cfg.mu_km3_s2 = kMuEarth;
    const ModifiedEquinoctial<double> mt =
        keplerian_to_mee(Keplerian<double>{a_start + da, 0.0, i0 + di, raan0 + draan, 0.0, 0.0});
    cfg.target = {a_start + da, 0.0, 0.0, mt.h, mt.k, 0.0};
    for (auto& w : cfg.weights) w = 0.5 + 2.5 * u(rng);
    cfg.tolerances = {1.0, 1e-4, 1e-4, 1e-4, 1e-4};
    cfg.shaping = {3.0, 4.0, 2.0, 0.01, 100.0, kind == 9 ? 0.0 : 1.0, kRe + 150.0};
    cfg.coasting = {ea, er, 36};
    GuidedSystem<double, QLaw> sys;
    sys.forces.gravity = {GravityModel{kMuEarth, kRe, {}}, 0};
    sys.law = QLaw(cfg);
    sys.thrust_n = 0.5;
    sys.mdot_kg_s = 0.5 / (1500.0 * g0_m_s2);
    sys.dry_mass_kg = kind == 7 ? 200.0 - 0.02 : 150.0;
    sys.altitude_floor_km = floor_km;
    const CartesianState<double> s0 =
        keplerian_to_cartesian(Keplerian<double>{a_start, 0.0, i0, raan0, 0.0, u0}, kMuEarth);
    ode::Settings st;
    st.rtol = st.atol = 1e-10;
    st.max_steps = 300000;
    ode::Engine<ode::Dop853, GuidedSystem<double, QLaw>, double> eng(sys, st);
    eng.start(0.0, y_of(s0, 200.0), kind == 8 ? 3600.0 : 20.0 * 86400.0);
    double r_max = norm(s0.r_km);
    while (eng.any_active()) {
      eng.step();
      r_max = std::max(r_max, norm(state_of(eng.y()).r_km));
    }
    const Outcome o = eng.outcome();
    ++outcomes[static_cast<int>(o)];
    const CartesianState<double> sf = state_of(eng.y());
    bool finite = std::isfinite(eng.y()[6]);
    for (int q = 0; q < 6; ++q) finite = finite && std::isfinite(eng.y()[q]);
    EXPECT_TRUE(finite) << "case " << c;
    EXPECT_TRUE(o == Outcome::converged || o == Outcome::time_limit || o == Outcome::propellant_exhausted ||
                o == Outcome::altitude_floor)
        << "case " << c << ": " << to_string(o);
    const double dv = 1500.0 * g0_m_s2 * std::log(200.0 / eng.y()[6]) * 1e-3;
    if (o != Outcome::converged) {
      std::printf("case %2d: %-20s after %.3f d, dv %.5f km/s\n", c, std::string(to_string(o)).c_str(),
                  eng.t() / 86400.0, dv);
      continue;
    }
    const Keplerian<double> kf = cartesian_to_keplerian(sf, kMuEarth);
    const Vec3<double> h0 = cross(s0.r_km, s0.v_km_s), h1 = cross(sf.r_km, sf.v_km_s);
    const double dplane = std::acos(std::min(1.0, dot(h0, h1) / (norm(h0) * norm(h1))));
    const double imp = hohmann_plane_change_optimal(kMuEarth, a_start, kf.a_km, dplane).total_km_s();
    const double hbound = norm(h1 - h0) / r_max;
    const double edel = edelbaum_dv(kMuEarth, a_start, kf.a_km, dplane);
    min_ratio = std::min(min_ratio, dv / imp);
    min_edel = std::min(min_edel, dv / edel);
    max_edel = std::max(max_edel, dv / edel);
    std::printf(
        "case %2d: converged after %.3f d, dv %.5f km/s, impulsive %.5f (x%.3f), |dH|/r_max "
        "%.5f, Edelbaum %.5f (x%.3f), eta_abs %.3f eta_rel %.3f\n",
        c, eng.t() / 86400.0, dv, imp, dv / imp, hbound, edel, dv / edel, ea, er);
    EXPECT_GE(dv, imp) << "case " << c;
    EXPECT_GE(dv, hbound) << "case " << c;
  }
  std::printf(
      "property test: %d converged, %d time limit, %d propellant exhausted, %d altitude "
      "floor; dv / impulsive >= %.3f; dv / Edelbaum in [%.3f, %.3f]\n",
      outcomes[static_cast<int>(Outcome::converged)], outcomes[static_cast<int>(Outcome::time_limit)],
      outcomes[static_cast<int>(Outcome::propellant_exhausted)], outcomes[static_cast<int>(Outcome::altitude_floor)],
      min_ratio, min_edel, max_edel);
  // each kind of ending was exercised (the cases built for them)
  EXPECT_GE(outcomes[static_cast<int>(Outcome::time_limit)], 1);
  EXPECT_GE(outcomes[static_cast<int>(Outcome::propellant_exhausted)], 1);
  EXPECT_GE(outcomes[static_cast<int>(Outcome::altitude_floor)], 1);
  EXPECT_GE(outcomes[static_cast<int>(Outcome::converged)], 12);
}

// ---- 5. SIMD lanes -------------------------------------------------------------------------

TEST(QLawSimd, LanesEqualScalarBitForBit) {
  // Batch first: every lane of the dvec instantiation runs the double arithmetic exactly, so the
  // results are identical to the last bit (both variants, command, convergence, Q and gradient).
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const QLaw ml(gto_geo_config(36));
  QLawKeplerianConfig kc;
  kc.mu_km3_s2 = 1.0;
  kc.target = {1.0, 0.1, 0.2, 0.3, 0.4, 0.0};
  kc.weights = {1.0, 1.0, 1.0, 1.0, 1.0};
  kc.shaping = gto_geo_config(36).shaping;
  kc.coasting = {0.2, 0.3, 36};
  const QLawKeplerian kl(kc);
  constexpr int W = width_v<dvec>;
  int mismatches = 0, checked = 0;
  for (int rep = 0; rep < 8; ++rep) {
    CartesianState<double> s[W];
    CartesianState<dvec> sv;
    for (int l = 0; l < W; ++l) {
      const double e = 0.8 * (0.5 + 0.5 * u(rng)), w = 3.0 * u(rng);
      s[l] = from_mee_a(
          MeeA<double>{0.8 + 0.4 * u(rng), e * std::cos(w), e * std::sin(w), 0.3 * u(rng), 0.3 * u(rng), 3.0 * u(rng)},
          1.0);
      if (rep == 0 && l == 0) s[l] = {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}};  // e = 0, i = 0 lane
      set_lane(sv.r_km, l, s[l].r_km);
      set_lane(sv.v_km_s, l, s[l].v_km_s);
    }
    const auto cmv = ml.command(sv, dvec(1.0), dvec(0.01));
    const auto ckv = kl.command(sv, dvec(1.0), dvec(0.01));
    const dvec cvm = ml.convergence(sv), cvk = kl.convergence(sv);
    const auto qvm = ml.value(ml.elements(sv));
    const auto qvk = kl.value(kl.elements(sv));
    for (int l = 0; l < W; ++l) {
      const auto cm = ml.command(s[l], 1.0, 0.01);
      const auto ck = kl.command(s[l], 1.0, 0.01);
      const auto qm = ml.value(ml.elements(s[l]));
      const auto qk = kl.value(kl.elements(s[l]));
      const double pairs[][2] = {{lane(cmv.dir_ric.x, l), cm.dir_ric.x},
                                 {lane(cmv.dir_ric.y, l), cm.dir_ric.y},
                                 {lane(cmv.dir_ric.z, l), cm.dir_ric.z},
                                 {lane(cmv.coast_switch, l), cm.coast_switch},
                                 {lane(ckv.dir_ric.x, l), ck.dir_ric.x},
                                 {lane(ckv.dir_ric.y, l), ck.dir_ric.y},
                                 {lane(ckv.dir_ric.z, l), ck.dir_ric.z},
                                 {lane(ckv.coast_switch, l), ck.coast_switch},
                                 {lane(cvm, l), ml.convergence(s[l])},
                                 {lane(cvk, l), kl.convergence(s[l])},
                                 {lane(qvm.q, l), qm.q},
                                 {lane(qvk.q, l), qk.q},
                                 {lane(qvm.grad[0], l), qm.grad[0]},
                                 {lane(qvm.grad[4], l), qm.grad[4]},
                                 {lane(qvk.grad[1], l), qk.grad[1]},
                                 {lane(qvk.grad[4], l), qk.grad[4]}};
      for (const auto& p : pairs) {
        ++checked;
        if (!(p[0] == p[1])) ++mismatches;
        EXPECT_EQ(p[0], p[1]) << "rep " << rep << " lane " << l;
      }
    }
  }
  std::printf("SIMD (width %d): %d of %d lane values differ from the scalar results\n", W, mismatches, checked);
}

TEST(QLawSimd, GuidedFlightLanesEqualScalarRunsBitForBit) {
  // The engine, the guided system, the coasting events and the law together: four different LEO
  // transfers in one dvec pack end exactly where four scalar runs end (state, steps, outcome).
  constexpr int W = width_v<dvec>;
  QLawConfig cfg;
  cfg.mu_km3_s2 = kMuEarth;
  const ModifiedEquinoctial<double> mt = keplerian_to_mee(Keplerian<double>{7100.0, 0.0, 0.9, 1.0, 0.0, 0.0});
  cfg.target = {7100.0, 0.0, 0.0, mt.h, mt.k, 0.0};
  cfg.weights = {1.0, 1.0, 1.0, 2.0, 2.0};
  cfg.tolerances = {1.0, 1e-4, 1e-4, 1e-4, 1e-4};
  cfg.shaping = {3.0, 4.0, 2.0, 0.01, 100.0, 1.0, kRe + 150.0};
  cfg.coasting = {0.05, 0.2, 36};
  ode::Settings st;
  st.rtol = st.atol = 1e-10;
  GuidedSystem<dvec, QLaw> sv;
  sv.forces.gravity = {GravityModel{kMuEarth, kRe, {}}, 0};
  sv.law = QLaw(cfg);
  sv.thrust_n = dvec(0.5);
  sv.mdot_kg_s = dvec(0.5 / (1500.0 * g0_m_s2));
  sv.dry_mass_kg = dvec(150.0);
  sv.altitude_floor_km = 150.0;
  ode::Engine<ode::Dop853, GuidedSystem<dvec, QLaw>, dvec> ev(sv, st);
  std::array<std::array<double, 7>, W> y0;
  for (int l = 0; l < W; ++l) {
    y0[l] = y_of(
        keplerian_to_cartesian(Keplerian<double>{7000.0 + 40.0 * l, 0.0, 0.9 - 0.001 * l, 1.0, 0.0, 0.5 * l}, kMuEarth),
        200.0);
    ev.load_lane(l, 0.0, y0[l], 5.0 * 86400.0);
  }
  ev.prime();
  ev.run();
  for (int l = 0; l < W; ++l) {
    GuidedSystem<double, QLaw> s1;
    s1.forces.gravity = sv.forces.gravity;
    s1.law = QLaw(cfg);
    s1.thrust_n = 0.5;
    s1.mdot_kg_s = 0.5 / (1500.0 * g0_m_s2);
    s1.dry_mass_kg = 150.0;
    s1.altitude_floor_km = 150.0;
    ode::Engine<ode::Dop853, GuidedSystem<double, QLaw>, double> e1(s1, st);
    e1.start(0.0, y0[l], 5.0 * 86400.0);
    e1.run();
    std::printf("lane %d: %s after %.1f s, %ld steps (scalar %s, %.1f s, %ld steps)\n", l,
                std::string(to_string(ev.outcome(l))).c_str(), lane(ev.t(), l), ev.steps(l),
                std::string(to_string(e1.outcome())).c_str(), e1.t(), e1.steps());
    EXPECT_EQ(ev.outcome(l), e1.outcome());
    EXPECT_EQ(ev.steps(l), e1.steps());
    EXPECT_EQ(lane(ev.t(), l), e1.t());
    for (int q = 0; q < 7; ++q) EXPECT_EQ(lane(ev.y()[q], l), e1.y()[q]) << "lane " << l << " q " << q;
  }
}

// ---- 6. input validation -------------------------------------------------------------------

TEST(QLawInput, BadParametersThrowInputErrorNamingTheField) {
  // DEVELOPERS.md: bad configuration throws InputError naming the field (never a NaN later).
  auto expect_field = [](auto make, const std::string& field) {
    try {
      make();
      ADD_FAILURE() << "no InputError for " << field;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
    }
  };
  auto mee = [](auto edit) {
    return [edit] {
      QLawConfig c;
      edit(c);
      return QLaw(c);
    };
  };
  auto kep = [](auto edit) {
    return [edit] {
      QLawKeplerianConfig c;
      edit(c);
      return QLawKeplerian(c);
    };
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expect_field(mee([](QLawConfig& c) { c.mu_km3_s2 = 0.0; }), "mu_km3_s2");
  expect_field(mee([](QLawConfig& c) { c.tolerances[0] = 0.0; }), "tolerances[a_km]");
  expect_field(mee([nan](QLawConfig& c) { c.tolerances[3] = nan; }), "tolerances[h]");
  expect_field(mee([](QLawConfig& c) { c.weights[2] = -1.0; }), "weights[g]");
  expect_field(mee([](QLawConfig& c) { c.weights = {0, 0, 0, 0, 0}; }), "weights");
  expect_field(mee([](QLawConfig& c) { c.shaping.m = 0.0; }), "shaping.m");
  expect_field(mee([](QLawConfig& c) { c.shaping.n = -4.0; }), "shaping.n");
  expect_field(mee([](QLawConfig& c) { c.shaping.r = 0.0; }), "shaping.r");
  expect_field(mee([](QLawConfig& c) { c.shaping.k = 400.0; }), "shaping.k");
  expect_field(mee([](QLawConfig& c) { c.shaping.w_p = -1.0; }), "shaping.w_p");
  expect_field(mee([](QLawConfig& c) { c.shaping.rp_min_km = 0.0; }), "shaping.rp_min_km");
  expect_field(mee([](QLawConfig& c) { c.coasting.samples = 2; }), "coasting.samples");
  expect_field(mee([](QLawConfig& c) { c.coasting.eta_rel = 1.5; }), "coasting.eta_rel");
  expect_field(mee([](QLawConfig& c) { c.target.a_km = -7000.0; }), "target.a_km");
  expect_field(mee([](QLawConfig& c) { c.target.f = 1.0; }), "target.f^2 + target.g^2");
  expect_field(kep([](QLawKeplerianConfig& c) { c.target.e = 1.0; }), "target.e");
  expect_field(kep([](QLawKeplerianConfig& c) { c.target.i = 4.0; }), "target.i");
  expect_field(kep([](QLawKeplerianConfig& c) { c.e_floor = 0.0; }), "e_floor");
  expect_field(kep([](QLawKeplerianConfig& c) { c.sin_i_floor = 0.5; }), "sin_i_floor");
  expect_field(kep([nan](QLawKeplerianConfig& c) { c.weights[4] = nan; }), "weights[argp]");
  // the defaults are valid
  EXPECT_NO_THROW(QLaw());
  EXPECT_NO_THROW(QLawKeplerian());
  std::printf("input validation: 20 bad configurations rejected with their field named\n");
}

// ---- the mission's transfer leg --------------------------------------------------------------

TEST(QLawMission, TransferLegConverges) {
  // BENCHMARKS `seed-leg` (Sah et al. 2021, Table 1): a = 6928.14 km, e = 0.00472, i = 95 deg,
  // RAAN 140.372, argp 216.9, anomaly 120 -> a = 7046.14 km, e = 0, i = 98.3 deg. The MEE law
  // targets h, k of i = 98.3 deg at the initial RAAN (the node is free in the paper; holding it is
  // the impulsive plane change's choice too). Assumed thruster (the paper gives only 1,036 N s of
  // total impulse): 0.1 N, Isp 220 s, 24 kg; two-body; coasting at eta_abs 0.01 (what the
  // always-on law needs near its target, README_qlaw.md). Pass: converged; delta-v above the
  // smallest possible cost of a 3.3 deg plane change at the lowest speed on the way,
  // 2 v sin(di/2) with v = sqrt(mu / 7046.14) (433.1 m/s; 430 allows for e = 0.0047). The time
  // and delta-v are printed against Edelbaum (686.08 m/s) and the impulsive 465.35 / 439.27 m/s.
  const double mu = 398600.4418, deg = std::numbers::pi / 180.0;
  const Keplerian<double> k0{6928.14, 0.00472, 95.0 * deg, 140.372 * deg, 216.9 * deg, 120.0 * deg};
  QLawConfig c;
  c.mu_km3_s2 = mu;
  const double t_half = std::tan(0.5 * 98.3 * deg);
  c.target = {7046.14, 0.0, 0.0, t_half * std::cos(140.372 * deg), t_half * std::sin(140.372 * deg), 0.0};
  c.tolerances = {1.0, 1e-3, 1e-3, 1e-3, 1e-3};
  c.shaping.k = 100.0;
  c.coasting = {0.01, 0.0, 36};
  GuidedSystem<double, QLaw> sys;
  sys.forces.gravity = {GravityModel{mu, 6378.137, {}}, 0};
  sys.law = QLaw(c);
  sys.thrust_n = 0.1;
  sys.mdot_kg_s = 0.1 / (220.0 * lotus::g0_m_s2);
  sys.dry_mass_kg = 10.0;
  ode::Settings st;
  st.rtol = st.atol = 1e-10;
  st.max_steps = 2'000'000;
  ode::Engine<ode::Dop853, GuidedSystem<double, QLaw>, double> eng(sys, st);
  eng.start(0.0, y_of(keplerian_to_cartesian(k0, mu), 24.0), 30 * 86400.0);
  eng.run();
  const double dv = 220.0 * lotus::g0_m_s2 * std::log(24.0 / eng.y()[6]);
  const Keplerian<double> kf = cartesian_to_keplerian(state_of(eng.y()), mu);
  std::printf(
      "mission leg (Q-law): %s after %.3f d, dv %.2f m/s (Edelbaum 686.08, impulsive 465.35 / 439.27); "
      "a %.3f km, e %.5f, i %.4f deg; total impulse %.0f N s (ADN: 1036)\n",
      std::string(to_string(eng.outcome())).c_str(), eng.t() / 86400.0, dv, kf.a_km, kf.e, kf.i / deg,
      (24.0 - eng.y()[6]) * 220.0 * lotus::g0_m_s2);
  EXPECT_EQ(eng.outcome(), Outcome::converged);
  EXPECT_GT(dv, 430.0);
}

TEST(QLawDirection, DirectionAloneEqualsTheCommandsDirection) {
  // GuidedSystem's equations of motion call QLaw::direction (no effectivity sampling); it must
  // be exactly command().dir_ric, or flights with and without coasting events would differ.
  const QLaw law(gto_geo_config(36));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int t = 0; t < 50; ++t) {
    const Keplerian<double> k{
        0.6 + 0.3 * (u(rng) + 1), 0.3 * (u(rng) + 1), 0.4 * (u(rng) + 1), 3 * u(rng), 3 * u(rng), 3 * u(rng)};
    const CartesianState<double> s = keplerian_to_cartesian(k, 1.0);
    const Vec3<double> a = law.direction(s, 1.0, 0.0149), b = law.command(s, 1.0, 0.0149).dir_ric;
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.y, b.y);
    EXPECT_EQ(a.z, b.z);
  }
}

// ---- plane free: weights of 0 on h and k mean "not driven" -----------------------------------

namespace {
/// A plane-free raise (W_h = W_k = 0) to an eccentric target, a = 7000 -> 11000 km, e = 0.01 ->
/// 0.2 with its periapsis at raan + argp = 1 rad, 0.5 N on 100 kg (Isp 1500 s), on the held
/// scheme (2.5 deg segments, hold_tol 1e-6); J2 on when j2 (vallado's field to degree 2).
Outcome plane_free_raise(double i0_rad, bool j2, double t_end_s, Keplerian<double>& k_start, Keplerian<double>& k_end) {
  const double mu = kMuEarth;
  QLawConfig c;
  c.mu_km3_s2 = mu;
  c.target = {11000.0, 0.2 * std::cos(1.0), 0.2 * std::sin(1.0), 0.0, 0.0, 0.0};
  c.weights = {1.0, 1.0, 1.0, 0.0, 0.0};
  c.tolerances = {10.0, 1e-3, 1e-3, 1e-3, 1e-3};
  GuidedSystem<double, QLaw, Formulation::mee> sys;
  sys.forces.gravity = {vallado, j2 ? 2 : 0};
  sys.law = QLaw(c);
  sys.thrust_n = 0.5;
  sys.mdot_kg_s = 0.5 / (1500.0 * lotus::g0_m_s2);
  sys.dry_mass_kg = 50.0;
  sys.altitude_floor_km = 100.0;
  k_start = {7000.0, 0.01, i0_rad, 0.3, 0.2, 0.1};
  ode::Settings st;
  st.hold_step_rad = 2.5 * std::numbers::pi / 180.0;
  st.hold_tol = 1e-6;
  ode::HeldEngine<ode::Rk4, decltype(sys), double> eng(sys, st);
  eng.start(0.0, sys.initial_state(keplerian_to_cartesian(k_start, mu), 100.0), t_end_s);
  eng.run();
  k_end = cartesian_to_keplerian(sys.cartesian(eng.y()), mu);
  return eng.outcome();
}
}  // namespace

TEST(QLawPlaneFree, ZeroPlaneWeightsLeaveTheInclinationAlone) {
  // With W_h = W_k = 0 the law must not thrust out of the plane: D_C also carries the f, g rows'
  // cross-track terms (the equinoctial frame turns with the plane), which before this fix steered
  // the eccentricity vector by tilting the plane (measured on this case: two-body, i from 0.570 to
  // 0.797 deg; with J2, 0.570 to 8.44 deg; the guidance issue's 6U case went from 0.57 to 38 deg).
  // Two-body: with no cross-track thrust the Gauss equations give dh/dt = dk/dt = 0 exactly (Betts
  // 2010, eq. 6.37), so i is constant to rounding: bound 1e-12 rad.
  const double deg = std::numbers::pi / 180.0;
  for (double i0 : {0.57 * deg, 20.0 * deg}) {
    Keplerian<double> k0, kf;
    const Outcome o = plane_free_raise(i0, false, 30 * 86400.0, k0, kf);
    std::printf("plane free, two-body, i0 %.2f deg: %s, a %.1f km, e %.4f, i %.12f deg (delta %.2e rad)\n", i0 / deg,
                std::string(to_string(o)).c_str(), kf.a_km, kf.e, kf.i / deg, kf.i - i0);
    EXPECT_EQ(o, Outcome::converged);
    EXPECT_LE(std::abs(kf.i - i0), 1e-12);
  }
  // J2 (five days of the raise): no cross-track thrust and no secular J2 rate of i (Kozai 1959),
  // so the osculating i moves only by J2's short-period terms, delta_i = (3 J2 Re^2 / (8 p^2))
  // sin 2i [cos 2u + e cos(f + 2 argp) + (e / 3) cos(3 f + 2 argp)] (Kozai 1959, first order);
  // two osculating values differ by at most twice its largest amplitude on the way: bound
  // 2 (3 J2 Re^2 / (8 p_min^2)) |sin 2i| (1 + 4 e_max / 3), p_min the start's p, e_max = 0.25.
  for (double i0 : {0.57 * deg, 20.0 * deg}) {
    Keplerian<double> k0, kf;
    plane_free_raise(i0, true, 5 * 86400.0, k0, kf);
    const double p0 = k0.a_km * (1.0 - k0.e * k0.e);
    const double ratio = vallado.re_km / p0;
    const double bound =
        2.0 * 3.0 * vallado.j[2] * ratio * ratio / 8.0 * std::abs(std::sin(2.0 * i0)) * (1.0 + 1.0 / 3.0);
    std::printf("plane free, J2, i0 %.2f deg: a %.1f km, e %.4f, |delta i| %.3e rad (bound %.3e)\n", i0 / deg, kf.a_km,
                kf.e, std::abs(kf.i - i0), bound);
    EXPECT_LE(std::abs(kf.i - i0), bound);
  }
}

TEST(QLawPlaneFree, NoCrossTrackThrustFromEitherLawWhenThePlaneIsFree) {
  // Both laws, plane free (equinoctial W_h = W_k = 0; classical W_i = W_raan = 0, with argp
  // weighted, whose row has a cross-track term), at 200 random states (a 7000..40000 km,
  // e 0..0.7, i 1..80 deg): the command's cross-track component is exactly 0 (tolerance 0), and
  // with the plane weighted it is not (the test can fail both ways).
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> ua(7000.0, 40000.0), ue(0.0, 0.7), ui(1.0, 80.0), uang(0.0, two_pi);
  QLawConfig qc;
  qc.mu_km3_s2 = kMuEarth;
  qc.target = {26000.0, 0.3, 0.1, 0.0, 0.0, 0.0};
  qc.weights = {1.0, 1.0, 1.0, 0.0, 0.0};
  QLawKeplerianConfig kc;
  kc.mu_km3_s2 = kMuEarth;
  kc.target = {26000.0, 0.3, 0.2, 0.5, 1.0, 0.0};
  kc.weights = {1.0, 1.0, 0.0, 0.0, 1.0};
  const QLaw free_q(qc);
  const QLawKeplerian free_k(kc);
  qc.weights[3] = qc.weights[4] = 1.0;
  kc.weights[2] = 1.0;
  const QLaw tied_q(qc);
  const QLawKeplerian tied_k(kc);
  double worst = 0.0, tied_min = 1.0;
  for (int n = 0; n < 200; ++n) {
    const Keplerian<double> k{ua(rng), ue(rng), ui(rng) * std::numbers::pi / 180.0, uang(rng), uang(rng), uang(rng)};
    const CartesianState<double> s = keplerian_to_cartesian(k, kMuEarth);
    worst = std::max({worst, std::abs(free_q.command(s, 100.0, 1e-7).dir_ric.z),
                      std::abs(free_k.command(s, 100.0, 1e-7).dir_ric.z)});
    tied_min = std::min({tied_min, std::abs(tied_q.command(s, 100.0, 1e-7).dir_ric.z) +
                                       std::abs(tied_k.command(s, 100.0, 1e-7).dir_ric.z)});
  }
  std::printf("plane free: largest |u_C| %.1e over 200 states (plane weighted: smallest %.1e)\n", worst, tied_min);
  EXPECT_EQ(worst, 0.0);
  EXPECT_GT(tied_min, 0.0);
}
