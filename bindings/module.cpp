// The pybind11 extension fabricdrape._core. Each concept has its own define_* in a file that
// mirrors cpp/fabricdrape/<area>/<name>.cpp; this file only wires them together.
#include <pybind11/pybind11.h>

#include "defines.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "fabricdrape native core (C++). Use the fabricdrape package, not this module.";
  define_error(m);
  define_fabric(m);
  define_cloth_mesh(m);
  define_integrator_stats(m);
  define_mesh_io(m);
  define_triangle_mesh_tree(m);
  define_self_intersection(m);
  define_body_cloth_intersection(m);
  define_obstacle_shape(m);
  define_cloth_model(m);
  define_drape(m);
  define_articulated_body(m);
  define_diagnostics(m);
  define_lab_tensile(m);
  define_lab_shear(m);
  define_lab_bending(m);
  define_lab_twisting(m);
  define_lab_cantilever(m);
  define_lab_bending_length(m);
}
