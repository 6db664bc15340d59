# The Python module `lotus` (pybind11): a package python/lotus/ whose compiled part is
# lotus/_lotus*.so. Everything lands in <build>/python, so that
#     PYTHONPATH=<build>/python python3 -c "import lotus"
# works from the build tree; the tests (pytest) run through ctest with that PYTHONPATH.
pybind11_add_module(lotus_python MODULE NO_EXTRAS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/module.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/bind_elements.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/bind_batch.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/bind_commands.cpp)
target_link_libraries(lotus_python PRIVATE lotus::studies)
target_include_directories(lotus_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
set_target_properties(lotus_python PROPERTIES OUTPUT_NAME _lotus
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/lotus)

# The pure-Python part and the type stubs, copied next to the compiled module.
file(GLOB LOTUS_PY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lotus/*.py ${CMAKE_CURRENT_SOURCE_DIR}/lotus/*.pyi
  ${CMAKE_CURRENT_SOURCE_DIR}/lotus/py.typed)
foreach(f ${LOTUS_PY_FILES})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${CMAKE_CURRENT_BINARY_DIR}/lotus/${name} COPYONLY)
endforeach()

# `cmake --install BUILD --prefix P`: the package in P/<LOTUS_PYTHON_INSTALL_DIR>/lotus, relative to
# the prefix (Debian's layout: /usr/lib/python3/dist-packages is on Debian's python3 path; for
# another prefix, PYTHONPATH=P/lib/python3/dist-packages). The module finds its data files in
# P/share/lotus/data (studies/install/install_paths.hpp).
set(LOTUS_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
  "Where cmake --install puts the Python package lotus, relative to the install prefix")
install(TARGETS lotus_python LIBRARY DESTINATION ${LOTUS_PYTHON_INSTALL_DIR}/lotus)
install(FILES ${LOTUS_PY_FILES} DESTINATION ${LOTUS_PYTHON_INSTALL_DIR}/lotus)

if(LOTUS_BUILD_TESTS)
  add_test(NAME python_tests
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_tests PROPERTIES TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};LOTUS_BIN=$<TARGET_FILE:lotus>;LOTUS_SOURCE_DIR=${PROJECT_SOURCE_DIR};LOTUS_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/test_output")
endif()
