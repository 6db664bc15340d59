// `lotus propagate`: the command's report and its errors.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/errors/input_error.hpp"
#include "studies/propagate/propagate_command.hpp"

using namespace lotus;
using namespace lotus::studies;

TEST(PropagateCommand, TwoBodyJsonMatchesClosedForm) {
  // REFERENCES case 2 through the command line's code path: two-body with mu = 398600.4415
  // (the GGM05S value) lands within 1 mm of the closed-form state after one day.
  PropagateOptions o;
  o.forces = "two-body";
  o.gravity = "ggm05s";
  o.rtol = o.atol = 1e-13;
  o.json = true;
  std::ostringstream out;
  run_propagate(o, out);
  const auto j = nlohmann::json::parse(out.str());
  const double dx = j["r_km"][0].get<double>() + 5971.194191670, dy = j["r_km"][1].get<double>() - 3945.506653223,
               dz = j["r_km"][2].get<double>() - 2864.636618417;
  const double err_m = std::sqrt(dx * dx + dy * dy + dz * dz) * 1e3;
  std::printf("lotus propagate two-body: %.3e m from the closed form, %d steps\n", err_m, j["steps"].get<int>());
  EXPECT_LT(err_m, 1e-3);
  EXPECT_EQ(j["outcome"], "time_limit");
  EXPECT_GT(j["steps"].get<int>(), 0);
}

TEST(PropagateCommand, Dprkn12MatchesTheClosedFormAndRefusesDrag) {
  // The same REFERENCES case 2 with the Runge-Kutta-Nystrom 12(10) pair: within 1 mm of the
  // closed form, in fewer steps than DOP853 at the same tolerance; a drag model (velocity
  // dependent) is an InputError naming the cause, not a silently wrong flight.
  PropagateOptions o;
  o.forces = "two-body";
  o.gravity = "ggm05s";
  o.rtol = o.atol = 1e-13;
  o.json = true;
  o.integrator = "dprkn12";
  std::ostringstream out;
  run_propagate(o, out);
  const auto j = nlohmann::json::parse(out.str());
  const double dx = j["r_km"][0].get<double>() + 5971.194191670, dy = j["r_km"][1].get<double>() - 3945.506653223,
               dz = j["r_km"][2].get<double>() - 2864.636618417;
  const double err_m = std::sqrt(dx * dx + dy * dy + dz * dz) * 1e3;
  o.integrator = "dop853";
  std::ostringstream out853;
  run_propagate(o, out853);
  const auto j853 = nlohmann::json::parse(out853.str());
  std::printf("lotus propagate two-body, dprkn12: %.3e m, %d steps (dop853 %d)\n", err_m, j["steps"].get<int>(),
              j853["steps"].get<int>());
  EXPECT_LT(err_m, 1e-3);
  EXPECT_EQ(j["integrator"], "dprkn12");
  EXPECT_LT(j["steps"].get<int>(), j853["steps"].get<int>());
  o.integrator = "dprkn12";
  o.drag = "exponential";
  std::ostringstream out_drag;
  EXPECT_THROW(run_propagate(o, out_drag), InputError);
}

TEST(PropagateCommand, AllForcesRunToTheEnd) {
  PropagateOptions o;
  o.forces = "zonal";
  o.drag = "harris-priester";
  o.sun = o.moon = o.srp = true;
  o.json = true;
  std::ostringstream out;
  run_propagate(o, out);
  const auto j = nlohmann::json::parse(out.str());
  EXPECT_EQ(j["outcome"], "time_limit");
  EXPECT_EQ(j["t_s"].get<double>(), 86400.0);
}

TEST(PropagateCommand, FullFieldPresetsRun) {
  // medium and hpop read data/gravity and data/eop from the repository and fly one day.
  for (const char* preset : {"medium", "hpop"}) {
    PropagateOptions o;
    o.forces = preset;
    o.json = true;
    std::ostringstream out;
    run_propagate(o, out);
    const auto j = nlohmann::json::parse(out.str());
    EXPECT_EQ(j["outcome"], "time_limit") << preset;
  }
}

TEST(PropagateCommand, TextReportNamesOutcomeStepsAndTime) {
  PropagateOptions o;
  std::ostringstream out;
  run_propagate(o, out);
  const std::string s = out.str();
  EXPECT_NE(s.find("outcome    time_limit"), std::string::npos) << s;
  EXPECT_NE(s.find("accepted"), std::string::npos) << s;
  EXPECT_NE(s.find("time taken"), std::string::npos) << s;
}

TEST(PropagateCommand, BadOptionsNameTheFieldAndValue) {
  auto expect_error = [](PropagateOptions o, const std::string& field, const std::string& value) {
    std::ostringstream out;
    try {
      run_propagate(o, out);
      ADD_FAILURE() << "accepted bad " << field;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
      EXPECT_NE(std::string(e.what()).find(value), std::string::npos) << e.what();
    }
  };
  PropagateOptions o;
  o.forces = "j7";
  expect_error(o, "--forces", "j7");
  o = {};
  o.gravity = "wgs72";
  expect_error(o, "--gravity", "wgs72");
  o = {};
  o.integrator = "euler";
  expect_error(o, "method", "euler");
  o = {};
  o.mass_kg = -1.0;
  expect_error(o, "--mass-kg", "-1");
  o = {};
  o.rtol = 0.0;
  expect_error(o, "rtol", "0");
  o = {};
  o.elements = std::array<double, 6>{7000.0, 1.5, 98.0, 0.0, 0.0, 0.0};  // e >= 1 with a > 0
  std::ostringstream out;
  EXPECT_THROW(run_propagate(o, out), InputError);
  o = {};
  o.forces = "hpop";
  o.drag = "exponential";
  expect_error(o, "--forces", "hpop");
  o = {};
  o.forces = "warp";
  expect_error(o, "--forces", "warp");
  o = {};
  o.drag = "jacchia";
  expect_error(o, "--drag", "jacchia");
  o = {};
  o.epoch_utc = "2022-13-01T00:00:00Z";
  EXPECT_THROW(run_propagate(o, out), InputError);
  o = {};
  o.drag = "exponential";
  o.area_m2 = -1.0;
  expect_error(o, "drag_area_m2", "-1");
  o = {};
  o.state[0] = std::nan("");
  EXPECT_THROW(run_propagate(o, out), InputError);
}
