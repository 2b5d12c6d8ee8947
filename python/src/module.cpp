// The extension module trussseg._trussseg; the package python/trussseg wraps it.
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/version.hpp"

PYBIND11_MODULE(_trussseg, m) {
  namespace py = pybind11;
  m.doc() = "trussseg: segmentation of lattice structures in 3D LiDAR scans (C++ core bindings)";
  // Bad input is the caller's: ValueError with the library's one-line message. Anything else that
  // escapes the core keeps pybind11's mapping (RuntimeError, MemoryError, ...), never a crash.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const trussseg::InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  m.attr("__version__") = trussseg::kVersion;
  trussseg::python::bind_pcd(m);
  trussseg::python::bind_analytical(m);
  trussseg::python::bind_learned(m);
  trussseg::python::bind_metrics(m);
  trussseg::python::bind_sim(m);
  trussseg::python::bind_faces(m);
}
