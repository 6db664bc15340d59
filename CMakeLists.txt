cmake_minimum_required(VERSION 3.25)
project(lotus VERSION 0.1.0 DESCRIPTION "Low-thrust trade studies" LANGUAGES CXX)

# Optimised by default: users run sweeps, not debuggers.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# x86-64-v3 = AVX2 + FMA + BMI2: runs on every x86-64 CPU with AVX2 (Haswell and later, all Zen).
set(LOTUS_ARCH "x86-64-v3" CACHE STRING "Value passed to -march (x86-64-v3 needs AVX2)")
# No -ffast-math anywhere: tests check results to the last digits their references give.
# -ffp-contract=off keeps scalar and SIMD lanes bit-for-bit the same (no FMA contraction in one and
# not the other).
add_compile_options(-march=${LOTUS_ARCH} -mtune=generic -ffp-contract=off -Wall -Wextra -Wno-psabi)
# Warnings as errors (CI sets it; OFF by default so that a newer compiler's new warning does not
# stop a user's build).
option(LOTUS_WERROR "Treat compiler warnings as errors (-Werror)" OFF)
if(LOTUS_WERROR)
  add_compile_options(-Werror)
  # GCC 12 at -O3 warns in its own headers where the code is right (measured on this tree with
  # -DLOTUS_WERROR=ON: -Wrestrict inside char_traits.h for "[" + s + "]" and m[k] = "1" on
  # std::string - GCC bug 105329 -, and -Wmaybe-uninitialized in ~vector() of an aggregate
  # initialised with {}): they stay warnings, every other warning is an error.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
     AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    add_compile_options(-Wno-error=restrict -Wno-error=maybe-uninitialized)
  endif()
endif()
# AddressSanitizer + UndefinedBehaviorSanitizer on every target (tests included): memory errors and
# undefined behaviour stop the program with a report (-fno-sanitize-recover=all: the first report
# ends it, so a test cannot pass past one). .ci/sanitize runs the tests under them.
option(LOTUS_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(LOTUS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer targets of the input readers (fuzz/README.md); clang only: every library is built
# with coverage instrumentation (-fsanitize=fuzzer-no-link), the targets link libFuzzer.
option(LOTUS_BUILD_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
if(LOTUS_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LOTUS_BUILD_FUZZ needs clang (cmake -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
# libcrypto (Debian libssl-dev): SHA-256 of inputs, data files and outputs (studies/output/sha256.hpp).
find_package(OpenSSL REQUIRED)
pkg_check_modules(NLOPT_CXX REQUIRED IMPORTED_TARGET nlopt_cxx>=2.7)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt>=3.11)

# Python: Debian's interpreter (it has matplotlib, numpy and pytest), not whichever python3 comes
# first on the PATH (a pyenv one may have none of them). It draws the figures of `lotus run` and
# runs the Python tests; with pybind11 and Python's development files it also builds the `lotus`
# module (python/README.md).
set(Python3_EXECUTABLE "/usr/bin/python3" CACHE FILEPATH "Python 3 for the figures, the bindings and their tests")
find_package(Python3 COMPONENTS Interpreter Development NumPy)
find_package(pybind11 CONFIG QUIET)
set(LOTUS_PYTHON_FOUND OFF)
if(Python3_Interpreter_FOUND AND Python3_Development_FOUND AND Python3_NumPy_FOUND AND pybind11_FOUND)
  set(LOTUS_PYTHON_FOUND ON)
endif()
option(LOTUS_BUILD_PYTHON "Build the Python module lotus (python/; needs pybind11-dev, python3-dev, python3-numpy)"
  ${LOTUS_PYTHON_FOUND})
if(LOTUS_BUILD_PYTHON)
  # The static libraries are linked into a shared module.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

add_subdirectory(core)
add_subdirectory(optim)
add_subdirectory(studies)

option(LOTUS_BUILD_TESTS "Build the tests" ON)
option(LOTUS_BUILD_BENCH "Build the benchmarks" ON)
if(LOTUS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(LOTUS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(LOTUS_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
if(LOTUS_BUILD_PYTHON)
  add_subdirectory(python)
endif()
