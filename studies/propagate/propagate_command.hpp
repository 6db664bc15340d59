#pragma once
// `lotus propagate`: one trajectory from the command line, printing the final state, the step
// count and the time taken (human-readable or one JSON object).
#include <array>
#include <iosfwd>
#include <optional>
#include <string>

#include "core/dynamics/force_model.hpp"

namespace lotus::studies {

struct PropagateOptions {
  /// Cartesian start (km, km/s). Default: the one-day LEO case of the validation suite
  /// (REFERENCES case 2/3).
  std::array<double, 6> state{-2436.45, -2436.45, 6891.037, 5.088611, -5.088611, 0.0};
  /// Classical elements (a_km, e, i_deg, raan_deg, argp_deg, ta_deg); replaces `state` when set.
  std::optional<std::array<double, 6>> elements;
  /// A TOML file with a [start] table (studies/start/start_reader.hpp: elements, Cartesian or TLE);
  /// replaces `state` and `elements` when set.
  std::optional<std::string> start_file;
  double mass_kg = 12.0;
  double duration_s = 86400.0;
  std::string forces = "j2";                       ///< two-body | j2 | zonal (J2..J6)
  std::string gravity = "egm96";                   ///< egm96 | ggm05s
  std::string epoch_utc = "2022-01-20T06:15:00Z";  ///< the mission paper's epoch (Table 1)
  std::string drag = "none";                       ///< none | exponential | harris-priester
  double cd = 2.2;
  double area_m2 = 0.06;  ///< drag and SRP cross-section
  double cr = 1.3;
  bool sun = false, moon = false, srp = false;
  std::string integrator = "dop853";
  double rtol = 1e-12;
  double atol = 1e-12;
  double step_s = 10.0;  ///< fixed step of rk4
  bool json = false;
  /// --oem FILE: also write the trajectory (the start and every accepted integrator step) there as
  /// a CCSDS OEM 3.0 (studies/oem/README.md); empty: none.
  std::string oem_file;
};

/// Runs the propagation and writes the report to `out`. Throws InputError on bad options.
void run_propagate(const PropagateOptions& opt, std::ostream& out);

/// The force model run_propagate flies for `opt` at the epoch (TT s past J2000): the Python
/// bindings' lotus.propagate builds it here, so that it flies what `lotus propagate` flies.
ForceModel propagate_force_model(const PropagateOptions& opt, double epoch_tt_s);

}  // namespace lotus::studies
