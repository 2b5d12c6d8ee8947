cmake_minimum_required(VERSION 3.25)
project(trussseg VERSION 0.1.0 DESCRIPTION "Segmentation of lattice structures in 3D LiDAR scans" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TRUSSSEG_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TRUSSSEG_WITH_TORCH "Build the learned methods (libtorch)" ON)
option(TRUSSSEG_BUILD_TESTS "Build the tests" ON)
option(TRUSSSEG_BUILD_BENCH "Build the benchmarks" ON)
option(TRUSSSEG_BUILD_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

add_compile_options(-Wall -Wextra)
if(TRUSSSEG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(embree 3 REQUIRED)
find_package(nanoflann REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PNG REQUIRED)
find_path(LZF_INCLUDE_DIR lzf.h PATH_SUFFIXES liblzf REQUIRED)
find_library(LZF_LIBRARY lzf REQUIRED)

# ---------------------------------------------------------------- libraries, one per room
# New files in a room's folders are picked up without editing these lists.
#  trussseg_core   (trussseg::core)   point types, segmentation, faces and the face map, metrics:
#                                     Eigen, nanoflann, TBB only.
#                                     What a Python module or a ROS node links to segment.
#  trussseg_io     (trussseg::io)     PCD, PLY and PNG files, atomic writes (liblzf, libpng)
#  trussseg_config (trussseg::config) the analytical config as YAML, strict YAML key checks (yaml-cpp)
#  trussseg_sim    (trussseg::sim)    trusses, scenes, Embree LiDAR simulator, datasets (yaml-cpp, JSON)
#  trussseg_eval   (trussseg::eval)   rendering and evaluation reports (JSON)
#  trussseg_learn  (trussseg::learn)  learned methods (libtorch), below
#  trussseg::all                      every room but learn: the CLI, tests and benchmarks
file(GLOB_RECURSE TRUSSSEG_CORE_SOURCES CONFIGURE_DEPENDS src/core/*.cpp src/seg/*.cpp src/faces/*.cpp src/map/*.cpp)
list(APPEND TRUSSSEG_CORE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/eval/metrics.cpp)
file(GLOB_RECURSE TRUSSSEG_IO_SOURCES CONFIGURE_DEPENDS src/io/*.cpp)
file(GLOB_RECURSE TRUSSSEG_CONFIG_SOURCES CONFIGURE_DEPENDS src/config/*.cpp)
file(GLOB_RECURSE TRUSSSEG_SIM_SOURCES CONFIGURE_DEPENDS src/sim/*.cpp)
file(GLOB_RECURSE TRUSSSEG_EVAL_SOURCES CONFIGURE_DEPENDS src/eval/*.cpp)
list(REMOVE_ITEM TRUSSSEG_EVAL_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/eval/metrics.cpp)
set(TRUSSSEG_ROOMS trussseg_core trussseg_io trussseg_config trussseg_sim trussseg_eval)
add_library(trussseg_core ${TRUSSSEG_CORE_SOURCES})
add_library(trussseg_io ${TRUSSSEG_IO_SOURCES})
add_library(trussseg_config ${TRUSSSEG_CONFIG_SOURCES})
add_library(trussseg_sim ${TRUSSSEG_SIM_SOURCES})
add_library(trussseg_eval ${TRUSSSEG_EVAL_SOURCES})
foreach(room core io config sim eval)
  add_library(trussseg::${room} ALIAS trussseg_${room})
endforeach()
target_include_directories(trussseg_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)
target_link_libraries(trussseg_core PUBLIC Eigen3::Eigen TBB::tbb PRIVATE nanoflann::nanoflann)
target_include_directories(trussseg_io PRIVATE ${LZF_INCLUDE_DIR})
target_link_libraries(trussseg_io PUBLIC trussseg_core PRIVATE PNG::PNG ${LZF_LIBRARY} nlohmann_json::nlohmann_json)
target_link_libraries(trussseg_config PUBLIC trussseg_core PRIVATE trussseg_io yaml-cpp)
target_link_libraries(trussseg_sim PUBLIC trussseg_core trussseg_io PRIVATE trussseg_config embree yaml-cpp nlohmann_json::nlohmann_json)
target_link_libraries(trussseg_eval PUBLIC trussseg_core trussseg_io nlohmann_json::nlohmann_json)
add_library(trussseg_all INTERFACE)
add_library(trussseg::all ALIAS trussseg_all)
target_link_libraries(trussseg_all INTERFACE ${TRUSSSEG_ROOMS})
# The core neither reads errno after a math call nor traps floating-point exceptions. Without these
# two flags GCC keeps sqrt and division out of SIMD loops (it must call libm to set errno, and may
# not compute a lane's division that the scalar code would have skipped), e.g. the block
# eigen-solver of the normals. Neither changes a result: rounding stays IEEE (no -ffast-math).
foreach(room ${TRUSSSEG_ROOMS})
  target_compile_options(${room} PRIVATE -fno-math-errno -fno-trapping-math)
endforeach()
# AVX-512F has fused multiply-adds, which GCC would use for a * b + c in the core's AVX-512 clones
# (src/seg/vector_clones.hpp), rounding differently from the baseline; the baseline ISA has none,
# so for it the flag changes nothing.
target_compile_options(trussseg_core PRIVATE -ffp-contract=off)
# GCC's unroll-and-jam fuses the candidates' loops over the lanes of the window kNN's selection
# two by two into one loop that it then leaves scalar.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(src/seg/window_nearest.cpp PROPERTIES COMPILE_OPTIONS -fno-loop-unroll-and-jam)
endif()

# The core is the segmenter alone: no file formats, no parsers, no ray caster anywhere in what it
# links (tests/core_alone also links a program against it alone and runs it).
function(trussseg_link_closure target out)
  set(seen "")
  set(todo ${target})
  while(todo)
    list(POP_FRONT todo t)
    if(t IN_LIST seen)
      continue()
    endif()
    list(APPEND seen ${t})
    if(TARGET ${t})
      get_target_property(aliased ${t} ALIASED_TARGET)
      if(aliased)
        list(APPEND todo ${aliased})
        continue()
      endif()
      get_target_property(type ${t} TYPE)
      get_target_property(deps ${t} INTERFACE_LINK_LIBRARIES)
      if(NOT type STREQUAL "INTERFACE_LIBRARY")
        get_target_property(private ${t} LINK_LIBRARIES)
        list(APPEND deps ${private})
      endif()
      foreach(d ${deps})
        if(d AND NOT d MATCHES "-NOTFOUND$")
          string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" d "${d}")
          list(APPEND todo ${d})
        endif()
      endforeach()
    endif()
  endwhile()
  set(${out} ${seen} PARENT_SCOPE)
endfunction()
# Fails the configure when `target`'s link closure holds one of the libraries after it: what a
# front end must not load to segment (the simulator, the renderer, the command-line parser).
set(TRUSSSEG_NOT_FOR_SEGMENTING trussseg_sim trussseg_eval embree CLI11::CLI11 trussseg_all trussseg_methods)
function(trussseg_forbid_links target)
  trussseg_link_closure(${target} closure)
  foreach(forbidden ${ARGN})
    if(forbidden IN_LIST closure)
      message(FATAL_ERROR "${target} links ${forbidden}: segmenting needs no simulator, renderer or CLI")
    endif()
  endforeach()
endfunction()
trussseg_link_closure(trussseg_core TRUSSSEG_CORE_CLOSURE)
foreach(forbidden yaml-cpp nlohmann_json::nlohmann_json PNG::PNG embree ${LZF_LIBRARY} trussseg_io trussseg_config
        trussseg_sim trussseg_eval)
  if(forbidden IN_LIST TRUSSSEG_CORE_CLOSURE)
    message(FATAL_ERROR "trussseg_core links ${forbidden}: the core must stay free of I/O and parsing")
  endif()
endforeach()

configure_file(include/trussseg/version.hpp.in include/trussseg/version.hpp @ONLY)
# Scene presets: the text of configs/scenes/*.yaml compiled into the simulator library, so that
# `--scene NAME` works from any directory; editing a preset file re-runs this step.
file(GLOB TRUSSSEG_SCENE_PRESETS CONFIGURE_DEPENDS configs/scenes/*.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${TRUSSSEG_SCENE_PRESETS})
set(TRUSSSEG_PRESET_ENTRIES "")
foreach(preset ${TRUSSSEG_SCENE_PRESETS})
  get_filename_component(name ${preset} NAME_WE)
  file(READ ${preset} text)
  string(APPEND TRUSSSEG_PRESET_ENTRIES "      {\"${name}\", R\"trussseg_yaml(${text})trussseg_yaml\"},\n")
endforeach()
configure_file(src/sim/scene_presets.cpp.in src/sim/scene_presets.cpp @ONLY)
target_sources(trussseg_sim PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/src/sim/scene_presets.cpp)

# ---------------------------------------------------------------- learning library
set(TRUSSSEG_HAVE_TORCH OFF)
if(TRUSSSEG_WITH_TORCH)
  find_package(Torch QUIET)
  if(Torch_FOUND)
    set(TRUSSSEG_HAVE_TORCH ON)
  else()
    message(WARNING "libtorch not found: building without the learned methods")
  endif()
endif()
if(TRUSSSEG_HAVE_TORCH)
  file(GLOB_RECURSE TRUSSSEG_LEARN_SOURCES CONFIGURE_DEPENDS src/learn/*.cpp)
  add_library(trussseg_learn ${TRUSSSEG_LEARN_SOURCES})
  add_library(trussseg::learn ALIAS trussseg_learn)
  # Both go into the CLI's learned-methods plugin (a shared module, below), hence position-
  # independent; without semantic interposition the compiler still inlines and calls the core's
  # functions directly.
  set_target_properties(${TRUSSSEG_ROOMS} trussseg_learn PROPERTIES POSITION_INDEPENDENT_CODE ON)
  foreach(room ${TRUSSSEG_ROOMS})
    target_compile_options(${room} PRIVATE -fno-semantic-interposition)
  endforeach()
  target_link_libraries(trussseg_learn PUBLIC trussseg_all nlohmann_json::nlohmann_json ${TORCH_LIBRARIES})
  # Data-parallel training (src/learn/distributed.cpp) uses libtorch's c10d Gloo process group, whose
  # headers need Gloo's (libgloo-dev) and USE_C10D_GLOO; the code itself is in libtorch_cpu.
  find_path(TRUSSSEG_GLOO_INCLUDE_DIR gloo/allreduce.h)
  if(NOT TRUSSSEG_GLOO_INCLUDE_DIR)
    message(FATAL_ERROR "gloo/allreduce.h not found: install libgloo-dev (scripts/install-deps.sh), or configure with -DTRUSSSEG_WITH_TORCH=OFF")
  endif()
  set_source_files_properties(src/learn/distributed.cpp PROPERTIES COMPILE_DEFINITIONS USE_C10D_GLOO)
  # libtorch's headers are not warning-clean; keep our own warnings visible.
  target_include_directories(trussseg_learn SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
endif()

# ---------------------------------------------------------------- command-line tool
# The plugin's loader, shared by every front end (CLI, ROS node, Python module): each passes where
# its build put the plugin.
add_library(trussseg_plugin_loader STATIC src/plugin/learn_plugin.cpp)
target_link_libraries(trussseg_plugin_loader PUBLIC trussseg_core ${CMAKE_DL_LIBS})
# One segmenter from one MethodSpec (src/method, trussseg::method): what every front end (the CLI,
# the ROS node, the bag tool, the Python module) links to segment. Core, config and the plugin's
# loader only: no simulator, renderer or command-line parser (checked below).
file(GLOB TRUSSSEG_METHOD_LIB_SOURCES CONFIGURE_DEPENDS src/method/*.cpp)
add_library(trussseg_method STATIC ${TRUSSSEG_METHOD_LIB_SOURCES})
add_library(trussseg::method ALIAS trussseg_method)
target_link_libraries(trussseg_method PUBLIC trussseg_core trussseg_plugin_loader PRIVATE trussseg_config)
trussseg_forbid_links(trussseg_method ${TRUSSSEG_NOT_FOR_SEGMENTING})
# The CLI's method options (methods.cpp: CLI11 flags into a MethodSpec) and where its plugin lies.
set(TRUSSSEG_METHOD_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/apps/trussseg/methods.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/apps/trussseg/learn_plugin.cpp)
add_library(trussseg_methods STATIC ${TRUSSSEG_METHOD_SOURCES})
target_link_libraries(trussseg_methods PUBLIC trussseg_all trussseg_method yaml-cpp nlohmann_json::nlohmann_json CLI11::CLI11)
target_include_directories(trussseg_methods PUBLIC apps/trussseg apps/common)
file(GLOB TRUSSSEG_APP_SOURCES CONFIGURE_DEPENDS apps/trussseg/*.cpp)
list(REMOVE_ITEM TRUSSSEG_APP_SOURCES ${TRUSSSEG_METHOD_SOURCES})
# The learned methods (segment/evaluate --method learned, train) are a plugin that `trussseg` loads
# only when one of them runs, so that the other commands do not pay for libtorch (~150 MB resident).
add_executable(trussseg ${TRUSSSEG_APP_SOURCES})
target_link_libraries(trussseg PRIVATE trussseg_methods)
target_include_directories(trussseg PRIVATE apps/trussseg)
set_target_properties(trussseg PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
if(TRUSSSEG_HAVE_TORCH)
  file(GLOB TRUSSSEG_APP_LEARN_SOURCES CONFIGURE_DEPENDS apps/trussseg/learn/*.cpp)
  # data_dirs.cpp: --data DIR... of train lists its directories as evaluate and tune do.
  add_library(trussseg_learn_plugin MODULE ${TRUSSSEG_APP_LEARN_SOURCES} apps/trussseg/data_dirs.cpp)
  target_link_libraries(trussseg_learn_plugin PRIVATE trussseg_learn)
  target_include_directories(trussseg_learn_plugin PRIVATE apps/trussseg)
  # Only the entry point is exported; the static libraries inside stay the plugin's own.
  target_link_options(trussseg_learn_plugin PRIVATE LINKER:--exclude-libs,ALL LINKER:--no-undefined)
  set_target_properties(trussseg_learn_plugin PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_compile_definitions(trussseg_method PRIVATE TRUSSSEG_LEARN_PLUGIN_FILE="$<TARGET_FILE_NAME:trussseg_learn_plugin>")
  add_dependencies(trussseg trussseg_learn_plugin)  # building the CLI builds its plugin
endif()

include(cmake/install.cmake)

# ---------------------------------------------------------------- tests, benchmarks, fuzzing
if(TRUSSSEG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TRUSSSEG_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(TRUSSSEG_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

# ---------------------------------------------------------------- Python module
# `import trussseg` with PYTHONPATH=build/python (python/CMakeLists.txt). Not under the sanitizers:
# an instrumented extension cannot be loaded into an uninstrumented interpreter.
option(TRUSSSEG_BUILD_PYTHON "Build the Python module (pybind11)" ON)
if(TRUSSSEG_BUILD_PYTHON AND NOT TRUSSSEG_SANITIZE)
  add_subdirectory(python)
endif()

# ---------------------------------------------------------------- ROS 1 node (ros/)
# Built when ROS Noetic's core packages are found (Debian's libroscpp-dev, libsensor-msgs-dev,
# librosbag-storage-dev); without them the tests register one failing test that says what is missing.
add_subdirectory(ros)
