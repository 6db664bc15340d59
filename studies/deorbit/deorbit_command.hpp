#pragma once
// `lotus deorbit FILE`: the de-orbit trade of a mission scenario (studies/deorbit/deorbit_trade.hpp).
// The stack starts on the debris's orbit at the epoch (the scenario's target orbit; mean a with
// semi_major_axis = "mean"), the chaser's mass its start mass (dry + propellant: an upper bound
// on what is left at capture), forces the scenario's preset (--forces overrides), the thruster and
// the transfer phase's law settings of the scenario. Plans: single-burn to each perigee of
// --perigees-km, hohmann to each circle of --circles-km, and (--laws) each guidance law to each
// circle. The impulsive plans are flown for every debris (mass, area) of the scenario's capture
// sweep, the laws for the scenario's own debris (its mass_kg, drag_area_m2). Decay to the
// scenario's decay end_altitude_km (120 km) within --decay-days.
// Outputs in --out (default results/mission_fronts/deorbit): deorbit_trade.csv (every row:
// plan, debris, delta-v, propellant, manoeuvre time, re-entry time, outcome, the 5- and 25-year
// rules met / violated / unknown), deorbit_front.csv (the scenario debris's plans meeting --rule,
// none beaten in both propellant and re-entry time), deorbit_summary.json, deorbit_trade.png
// (studies/deorbit/plot_deorbit.py), manifest.json. Exit 0 when some plan meets the rule for every
// debris, 1 otherwise; 2 on bad input.
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace lotus::studies {

struct DeorbitCommandOptions {
  std::string file;
  std::string out_dir = "results/mission_fronts/deorbit";
  std::optional<std::string> forces;
  std::vector<double> perigees_km = {60.0, 150.0, 200.0, 250.0};
  std::vector<double> circles_km = {200.0, 250.0};
  std::vector<std::string> laws = {"dag", "qlaw"};
  double rule_years = 25.0;  ///< 5 or 25
  double decay_days = 365.0;
  int threads = 0;  ///< 0: all cores
  bool json = false;
  bool quiet = false;
  bool overwrite = false;
};

int deorbit_command(const DeorbitCommandOptions& opt, std::ostream& out, std::ostream& log);

}  // namespace lotus::studies
