// The extension module trussseg._sim: simulate_scan and truss (sim.cpp), apart from _trussseg so
// that segmenting loads no simulator (Embree); the package imports it on first use.
#include <pybind11/pybind11.h>

#include "bindings.hpp"

PYBIND11_MODULE(_sim, m) {
  m.doc() = "trussseg: the LiDAR simulator and truss meshes (C++ bindings)";
  trussseg::python::register_input_error();
  trussseg::python::bind_sim(m);
}
