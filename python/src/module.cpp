// The extension module trussseg._trussseg (segmenters, PCD files, metrics); the package python/trussseg
// wraps it. The simulator is a module of its own, trussseg._sim (sim_module.cpp).
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "trussseg/version.hpp"

PYBIND11_MODULE(_trussseg, m) {
  namespace py = pybind11;
  m.doc() = "trussseg: segmentation of lattice structures in 3D LiDAR scans (C++ core bindings)";
  trussseg::python::register_input_error();
  m.attr("__version__") = trussseg::kVersion;
  trussseg::python::bind_pcd(m);
  trussseg::python::bind_analytical(m);
  trussseg::python::bind_learned(m);
  trussseg::python::bind_metrics(m);
  trussseg::python::bind_faces(m);
}
