# libFuzzer targets (configure with CC=clang-14 CXX=clang++-14 -DTRUSSSEG_BUILD_FUZZ=ON; fuzz/run.sh does it).
# The parser's sources are compiled here a second time with coverage instrumentation and the
# sanitizers, so the fuzz build needs none of the heavy parts of the core library.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "TRUSSSEG_BUILD_FUZZ needs clang (e.g. CC=clang-14 CXX=clang++-14)")
endif()

set(TRUSSSEG_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -g -O1)
add_library(trussseg_pcd_fuzzable STATIC
  ${PROJECT_SOURCE_DIR}/src/core/point_cloud.cpp
  ${PROJECT_SOURCE_DIR}/src/io/atomic_file.cpp
  ${PROJECT_SOURCE_DIR}/src/io/pcd_reader.cpp
  ${PROJECT_SOURCE_DIR}/src/io/read_file.cpp
  ${PROJECT_SOURCE_DIR}/src/io/pcd_writer.cpp)
target_include_directories(trussseg_pcd_fuzzable PUBLIC ${PROJECT_SOURCE_DIR}/include ${PROJECT_BINARY_DIR}/include)
target_include_directories(trussseg_pcd_fuzzable PRIVATE ${LZF_INCLUDE_DIR})
target_link_libraries(trussseg_pcd_fuzzable PUBLIC Eigen3::Eigen ${LZF_LIBRARY})
target_compile_options(trussseg_pcd_fuzzable PRIVATE ${TRUSSSEG_FUZZ_FLAGS})

add_executable(fuzz_pcd fuzz_pcd.cpp)
target_link_libraries(fuzz_pcd PRIVATE trussseg_pcd_fuzzable)
target_compile_options(fuzz_pcd PRIVATE ${TRUSSSEG_FUZZ_FLAGS})
target_link_options(fuzz_pcd PRIVATE -fsanitize=fuzzer,address,undefined)
set_target_properties(fuzz_pcd PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)

# The analytical segmenter on structured clouds, and the YAML config parsers: the segmentation and
# config sources (with what scene parsing validates against) compiled again with the fuzz flags;
# no ray casting, no PNG, no learning.
file(GLOB TRUSSSEG_FUZZ_SEG_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/seg/*.cpp)
add_library(trussseg_seg_fuzzable STATIC ${TRUSSSEG_FUZZ_SEG_SOURCES}
  ${PROJECT_SOURCE_DIR}/src/core/coordinates.cpp
  ${PROJECT_SOURCE_DIR}/src/config/yaml_keys.cpp
  ${PROJECT_SOURCE_DIR}/src/config/analytical_config_yaml.cpp
  ${PROJECT_SOURCE_DIR}/src/io/read_file.cpp
  ${PROJECT_SOURCE_DIR}/src/sim/scene_spec.cpp
  ${PROJECT_SOURCE_DIR}/src/sim/sensor.cpp
  ${PROJECT_SOURCE_DIR}/src/sim/bar.cpp
  ${PROJECT_SOURCE_DIR}/src/sim/truss.cpp
  ${PROJECT_SOURCE_DIR}/src/sim/truss_family.cpp
  ${PROJECT_SOURCE_DIR}/src/sim/terrain.cpp
  ${PROJECT_SOURCE_DIR}/src/sim/trees.cpp
  ${PROJECT_SOURCE_DIR}/src/sim/random_bars.cpp
  ${PROJECT_SOURCE_DIR}/src/sim/mesh.cpp
  ${PROJECT_BINARY_DIR}/src/sim/scene_presets.cpp)
target_include_directories(trussseg_seg_fuzzable PUBLIC ${PROJECT_SOURCE_DIR}/include ${PROJECT_BINARY_DIR}/include)
target_link_libraries(trussseg_seg_fuzzable PUBLIC Eigen3::Eigen TBB::tbb yaml-cpp nlohmann_json::nlohmann_json
  PRIVATE nanoflann::nanoflann)
target_compile_options(trussseg_seg_fuzzable PRIVATE ${TRUSSSEG_FUZZ_FLAGS})

foreach(target fuzz_analytical fuzz_config)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE trussseg_seg_fuzzable)
  target_compile_options(${target} PRIVATE ${TRUSSSEG_FUZZ_FLAGS})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endforeach()

# The model descriptions (model.json, run.json): the architecture parser, which needs no libtorch
# (src/learn/model_spec.cpp), with the feature names and serialization orders it validates against.
add_executable(fuzz_model fuzz_model.cpp
  ${PROJECT_SOURCE_DIR}/src/learn/model_spec.cpp
  ${PROJECT_SOURCE_DIR}/src/learn/features.cpp
  ${PROJECT_SOURCE_DIR}/src/learn/ptv3/serialization.cpp)
target_link_libraries(fuzz_model PRIVATE trussseg_seg_fuzzable trussseg_pcd_fuzzable)
target_compile_options(fuzz_model PRIVATE ${TRUSSSEG_FUZZ_FLAGS})
target_link_options(fuzz_model PRIVATE -fsanitize=fuzzer,address,undefined)
set_target_properties(fuzz_model PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)

# sensor_msgs/PointCloud2 conversion of the ROS node (ros/cloud_conversion.cpp), where ROS 1's
# message headers are installed.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(TRUSSSEG_FUZZ_ROS QUIET IMPORTED_TARGET roscpp sensor_msgs)
endif()
if(TRUSSSEG_FUZZ_ROS_FOUND)
  add_executable(fuzz_cloud2 fuzz_cloud2.cpp ${PROJECT_SOURCE_DIR}/ros/cloud_conversion.cpp)
  target_include_directories(fuzz_cloud2 PRIVATE ${PROJECT_SOURCE_DIR}/ros)
  target_link_libraries(fuzz_cloud2 PRIVATE trussseg_pcd_fuzzable PkgConfig::TRUSSSEG_FUZZ_ROS)
  target_compile_options(fuzz_cloud2 PRIVATE ${TRUSSSEG_FUZZ_FLAGS})
  target_link_options(fuzz_cloud2 PRIVATE -fsanitize=fuzzer,address,undefined)
  set_target_properties(fuzz_cloud2 PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endif()
