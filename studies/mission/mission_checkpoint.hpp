#pragma once
// `lotus run --resume` (studies/store/journal.hpp, studies/store/README.md): what the results
// store of a mission run holds after each finished phase, and its description.
//
// One record per finished phase ("phase <i> <name>"), appended when the phase (and, for a
// transfer or a de-orbit, its `compare` alternatives) has finished: the phase's result, the
// history rows and alternative results it added, and the state the next phase starts from (the
// chaser's body, the hold point a chase leaves for the capture, whether the bodies have joined,
// the chaser just before the capture). On --resume run_mission sets the mission up as always,
// restores the stored phases and flies from the first phase the store does not hold; the
// target's ephemeris is one propagation from the epoch extended on demand in its own steps, so
// the states it gives do not depend on where a run began. A failed phase ends the sequence and is
// not stored (what follows it, the verdict, is cheap); nor are the verdict and the capture sweep,
// which run again from the stored phases.
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "studies/mission/flight.hpp"
#include "studies/mission/mission_result.hpp"

namespace lotus::studies {

struct MissionCheckpoint {
  PhaseResult phase;                      ///< the finished phase
  std::vector<HistoryRow> history;        ///< history rows added since the previous checkpoint
  std::vector<PhaseResult> alternatives;  ///< transfer_alternatives added since then
  Body body;                              ///< the chaser at the phase's end
  Vec3<double> hold_aim{};                ///< where the last chase holds (RIC, m)
  bool joined = false;                    ///< chaser and debris joined (after a capture)
  std::optional<Body> at_capture;         ///< the chaser just before joining
};

/// Bit-exact binary form (doubles as their 8 bytes).
std::string encode_checkpoint(const MissionCheckpoint& c);
MissionCheckpoint decode_checkpoint(const std::string& payload);

/// The store's description of this run (reads the scenario file): the canonical scenario, the
/// options that change a result (forces, alternatives), the lotus version, the git commit of the
/// build and the hashes of the data files the forces read.
std::map<std::string, std::string> run_store_meta(const std::string& file, const std::optional<std::string>& forces,
                                                  bool alternatives);

}  // namespace lotus::studies
