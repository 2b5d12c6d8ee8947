# The ROS 1 adapters: trussseg_node (segments a PointCloud2 topic) and trussseg_bag (writes labelled
# scans as a rosbag), from Debian's ROS Noetic core packages, without catkin: roscpp and
# sensor_msgs through their pkg-config files; rosbag_storage by hand, because its CMake and
# pkg-config files require pluginlib's, which Debian ships for ament (ROS 2) only: rosbag/bag.h
# includes that pluginlib's header, which includes class_loader's, rcutils', rcpputils' and
# ament_index_cpp's, each under a directory of its own name in /usr/include.
if(NOT DEFINED TRUSSSEG_NOT_FOR_SEGMENTING)  # configured on its own: a catkin package (catkin.cmake)
  cmake_minimum_required(VERSION 3.16)
  project(trussseg LANGUAGES CXX)
  include(${CMAKE_CURRENT_SOURCE_DIR}/catkin.cmake)
  return()
endif()
if(TRUSSSEG_SANITIZE)  # the sanitizer build of scripts/test.sh runs the core tests only
  return()
endif()
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(TRUSSSEG_ROSCPP QUIET IMPORTED_TARGET roscpp sensor_msgs visualization_msgs)
  pkg_check_modules(TRUSSSEG_ROSLIB QUIET IMPORTED_TARGET roslib)  # ros::package, for the node's paths
endif()
find_path(TRUSSSEG_ROSBAG_INCLUDE_DIR rosbag/bag.h)
set(TRUSSSEG_ROSBAG_INCLUDE_DIRS ${TRUSSSEG_ROSBAG_INCLUDE_DIR})
foreach(header pluginlib/class_loader.hpp class_loader/multi_library_class_loader.hpp rcutils/logging_macros.h
               rcpputils/shared_library.hpp ament_index_cpp/get_package_prefix.hpp)
  string(REGEX REPLACE "/.*" "" dir ${header})
  find_path(TRUSSSEG_ROSBAG_${dir}_INCLUDE_DIR ${header} PATH_SUFFIXES ${dir})
  if(NOT TRUSSSEG_ROSBAG_${dir}_INCLUDE_DIR)
    set(TRUSSSEG_ROSBAG_INCLUDE_DIR NOTFOUND)
  endif()
  list(APPEND TRUSSSEG_ROSBAG_INCLUDE_DIRS ${TRUSSSEG_ROSBAG_${dir}_INCLUDE_DIR})
endforeach()
find_library(TRUSSSEG_ROSBAG_LIBRARY rosbag_storage)
find_library(TRUSSSEG_CLASS_LOADER_LIBRARY class_loader)      # rosbag::Bag's pluginlib member
find_library(TRUSSSEG_CONSOLE_BRIDGE_LIBRARY console_bridge)
find_program(TRUSSSEG_ROSCORE roscore)
find_program(TRUSSSEG_ROS_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)  # Debian's, where rospy lives

set(TRUSSSEG_HAVE_ROS OFF)
if(TRUSSSEG_ROSCPP_FOUND AND TRUSSSEG_ROSLIB_FOUND AND TRUSSSEG_ROSBAG_INCLUDE_DIR AND TRUSSSEG_ROSBAG_LIBRARY AND TRUSSSEG_CLASS_LOADER_LIBRARY
   AND TRUSSSEG_CONSOLE_BRIDGE_LIBRARY)
  set(TRUSSSEG_HAVE_ROS ON)
else()
  message(WARNING "ROS 1 (libroscpp-dev, libroslib-dev, libsensor-msgs-dev, libvisualization-msgs-dev, librosbag-storage-dev) not found: building without "
                  "trussseg_node and trussseg_bag (scripts/install-deps.sh installs them)")
endif()

if(TRUSSSEG_HAVE_ROS)
  add_library(trussseg_ros STATIC cloud_conversion.cpp face_markers.cpp)
  target_link_libraries(trussseg_ros PUBLIC trussseg_core PkgConfig::TRUSSSEG_ROSCPP)
  target_include_directories(trussseg_ros PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  # ROS_DEBUG & co. log under ros.trussseg (rosconsole's name for this "package").
  target_compile_definitions(trussseg_ros PUBLIC ROS_PACKAGE_NAME="trussseg")

  add_executable(trussseg_node trussseg_node.cpp)
  # The method library and the cloud checks (io): no simulator, renderer or command-line parser.
  target_link_libraries(trussseg_node PRIVATE trussseg_ros trussseg_method trussseg_io PkgConfig::TRUSSSEG_ROSLIB)
  target_link_options(trussseg_node PRIVATE LINKER:--as-needed)
  trussseg_forbid_links(trussseg_node ${TRUSSSEG_NOT_FOR_SEGMENTING})
  # A command-line program (apps/trussseg_bag) with the CLI's conventions (apps/common) and rosbag.
  add_executable(trussseg_bag ${PROJECT_SOURCE_DIR}/apps/trussseg_bag/trussseg_bag.cpp)
  target_include_directories(trussseg_bag SYSTEM PRIVATE ${TRUSSSEG_ROSBAG_INCLUDE_DIRS})
  target_include_directories(trussseg_bag PRIVATE ${PROJECT_SOURCE_DIR}/apps/common)
  target_link_libraries(trussseg_bag PRIVATE trussseg_ros trussseg_all CLI11::CLI11 ${TRUSSSEG_ROSBAG_LIBRARY}
    ${TRUSSSEG_CLASS_LOADER_LIBRARY} ${TRUSSSEG_CONSOLE_BRIDGE_LIBRARY})
  # Next to `trussseg`, so that the learned methods find the same plugin.
  set_target_properties(trussseg_node trussseg_bag PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  if(TARGET trussseg_learn_plugin)
    add_dependencies(trussseg_node trussseg_learn_plugin)
  endif()

  # A package `trussseg` for roslaunch and rosrun without catkin: build/ros/ looks like a catkin
  # devel space (the .catkin marker, lib/trussseg/ with the executables, share/trussseg/ with the
  # package manifest, launch and config files); build/ros/setup.sh puts it on the ROS paths.
  set(ws ${CMAKE_BINARY_DIR}/ros)
  file(MAKE_DIRECTORY ${ws}/lib/trussseg ${ws}/share/trussseg)
  file(TOUCH ${ws}/.catkin)
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/package.xml ${ws}/share/trussseg/package.xml SYMBOLIC)
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/launch ${ws}/share/trussseg/launch SYMBOLIC)
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/config ${ws}/share/trussseg/config SYMBOLIC)
  # The shipped models and analytical configs, for a relative ~model or ~config (models/pointnet2-vnc).
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/models ${ws}/share/trussseg/models SYMBOLIC)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/configs ${ws}/share/trussseg/configs SYMBOLIC)
  file(CREATE_LINK ${CMAKE_BINARY_DIR}/trussseg_node ${ws}/lib/trussseg/trussseg_node SYMBOLIC)
  file(WRITE ${ws}/setup.sh
    "# Source this file to run trussseg_node with rosrun / roslaunch (package `trussseg`).\n"
    "export ROS_PACKAGE_PATH=\"${ws}/share\${ROS_PACKAGE_PATH:+:\$ROS_PACKAGE_PATH}\"\n"
    "export CMAKE_PREFIX_PATH=\"${ws}\${CMAKE_PREFIX_PATH:+:\$CMAKE_PREFIX_PATH}\"\n")

  if(TRUSSSEG_BUILD_BENCH)
    add_executable(bench_node_overhead bench_node_overhead.cpp)
    target_link_libraries(bench_node_overhead PRIVATE trussseg_ros trussseg_method trussseg_all)
    add_executable(bench_node_client bench_node_client.cpp)  # the client of bench_node.py
    target_link_libraries(bench_node_client PRIVATE trussseg_ros trussseg_all)
    set_target_properties(bench_node_overhead bench_node_client PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  endif()
endif()

# Tests: against a real roscore (node.py) and python3-rosbag (bag.py). Without ROS the suite gets
# one test that fails and says what is missing: a missing dependency never passes as a skip.
if(TRUSSSEG_BUILD_TESTS)
  if(TRUSSSEG_HAVE_ROS AND TRUSSSEG_ROSCORE AND TRUSSSEG_ROS_PYTHON)
    foreach(name node bag)
      add_test(NAME ros.${name} COMMAND ${TRUSSSEG_ROS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/${name}.py
        ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
      set_tests_properties(ros.${name} PROPERTIES LABELS "ros" TIMEOUT 120)
    endforeach()
    # ros/ as a catkin package, built by catkin_make against the installed library (catkin.cmake).
    add_test(NAME ros.catkin_workspace COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/catkin.sh ${CMAKE_BINARY_DIR}
      ${PROJECT_SOURCE_DIR})
    set_tests_properties(ros.catkin_workspace PROPERTIES LABELS "ros" TIMEOUT 600)
    if(TARGET trussseg_learn_plugin)  # the learned method through the CLI's plugin, as `segment` runs it
      add_test(NAME ros.node_learned COMMAND ${TRUSSSEG_ROS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/node.py
        ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} --method learned --model ${PROJECT_SOURCE_DIR}/models/pointnet-vnc --votes 1)
      set_tests_properties(ros.node_learned PROPERTIES LABELS "ros;learn" TIMEOUT 180)
    endif()
  else()
    add_test(NAME ros.missing COMMAND sh -c
      "echo 'ROS 1 not found (ros-core, libroscpp-dev, libroslib-dev, libsensor-msgs-dev, librosbag-storage-dev): run scripts/install-deps.sh'; exit 1")
    set_tests_properties(ros.missing PROPERTIES LABELS "ros")
  endif()
endif()
