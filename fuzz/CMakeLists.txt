# libFuzzer targets (fuzz/README.md): each reads one input file's text the way lotus does and
# must end in a value or a lotus::InputError, never a crash, a sanitizer report or another
# exception. Built with -DLOTUS_BUILD_FUZZ=ON (clang; with -DLOTUS_SANITIZE=ON for ASan + UBSan).
foreach(name fuzz_scenario fuzz_batch fuzz_sweep)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE lotus::studies)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
