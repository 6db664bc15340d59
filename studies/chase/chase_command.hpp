#pragma once
// `lotus chase FILE`: the chase's propellant/time front (optim/chase/chase_hops.hpp) for a mission
// scenario (studies/scenario/scenario_file.hpp). The chase starts where the mission's chase hops
// start: at rest at the first hold point's distance (|hops_in_track_m[0]| of the scenario's chase
// phase, 1 km in debris_chase.toml) on the approach axis, and ends at the last one's (1 m); the
// debris's orbit is the scenario's target orbit at the epoch (mean a with semi_major_axis =
// "mean"), the chaser's mass its start mass (dry + propellant), both bodies' drag and SRP from the
// scenario, forces the scenario's preset (--forces overrides). The phasing before the first hold
// point is not part of this problem (lotus run flies it).
//
// Every combination of approach (vbar-behind, vbar-ahead, rbar-below), hops outside the keep-out
// sphere (1 ... --max-outside) and inside it (1 ... --max-inside) is solved for each time bound
// (--time-caps-h, and no bound): least propellant by Ipopt on the CW model, flown and checked on
// the nonlinear propagation. Outputs in --out (default results/mission_fronts/chase):
// chase_plans.csv (every solve: configuration, bound, status, accepted, delta-v, time, holds,
// durations, abort distances), chase_front.csv (the accepted plans that no other accepted plan
// beats in both propellant and time), chase_summary.json (settings, the best plan per approach,
// the front) and chase_front.png (studies/chase/plot_chase.py, run by the command), manifest.json.
// Exit 0 when some plan is accepted, 1 when none is; 2 on bad input.
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace lotus::studies {

struct ChaseCommandOptions {
  std::string file;
  std::string out_dir = "results/mission_fronts/chase";
  std::optional<std::string> forces;  ///< overrides the scenario's preset
  double keep_out_m = 200.0;
  double corridor_deg = 10.0;
  double abort_horizon_h = 24.0;
  std::vector<double> time_caps_h = {0.5, 0.75, 1.0, 1.5, 2.0};
  int max_outside = 3, max_inside = 3;
  bool json = false;
  bool quiet = false;
  bool overwrite = false;
};

int chase_command(const ChaseCommandOptions& opt, std::ostream& out, std::ostream& log);

}  // namespace lotus::studies
