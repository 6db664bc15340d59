#pragma once
// Force-model presets, the scenario-level names of lotus's fidelity levels:
//   two-body  point mass (GGM05S mu)
//   j2        point mass + J2 (GGM05S)
//   j2-drag   J2 + Vallado's exponential drag (co-rotating atmosphere)
//   zonal     J2..J6 (GGM05S)
//   medium    GGM05S 8x8 in ITRF, Vallado's exponential drag, Sun and Moon
//   hpop      GGM05S 70x70 (degree settable), NRLMSISE-00 drag driven by the CSSI space-weather
//             file, Sun, Moon, SRP with the conical shadow
// The full-field presets read data/gravity/GGM05S.gfc, data/eop/finals.all.iau2000.txt and (hpop)
// data/spaceweather/sw19571001.txt from the data folder (the repository's data/, or
// $LOTUS_DATA_DIR).
#include <string>
#include <string_view>

#include "core/dynamics/force_model.hpp"
#include "core/frames/eop.hpp"

namespace lotus::studies {

struct BodyProperties {
  double cd = 2.2;
  double drag_area_m2 = 0.06;
  double cr = 1.3;
  double srp_area_m2 = 0.06;
};

/// The data folder: $LOTUS_DATA_DIR if set, else an installed lotus's P/share/lotus/data
/// (studies/install/install_paths.hpp), else the repository's data/ (fixed at build time).
std::string data_dir();

/// The IERS finals table of the data folder (read once per process).
const EopTable& eop_table();

/// The preset `name` at the epoch (TT s past J2000). `where` names the source in errors (a file
/// and field, or a command-line option); unknown names are an InputError listing the valid ones.
ForceModel force_preset(std::string_view name, double epoch_tt_s, const BodyProperties& body,
                        const std::string& where = "forces", int hpop_degree = 70);

}  // namespace lotus::studies
