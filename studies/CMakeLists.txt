# lotus::studies: scenarios, mission sequences, writers and the `lotus` command line.
file(GLOB_RECURSE LOTUS_STUDIES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER LOTUS_STUDIES_SOURCES EXCLUDE REGEX ".*/cli/main\\.cpp$")
# The MPI distributor goes into the `lotus` executable only (below), so the library and the tests
# never link MPI.
list(FILTER LOTUS_STUDIES_SOURCES EXCLUDE REGEX ".*/store/mpi_distributor\\.cpp$")
add_library(lotus_studies STATIC ${LOTUS_STUDIES_SOURCES})
add_library(lotus::studies ALIAS lotus_studies)
target_link_libraries(lotus_studies PUBLIC lotus::core lotus::optim fmt::fmt nlohmann_json::nlohmann_json
  tomlplusplus::tomlplusplus TBB::tbb OpenSSL::Crypto)

# The results store (studies/store/results_store.hpp): SQLite in WAL mode (Debian libsqlite3-dev).
find_package(SQLite3 REQUIRED)
target_link_libraries(lotus_studies PUBLIC SQLite::SQLite3)

# Build provenance for manifest.json (studies/output/build_info.hpp): git hash and dirty state read
# at every build by studies/output/build_info.cmake; compiler and flags as configured.
string(TOUPPER "${CMAKE_BUILD_TYPE}" LOTUS_BUILD_TYPE_UPPER)
get_directory_property(LOTUS_DIR_OPTIONS DIRECTORY ${PROJECT_SOURCE_DIR} COMPILE_OPTIONS)
list(JOIN LOTUS_DIR_OPTIONS " " LOTUS_DIR_OPTIONS)
set(LOTUS_BUILD_INFO_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/lotus_build_info.cpp)
add_custom_target(lotus_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${LOTUS_BUILD_INFO_CPP}
    "-DCOMPILER=${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
    "-DFLAGS=${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${LOTUS_BUILD_TYPE_UPPER}} ${LOTUS_DIR_OPTIONS}"
    -DBUILD_TYPE=${CMAKE_BUILD_TYPE} -P ${CMAKE_CURRENT_SOURCE_DIR}/output/build_info.cmake
  BYPRODUCTS ${LOTUS_BUILD_INFO_CPP} VERBATIM)
target_sources(lotus_studies PRIVATE ${LOTUS_BUILD_INFO_CPP})
add_dependencies(lotus_studies lotus_build_info)

# Where the data files are (overridable at run time with $LOTUS_DATA_DIR).
target_compile_definitions(lotus_studies PRIVATE LOTUS_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
# The plot step of `lotus run`, `pareto` and `gto-geo-front` (studies/report/plot_step.hpp): the
# interpreter found at configure time (overridable at run time with $LOTUS_PYTHON) and the scripts'
# folder (overridable with $LOTUS_SCRIPTS_DIR). On that one file, so a new interpreter rebuilds one.
set_source_files_properties(report/plot_step.cpp PROPERTIES COMPILE_DEFINITIONS
  "LOTUS_PYTHON_EXECUTABLE=\"${Python3_EXECUTABLE}\";LOTUS_SCRIPTS_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}\"")

add_executable(lotus cli/main.cpp)
target_link_libraries(lotus PRIVATE lotus::studies CLI11::CLI11)
# dladdr (studies/install/install_paths.cpp): where the running program or module was loaded from.
target_link_libraries(lotus_studies PUBLIC ${CMAKE_DL_LIBS})

# `cmake --install BUILD --prefix P`: the command line in P/bin, the data files in
# P/share/lotus/data and the plot scripts in P/share/lotus/studies, where an installed lotus looks
# for them (studies/install/install_paths.hpp; $LOTUS_DATA_DIR and $LOTUS_SCRIPTS_DIR still
# override). tests/studies/install_tree.sh checks an installation in a temporary prefix.
install(TARGETS lotus RUNTIME DESTINATION bin)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/ DESTINATION share/lotus/data)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION share/lotus/studies FILES_MATCHING PATTERN "*.py")
# `lotus sweep --mpi` (studies/store/mpi_distributor.cpp) when Open MPI (or another MPI) is found;
# without it the option says that this build has no MPI. Optional so that a machine without MPI
# still builds every other command.
# (The CXX component: the project enables no C language; only MPI's C API is called, without the
# deprecated C++ bindings.)
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  target_sources(lotus PRIVATE store/mpi_distributor.cpp)
  target_link_libraries(lotus PRIVATE MPI::MPI_CXX)
  target_compile_definitions(lotus PRIVATE LOTUS_WITH_MPI=1 OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
endif()
