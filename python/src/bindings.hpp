#pragma once
// One file per concept of the module; module.cpp calls each of these once.
#include <pybind11/pybind11.h>

namespace trussseg::python {

void bind_pcd(pybind11::module_& m);         // pcd.cpp: read_pcd, write_pcd
void bind_analytical(pybind11::module_& m);  // analytical.cpp: AnalyticalSegmenter
void bind_learned(pybind11::module_& m);     // learned.cpp: LearnedSegmenter (the learned-methods plugin)
void bind_metrics(pybind11::module_& m);     // metrics.cpp: metrics
void bind_sim(pybind11::module_& m);         // sim.cpp: simulate_scan, truss (module _sim, sim_module.cpp)
void bind_faces(pybind11::module_& m);       // faces.cpp: faces

/// Bad input is the caller's: ValueError with the library's one-line message. Anything else that
/// escapes the core keeps pybind11's mapping (RuntimeError, MemoryError, ...), never a crash.
void register_input_error();  // arrays.cpp

}  // namespace trussseg::python
