find_package(GTest REQUIRED)
include(GoogleTest)

# Core tests: everything but the learned methods. CI also runs these under the sanitizers.
file(GLOB TRUSSSEG_CORE_TESTS CONFIGURE_DEPENDS core/*.cpp)
add_executable(trussseg_tests ${TRUSSSEG_CORE_TESTS})
target_link_libraries(trussseg_tests PRIVATE trussseg_all trussseg_method nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(trussseg_tests PRIVATE
  TRUSSSEG_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TRUSSSEG_BINARY_DIR="${PROJECT_BINARY_DIR}")
gtest_discover_tests(trussseg_tests PROPERTIES LABELS core DISCOVERY_TIMEOUT 60)

# The segmenter core alone: a program that links trussseg::core and nothing else must build and
# segment (the CMake check at the top keeps file formats and parsers out of the core's link closure).
add_executable(trussseg_core_alone core_alone/segment_alone.cpp)
target_link_libraries(trussseg_core_alone PRIVATE trussseg::core)
add_test(NAME core.links_alone COMMAND trussseg_core_alone)
set_tests_properties(core.links_alone PROPERTIES LABELS core)

if(TRUSSSEG_HAVE_TORCH)
  file(GLOB TRUSSSEG_LEARN_TESTS CONFIGURE_DEPENDS learn/*.cpp)
  if(TRUSSSEG_LEARN_TESTS)
    add_executable(trussseg_learn_tests ${TRUSSSEG_LEARN_TESTS})
    target_link_libraries(trussseg_learn_tests PRIVATE trussseg_learn GTest::gtest GTest::gtest_main)
    target_compile_definitions(trussseg_learn_tests PRIVATE
      TRUSSSEG_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TRUSSSEG_BINARY_DIR="${PROJECT_BINARY_DIR}")
    gtest_discover_tests(trussseg_learn_tests PROPERTIES LABELS learn DISCOVERY_TIMEOUT 120)
  endif()
endif()

# Command-line tests (exit codes, messages, end-to-end runs): tests/cli/NAME.sh, run with the CLI's path.
# train.sh, train_distributed.sh, thresholds.sh, learn_overfit.sh and readme.sh (the README's quick start: a learned model, the Python
# module and the ROS programs) need the learned methods: they are learning tests (not in `-L core`),
# registered whenever they were asked for (TRUSSSEG_WITH_TORCH), and fail where libtorch was not found.
file(GLOB TRUSSSEG_CLI_TESTS CONFIGURE_DEPENDS cli/*.sh)
foreach(script ${TRUSSSEG_CLI_TESTS})
  get_filename_component(name ${script} NAME_WE)
  set(labels "core;cli")
  if(name STREQUAL "train" OR name STREQUAL "thresholds" OR name STREQUAL "readme" OR name STREQUAL "learn_overfit" OR
     name STREQUAL "train_distributed")
    if(NOT TRUSSSEG_WITH_TORCH)
      continue()
    endif()
    set(labels "learn;cli")
  endif()
  # The regression gate scores 180 simulated scans twice: a decision test, not a memory-safety one,
  # and ten times slower under the sanitizers than the rest of the core suite; not in `-L core`.
  if(name STREQUAL "regression")
    set(labels "cli;gate")
  endif()
  add_test(NAME cli.${name} COMMAND bash ${script} $<TARGET_FILE:trussseg> ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli.${name} PROPERTIES LABELS "${labels}")
endforeach()

# Tests against independent peers (Open3D, scikit-learn, libsdformat through Python): tests/peers/NAME.py.
# They use Debian's interpreter, where the Debian peer packages live.
find_program(TRUSSSEG_PEER_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
file(GLOB TRUSSSEG_PEER_TESTS CONFIGURE_DEPENDS peers/*.py)
foreach(script ${TRUSSSEG_PEER_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME peer.${name} COMMAND ${TRUSSSEG_PEER_PYTHON} ${script} $<TARGET_FILE:trussseg> ${PROJECT_SOURCE_DIR})
  set_tests_properties(peer.${name} PROPERTIES LABELS "peer")
endforeach()

# The Gazebo (SDFormat) export, checked by libsdformat itself: its own small binary, so that the
# core tests do not link sdformat. Required like every test dependency (libsdformat-dev): a
# missing one fails the configure instead of skipping the tests.
find_package(sdformat12 REQUIRED)
file(GLOB TRUSSSEG_SDF_TESTS CONFIGURE_DEPENDS sdf/*.cpp)
add_executable(trussseg_sdf_tests ${TRUSSSEG_SDF_TESTS})
target_link_libraries(trussseg_sdf_tests PRIVATE trussseg_all sdformat12::sdformat12 GTest::gtest GTest::gtest_main)
gtest_discover_tests(trussseg_sdf_tests PROPERTIES LABELS core DISCOVERY_TIMEOUT 60)

# No front end reaches into the CLI: no file outside apps/ includes one of its headers.
add_test(NAME core.no_cli_includes COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layout/no_cli_includes.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(core.no_cli_includes PROPERTIES LABELS core)

# The installed CMake package builds and runs a consumer outside the tree (find_package(trussseg CONFIG)).
add_test(NAME install.find_package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/run.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install.find_package PROPERTIES LABELS "install" TIMEOUT 300)
# The Debian package (cpack -G DEB), unpacked into a scratch root, runs.
add_test(NAME install.deb COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/deb.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install.deb PROPERTIES LABELS "install" TIMEOUT 600)
# install.pip (pip install of build/python into a fresh virtual environment) is registered in
# python/CMakeLists.txt, where the interpreter the module is built for is known.
