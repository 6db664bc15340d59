# One test executable per component (tests/<layer>/test_<component>.cpp), run by CTest.
include(GoogleTest)
file(GLOB LOTUS_TEST_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/core/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/optim/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/studies/test_*.cpp)
foreach(src ${LOTUS_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(layer ${dir} NAME)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE lotus::${layer} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE LOTUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    LOTUS_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  # test_store_resume, test_resume_commands, test_progress and test_robustness_slice run the built
  # `lotus` (LOTUS_BINARY_DIR/studies/lotus).
  if(name STREQUAL "test_store_resume" OR name STREQUAL "test_resume_commands" OR name STREQUAL "test_progress"
     OR name STREQUAL "test_robustness_slice")
    add_dependencies(${name} lotus)
  endif()
endforeach()

# studies/store: the MPI and Slurm paths of `lotus sweep`, driven by scripts that compare with a
# one-process run byte for byte. `ctest -L mpi`, `ctest -L slurm` run them alone. The Slurm test
# starts (and stops) munged, slurmctld and slurmd itself, so it needs root and Debian's slurm-wlm
# and munge; the MPI test needs mpirun (found with MPI at configure time).
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  add_test(NAME store_mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/studies/store_mpi.sh $<TARGET_FILE:lotus>
    ${MPIEXEC_EXECUTABLE} ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/test_store_mpi)
  set_tests_properties(store_mpi PROPERTIES LABELS mpi TIMEOUT 300)
endif()
find_program(LOTUS_SLURMCTLD slurmctld PATHS /usr/sbin)
if(LOTUS_SLURMCTLD)
  add_test(NAME store_slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/studies/store_slurm.sh $<TARGET_FILE:lotus>
    ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/test_store_slurm)
  set_tests_properties(store_slurm PROPERTIES LABELS slurm TIMEOUT 400 RUN_SERIAL TRUE)
endif()

# studies/report_html: `lotus report` pages rendered by headless Chromium (Debian's chromium) and
# their DOM checked against the folders' files (tests/studies/report_chromium.py). It fails, never
# skips, when chromium is missing.
add_test(NAME report_chromium COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/studies/report_chromium.py
  $<TARGET_FILE:lotus> ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/test_report_chromium)
set_tests_properties(report_chromium PROPERTIES LABELS browser TIMEOUT 600)

# docs/tutorial_6u.md: its scenario pieces are the files, and its commands run and exit as it says
# (tests/studies/tutorial_6u.py; about 2 minutes: a run, a small pareto and a 3-case sweep).
add_test(NAME tutorial_6u COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/studies/tutorial_6u.py
  $<TARGET_FILE:lotus> ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/test_tutorial_6u)
set_tests_properties(tutorial_6u PROPERTIES LABELS docs TIMEOUT 600)

# cmake --install into a temporary prefix: the installed CLI and Python module run from a folder
# outside the source tree and find their data in the prefix (tests/studies/install_tree.sh).
add_test(NAME install_tree COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/studies/install_tree.sh ${PROJECT_BINARY_DIR}
  ${Python3_EXECUTABLE})
set_tests_properties(install_tree PROPERTIES LABELS install TIMEOUT 300)
