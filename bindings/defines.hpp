// One define_* per bound concept; see bindings/module.cpp.
#pragma once

#include <pybind11/pybind11.h>

void define_error(pybind11::module_& m);
void define_fabric(pybind11::module_& m);
void define_cloth_mesh(pybind11::module_& m);
void define_integrator_stats(pybind11::module_& m);
void define_mesh_io(pybind11::module_& m);
void define_triangle_mesh_tree(pybind11::module_& m);
void define_self_intersection(pybind11::module_& m);
void define_body_cloth_intersection(pybind11::module_& m);
void define_obstacle_shape(pybind11::module_& m);
void define_cloth_model(pybind11::module_& m);
void define_drape(pybind11::module_& m);
void define_articulated_body(pybind11::module_& m);
void define_diagnostics(pybind11::module_& m);
void define_lab_tensile(pybind11::module_& m);
void define_lab_shear(pybind11::module_& m);
void define_lab_bending(pybind11::module_& m);
void define_lab_twisting(pybind11::module_& m);
void define_lab_cantilever(pybind11::module_& m);
void define_lab_bending_length(pybind11::module_& m);
