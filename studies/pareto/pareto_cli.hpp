#pragma once
// The `lotus pareto` flags beyond those studies/cli/main.cpp registers itself: the Q-law's node and
// the optional decision variables (studies/pareto/pareto_command.hpp explains each). Header-only:
// CLI11 is linked to the `lotus` executable only. The values are kept as text and checked by
// run_pareto, so that a bad value is an InputError (exit 2) naming the flag, the value and the
// valid range (which needs the scenario: its rated thrust, its law's max_duration_s).
//
// Use, in main.cpp after the pareto subcommand's own options:
//     lotus::studies::add_pareto_options(pa, par);
#include <CLI/CLI.hpp>

#include "studies/pareto/pareto_command.hpp"

namespace lotus::studies {

inline void add_pareto_options(CLI::App* pareto, ParetoOptions& opt) {
  pareto
      ->add_option("--laws", opt.laws,
                   "The laws whose fronts are flown, each once: dag, qlaw, qlaw-keplerian, kluever (settings: the "
                   "scenario's [phase.law] and its law tables)")
      ->delimiter(',')
      ->capture_default_str();
  pareto
      ->add_option("--qlaw-node", opt.qlaw_node,
                   "The Q-law's target node under J2: moving (the debris's node at its J2 rate, re-flown to the stop "
                   "time, as lotus run) | fixed (the epoch's RAAN held)")
      ->capture_default_str();
  pareto->add_option("--thrust-n", opt.thrust_n,
                     "Thrust level [N] as a decision variable LO:HI (or one value F for every leg), within the "
                     "scenario's rated thrust (0 < LO <= HI <= thruster.thrust_n); the mass flow follows at its Isp");
  pareto->add_option("--start-delay-days", opt.start_delay_days,
                     "Delay of the leg's start [d] as a decision variable LO:HI (or one value): chaser and debris "
                     "coast to the delayed start; the time of flight objective is delay + leg");
}

}  // namespace lotus::studies
