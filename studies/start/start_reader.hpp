#pragma once
// The one reader of a start (or a target orbit): every command that takes a start reads it here,
// with the same keys, the same checks and the same messages: scenario files ([chaser.orbit] and
// [target.orbit] of `lotus run`, `pareto`, `sweep`, `fidelity`, `optimize`, `ocp`), batch files (a
// case's `start = {...}`) and `lotus propagate --start FILE` (a file with a [start] table).
//
// A start is exactly one of three forms (keys of one TOML table):
//   elements   a_km, e, i_deg (required), raan_deg, argp_deg, ta_deg (default 0, wrapped to
//              [0, 360)): classical osculating elements at the epoch, converted at the force
//              model's GM (Vallado, 4th ed., algorithm 10 COE2RV).
//   cartesian  r_km = [x, y, z], v_km_s = [vx, vy, vz], frame = "gcrf" (default) | "teme": the
//              state at the epoch; TEME is turned into GCRF by the IAU-76/FK5 chain with EOP
//              (core/frames/earth_orientation.hpp teme_to_gcrf), as SGP4's output is.
//   tle        tle_line1, tle_line2: SGP4 (core/sgp4/) propagated from the TLE's epoch to the start
//              epoch, TEME -> GCRF (core/sgp4/tle_gcrf.hpp).
// "Give exactly one of" is checked (keys of two forms are an error naming both). Every error is a
// lotus::InputError naming the file, the TOML path of the key, the value and what is valid.
#include <array>
#include <optional>
#include <string>

#include "core/elements/elements.hpp"
#include "studies/mission/scenario.hpp"
#include "studies/scenario/toml_reader.hpp"

namespace lotus::studies {

/// The body the start orbits, for the checks: its radius (a periapsis below it is refused) and the
/// words for it in messages; max_a_km bounds a (inf: none).
struct StartBody {
  double re_km = 6378.137;
  std::string re_words = "the Earth's equatorial radius";
  double max_a_km = 1.0e6;
  double mu_km3_s2 = 398600.4415;  ///< for the check that a Cartesian start is an ellipse
  std::string max_a_words =
      "lotus run's budget: inside the Earth's sphere of influence, ~9.2e5 km";  ///< "" with max_a_km = inf
};

/// The keys a start table takes (all three forms).
const toml_reader::Keys& start_keys();

/// Reads the start in table `t` (the caller checks its keys: start_keys() and any of its own).
/// Exactly one form; elements and Cartesian states checked against `body`.
OrbitSpec read_start(const toml_reader::Table& t, const StartBody& body = {});

/// The start's state at the epoch (TT s past J2000) in GCRF, km and km/s. Elements are converted
/// at mu_km3_s2; a TLE SGP4 cannot propagate to the epoch is an InputError naming
/// `field`.tle_line1 (where = `file`). A TLE or a TEME state needs the EOP table (data/eop).
CartesianState<double> start_state(const OrbitSpec& o, const std::string& file, const std::string& field,
                                   double epoch_tt_s, double mu_km3_s2);

/// The form's name: "elements", "cartesian" or "tle".
std::string start_form(const OrbitSpec& o);

}  // namespace lotus::studies
