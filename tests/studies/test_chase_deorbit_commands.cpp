// lotus chase and lotus deorbit (studies/chase/chase_command.hpp, studies/deorbit/
// deorbit_command.hpp): bad options are InputErrors naming the option and what is valid (exit 2
// in the CLI), before any work or output folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>

#include "core/errors/input_error.hpp"
#include "studies/chase/chase_command.hpp"
#include "studies/deorbit/deorbit_command.hpp"

using namespace lotus;
using namespace lotus::studies;

namespace {
const std::string kScenario = std::string(LOTUS_SOURCE_DIR) + "/studies/scenarios/debris_chase.toml";

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ChaseCommand, BadOptionsNameTheOption) {
  const std::filesystem::path out = std::filesystem::path(LOTUS_BINARY_DIR) / "test_chase_command_out";
  std::ostringstream o, l;
  ChaseCommandOptions c;
  c.file = kScenario;
  c.out_dir = out.string();
  c.max_outside = 0;
  EXPECT_NE(error_of([&] { chase_command(c, o, l); }).find("--max-outside"), std::string::npos);
  c.max_outside = 2;
  c.time_caps_h = {-1.0};
  EXPECT_NE(error_of([&] { chase_command(c, o, l); }).find("--time-caps-h"), std::string::npos);
  c.time_caps_h = {1.0};
  c.keep_out_m = 5000.0;  // beyond the 1 km start: solve_chase's own check
  EXPECT_NE(error_of([&] { chase_command(c, o, l); }).find("keep_out_m"), std::string::npos);
  c.keep_out_m = 200.0;
  c.file = std::string(LOTUS_SOURCE_DIR) + "/studies/scenarios/no_such_file.toml";
  EXPECT_NE(error_of([&] { chase_command(c, o, l); }), "");
  std::filesystem::remove_all(out);
}

TEST(DeorbitCommand, BadOptionsNameTheOption) {
  const std::filesystem::path out = std::filesystem::path(LOTUS_BINARY_DIR) / "test_deorbit_command_out";
  std::ostringstream o, l;
  DeorbitCommandOptions d;
  d.file = kScenario;
  d.out_dir = out.string();
  d.rule_years = 10.0;
  EXPECT_NE(error_of([&] { deorbit_command(d, o, l); }).find("--rule"), std::string::npos);
  d.rule_years = 5.0;
  d.laws = {"bang-bang"};
  EXPECT_NE(error_of([&] { deorbit_command(d, o, l); }).find("--laws"), std::string::npos);
  d.laws = {};
  d.perigees_km = {900.0};  // above the debris's 668 km orbit
  EXPECT_NE(error_of([&] { deorbit_command(d, o, l); }).find("--perigees-km"), std::string::npos);
  std::filesystem::remove_all(out);
}
