# The Python module `trussseg`: a thin pybind11 layer over the core library (python/src), plus the
# pure-Python package files (python/trussseg), laid out in build/python/trussseg so that
# `PYTHONPATH=build/python python3 -c "import trussseg"` works from the build tree.
# Debian's interpreter, where numpy, pytest and Open3D come from (the peer tests use it too), even
# when another python3 is first on PATH.
find_program(TRUSSSEG_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT Python_EXECUTABLE AND TRUSSSEG_PYTHON)
  set(Python_EXECUTABLE ${TRUSSSEG_PYTHON})
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG REQUIRED)

set(TRUSSSEG_PY_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/trussseg)
file(GLOB TRUSSSEG_PY_SOURCES CONFIGURE_DEPENDS src/*.cpp)
set(TRUSSSEG_PY_SIM_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/sim.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/sim_module.cpp)
list(REMOVE_ITEM TRUSSSEG_PY_SOURCES ${TRUSSSEG_PY_SIM_SOURCES})
# NO_EXTRAS: no LTO (it would only lengthen the link of a layer that forwards calls).
pybind11_add_module(trussseg_python MODULE NO_EXTRAS ${TRUSSSEG_PY_SOURCES})
set_target_properties(trussseg_python PROPERTIES OUTPUT_NAME _trussseg
  LIBRARY_OUTPUT_DIRECTORY ${TRUSSSEG_PY_PACKAGE_DIR})
# The segmenters through the method library (core, config, the plugin's loader), PCD files (io) and
# metrics (core): no simulator, renderer or command-line parser; only what it uses is linked.
target_link_libraries(trussseg_python PRIVATE trussseg_method trussseg_io trussseg_config)
target_link_options(trussseg_python PRIVATE LINKER:--as-needed)
trussseg_forbid_links(trussseg_python ${TRUSSSEG_NOT_FOR_SEGMENTING})
# The simulator (Embree) in a module of its own, trussseg._sim, imported on first use.
pybind11_add_module(trussseg_python_sim MODULE NO_EXTRAS ${TRUSSSEG_PY_SIM_SOURCES} src/arrays.cpp)
set_target_properties(trussseg_python_sim PROPERTIES OUTPUT_NAME _sim LIBRARY_OUTPUT_DIRECTORY ${TRUSSSEG_PY_PACKAGE_DIR})
target_link_libraries(trussseg_python_sim PRIVATE trussseg_sim)
# The static libraries go into shared objects.
set_target_properties(${TRUSSSEG_ROOMS} trussseg_plugin_loader trussseg_method PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(NOT TRUSSSEG_HAVE_TORCH)  # with torch the top level already set it
  foreach(room ${TRUSSSEG_ROOMS})
    target_compile_options(${room} PRIVATE -fno-semantic-interposition)
  endforeach()
endif()
if(TRUSSSEG_HAVE_TORCH)
  # The learned methods load through the CLI's plugin; the module looks for it next to its own file,
  # where this copy puts it (in the build tree and in what pip installs from it).
  set(plugin_name ${CMAKE_SHARED_MODULE_PREFIX}trussseg_learn_plugin${CMAKE_SHARED_MODULE_SUFFIX})
  set(plugin_copy ${TRUSSSEG_PY_PACKAGE_DIR}/${plugin_name})
  add_custom_command(OUTPUT ${plugin_copy}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different $<TARGET_FILE:trussseg_learn_plugin> ${plugin_copy}
    DEPENDS trussseg_learn_plugin VERBATIM)
  add_custom_target(trussseg_python_plugin ALL DEPENDS ${plugin_copy})
  target_compile_definitions(trussseg_python PRIVATE
    TRUSSSEG_LEARN_PLUGIN_NAME="${plugin_name}")
  add_dependencies(trussseg_python trussseg_python_plugin)
endif()

# build/python is also an installable package of the modules built here (pyproject.toml + setuptools,
# no compiler involved): pip install --no-index --no-build-isolation build/python.
configure_file(packaging/pyproject.toml.in ${CMAKE_BINARY_DIR}/python/pyproject.toml @ONLY)
configure_file(packaging/setup.py ${CMAKE_BINARY_DIR}/python/setup.py COPYONLY)
configure_file(packaging/setup.cfg ${CMAKE_BINARY_DIR}/python/setup.cfg COPYONLY)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/python/.setuptools-build)

# The package's Python files, copied at configure time (editing one re-runs the configure step).
file(GLOB TRUSSSEG_PY_FILES CONFIGURE_DEPENDS trussseg/*)
foreach(f ${TRUSSSEG_PY_FILES})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${TRUSSSEG_PY_PACKAGE_DIR}/${name} COPYONLY)
endforeach()

# pytest suites tests/python/test_*.py, one ctest each. A missing pytest, numpy, Open3D or module
# makes them fail, never skip.
if(TRUSSSEG_BUILD_TESTS)
  file(GLOB TRUSSSEG_PY_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/python/test_*.py)
  foreach(script ${TRUSSSEG_PY_TESTS})
    get_filename_component(name ${script} NAME_WE)
    add_test(NAME python.${name}
      COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${script})
    set_tests_properties(python.${name} PROPERTIES LABELS "python"
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;TRUSSSEG_CLI=$<TARGET_FILE:trussseg>;TRUSSSEG_SOURCE_DIR=${PROJECT_SOURCE_DIR};TRUSSSEG_HAVE_TORCH=${TRUSSSEG_HAVE_TORCH}")
  endforeach()
  # The installable package (tests/install/pip.sh): a fresh virtual environment of this
  # interpreter, pip install of build/python, a segmentation from outside the trees.
  add_test(NAME install.pip COMMAND bash ${PROJECT_SOURCE_DIR}/tests/install/pip.sh
    ${Python_EXECUTABLE} ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(install.pip PROPERTIES LABELS "install" TIMEOUT 300)
endif()
