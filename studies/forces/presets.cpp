#include "studies/forces/presets.hpp"

#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <optional>

#include "core/frames/eop.hpp"
#include "core/gravity/gfc_reader.hpp"
#include "core/spaceweather/space_weather.hpp"
#include "studies/install/install_paths.hpp"

namespace lotus::studies {

std::string data_dir() {
  if (const char* env = std::getenv("LOTUS_DATA_DIR"); env && *env) return env;
  // an installed lotus: P/share/lotus/data (studies/install/install_paths.hpp)
  static const std::optional<std::string> share = installed_share_dir();
  if (share) return *share + "/data";
  return LOTUS_DATA_DIR;
}

// Data files are read once per process (set-up, not the hot path).
const EopTable& eop_table() {
  static const EopTable table =
      EopTable::load_finals_file(data_dir() + "/eop/finals.all.iau2000.txt", FinalsNutation::dx_dy_iau2000a);
  return table;
}

namespace {
std::shared_ptr<const SpaceWeather> space_weather() {
  static const auto sw =
      std::make_shared<const SpaceWeather>(SpaceWeather::load_cssi_file(data_dir() + "/spaceweather/sw19571001.txt"));
  return sw;
}
std::shared_ptr<const HarmonicGravity> ggm05s_field(int degree) {
  static std::mutex m;
  static std::map<int, std::shared_ptr<const HarmonicGravity>> cache;
  std::lock_guard<std::mutex> lock(m);
  auto& f = cache[degree];
  if (!f)
    f = std::make_shared<const HarmonicGravity>(read_gfc(data_dir() + "/gravity/GGM05S.gfc", degree), degree, degree);
  return f;
}
}  // namespace

ForceModel force_preset(std::string_view name, double epoch_tt_s, const BodyProperties& body, const std::string& where,
                        int hpop_degree) {
  ForceModel fm;
  fm.gravity = {ggm05s, 0};
  fm.drag_cd = body.cd;
  fm.drag_area_m2 = body.drag_area_m2;
  fm.srp_cr = body.cr;
  fm.srp_area_m2 = body.srp_area_m2;
  if (name == "two-body") {
  } else if (name == "j2") {
    fm.gravity.n_max = 2;
  } else if (name == "j2-drag") {
    // The fast mission preset: J2 and Vallado's exponential atmosphere (co-rotating).
    fm.gravity.n_max = 2;
    fm.atmosphere = AtmosphereModel::exponential;
  } else if (name == "zonal") {
    fm.gravity.n_max = 6;
  } else if (name == "medium" || name == "hpop") {
    const int degree = name == "medium" ? 8 : hpop_degree;
    require_in_range(where, "hpop degree", degree, 2, 180, "must lie in [2, 180]");
    fm.field = EarthField::at_epoch(ggm05s_field(degree), epoch_tt_s, eop_table().at_tt(epoch_tt_s));
    fm.sun_gravity = fm.moon_gravity = true;
    if (name == "medium") {
      fm.atmosphere = AtmosphereModel::exponential;
    } else {
      fm.atmosphere = AtmosphereModel::nrlmsise00;
      fm.space_weather = space_weather();
      fm.srp = true;
      fm.shadow = ShadowModel::conical;
    }
  } else {
    throw InputError(where, "forces", std::string(name), "must be one of two-body, j2, j2-drag, zonal, medium, hpop");
  }
  fm.validate(where);
  return fm;
}

}  // namespace lotus::studies
