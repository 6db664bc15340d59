#pragma once
// A mission scenario: what `lotus run FILE` reads (studies/scenario/scenario_file.hpp parses and
// validates the TOML; studies/scenarios/debris_chase.toml is the reference file). Plain values in
// the units their names carry; angles in degrees where the name says `_deg`.
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace lotus::studies {

struct LawTables;  // studies/legs/law_spec.hpp

/// An orbit given by classical elements (a, e, i, RAAN, argp, true anomaly at the epoch), by a
/// Cartesian state (GCRF or TEME) or by a two-line element set (SGP4, TEME -> GCRF at the scenario
/// epoch): exactly one (studies/start/start_reader.hpp reads and converts all three).
struct OrbitSpec {
  double a_km = 0.0, e = 0.0, i_deg = 0.0, raan_deg = 0.0, argp_deg = 0.0, ta_deg = 0.0;
  std::optional<std::string> tle_line1, tle_line2;    ///< both set: the TLE is used instead
  std::optional<std::array<double, 3>> r_km, v_km_s;  ///< both set: the Cartesian state is used instead
  std::string frame = "gcrf";                         ///< of r_km, v_km_s: gcrf | teme
  /// [target.orbit] raan = "free": the target plane's node is the chaser's at the epoch (raan_deg
  /// set so by the scenario reader), "moving" (default): raan_deg as given, moving with the forces.
  std::string raan = "moving";
  bool is_tle() const { return tle_line1.has_value() && tle_line2.has_value(); }
  bool is_cartesian() const { return r_km.has_value() && v_km_s.has_value(); }
  bool is_elements() const { return !is_tle() && !is_cartesian(); }
};

struct ChaserSpec {
  double dry_mass_kg = 0.0;
  double propellant_kg = 0.0;
  double cd = 2.2, drag_area_m2 = 0.0;
  double cr = 1.3, srp_area_m2 = 0.0;
  OrbitSpec orbit;
};

struct ThrusterSpec {
  double thrust_n = 0.0;
  double isp_s = 0.0;
  double total_impulse_n_s = 0.0;            ///< what the propulsion module can deliver (feasibility)
  double min_impulse_bit_n_s = 0.0;          ///< smallest impulse it can give (feasibility of small burns)
  double duty_on_s = 0.0, duty_off_s = 0.0;  ///< 0, 0: thrust whenever commanded
};

/// The target: a body (mass, drag and SRP surfaces: what a chase and a capture need) or, when
/// [target] gives only its orbit (has_body false), an orbit the transfer aims at, flown as a
/// massless point (no surface forces).
struct TargetSpec {
  std::string name = "target";
  double mass_kg = 0.0;  ///< 1 (a placeholder: no surface forces act) without a body
  double cd = 2.2, drag_area_m2 = 0.0;
  double cr = 1.3, srp_area_m2 = 0.0;
  OrbitSpec orbit;
  bool has_body = true;  ///< last, so that {name, mass_kg, ..., orbit} initialisers keep their order
};

struct PropagatorSpec {
  std::string forces = "j2";  ///< studies/forces/presets.hpp: two-body | j2 | zonal | medium | hpop
  std::string integrator = "dop853";
  double rtol = 1e-11, atol = 1e-11;
  int hpop_degree = 70;
  /// How a_km of the orbits (and the transfer's target radius, the de-orbit altitude) are read:
  /// "osculating" at the epoch, or "mean": the orbit average of the osculating value over one
  /// revolution in the scenario's force model (what a Hohmann between "circles" means when J2
  /// makes the osculating a swing by +-9 km per revolution). Two-body: the same.
  std::string semi_major_axis = "osculating";
  /// The central body's GM and reference radius for the point-mass and zonal presets (two-body,
  /// j2, j2-drag, zonal); 0: the preset's own (GGM05S: 398600.4415 km^3/s^2, 6378.1363 km,
  /// studies/forces/README.md). The full-field presets take both from their .gfc file.
  double mu_km3_s2 = 0.0, re_km = 0.0;
};

/// Guidance-law settings of a low-thrust transfer, targets a, e, i: the leg's stop (tolerances,
/// max_duration_s) and the shorthand every law's spec is expanded from (studies/legs/leg_laws.hpp
/// leg_law_settings), unless the phase gave that law's own table.
struct LawSpec {
  double a_tol_km = 1.0, e_tol = 5e-4, i_tol_deg = 0.01;
  double w_a = 1.0, w_e = 1.0, w_i = 1.0;
  double eta_min = 0.0;   ///< DAG efficiency threshold; Q-law relative effectivity threshold
  double qlaw_k = 100.0;  ///< Q-law penalty sharpness
  double max_duration_s = 30 * 86400.0;
  /// The laws whose table [phase.law.<law>] the scenario gave (qlaw, qlaw-keplerian, dag,
  /// kluever: studies/scenario/law_tables.hpp), each read over the shorthand above; null: none.
  std::shared_ptr<const LawTables> tables;
};

/// One phase of the sequence.
///  kind "transfer": method impulsive | finite-burn | dag | qlaw | qlaw-keplerian | kluever;
///    `compare` lists other methods
///    flown from the same start and reported beside it (the sequence goes on with `method`).
///  kind "chase": method cw-vbar (phasing to the first hold point, CW hops along V-bar, each
///    targeted on the nonlinear propagator, closed-loop terminal hop, hold).
///  kind "capture": the bodies join after hold_s (held by station keeping); mass and area add.
///  kind "deorbit": method hohmann (to a circle at target_altitude_km) | single-burn (perigee at
///    target_altitude_km).
///  kind "decay": free flight under drag until end_altitude_km or max_duration_s.
struct PhaseSpec {
  std::string name;
  std::string kind;
  std::string method;
  std::vector<std::string> compare;
  // transfer (impulsive)
  std::string plane_change = "separate";  ///< separate | at-second-burn | optimal-split
  std::string first_burn = "perigee";     ///< perigee | apogee : where the first Hohmann burn is
  double coast_before_s = 0.0;            ///< free flight before the phase's first action
  LawSpec law;                            ///< dag / qlaw / qlaw-keplerian / kluever
  // chase
  std::vector<double> hops_in_track_m;  ///< V-bar aim points (chaser - target, in-track, m), far to near
  double hop_duration_s = 0.0;          ///< each CW hop's transfer time (0: half an orbit)
  int phasing_max_revs = 30;            ///< phasing orbit revolutions allowed
  double hold_s = 0.0;                  ///< hold at the last aim point (chase, capture)
  double station_keeping_s = 600.0;     ///< interval of the hold's corrective burns
  // deorbit / decay
  double target_altitude_km = 250.0;
  double end_altitude_km = 120.0;
  double max_duration_s = 365 * 86400.0;
};

struct OutputSpec {
  double sample_s = 60.0;  ///< time-history sample interval
};

/// The capture's unknowns swept after the main sequence (the paper gives no debris mass or area):
/// each pair (mass, area) of the full-factorial grid flies capture -> de-orbit -> decay again from
/// the state at capture. Empty lists: no sweep.
struct CaptureSweepSpec {
  std::vector<double> debris_mass_kg;
  std::vector<double> debris_area_m2;  ///< drag and SRP area of the debris
};

struct Scenario {
  std::string file;  ///< where it came from (for error messages and the manifest)
  std::string name;
  std::string epoch_utc;  ///< ISO 8601
  ChaserSpec chaser;
  ThrusterSpec thruster;
  TargetSpec target;
  PropagatorSpec propagator;
  std::vector<PhaseSpec> phases;
  OutputSpec output;
  CaptureSweepSpec sweep;
};

}  // namespace lotus::studies
