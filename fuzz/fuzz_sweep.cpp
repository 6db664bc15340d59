// libFuzzer target: the sweep-file reader (parse_sweep_file, studies/sweep/sweep_command.hpp) on
// arbitrary bytes. Any input must give a SweepFile or a lotus::InputError; anything else (a crash,
// a sanitizer report, another exception type escaping) is a finding. The scenario the file names
// is not read (the scenario reader has its own target, fuzz_scenario).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/errors/input_error.hpp"
#include "studies/sweep/sweep_command.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)lotus::studies::parse_sweep_file(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.toml");
  } catch (const lotus::InputError&) {
  }
  return 0;
}
