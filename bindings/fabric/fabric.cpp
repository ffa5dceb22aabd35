// Bindings of cpp/fabricdrape/fabric/fabric.hpp. Angles here are radians, as in C++; the
// Python class fabricdrape.Fabric takes degrees.
#include "fabricdrape/fabric/fabric.hpp"

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "defines.hpp"

namespace py = pybind11;
using namespace fabricdrape;

void define_fabric(py::module_& m) {
  py::class_<FabricModuli>(m, "FabricModuli", "Raw fabric inputs in SI (unchecked).")
      .def(py::init<>())
      .def_readwrite("rho", &FabricModuli::rho, "areal density, kg/m^2")
      .def_readwrite("D1", &FabricModuli::D1, "tensile modulus, warp, N/m")
      .def_readwrite("D2", &FabricModuli::D2, "tensile modulus, weft, N/m")
      .def_readwrite("Ds", &FabricModuli::Ds, "shear modulus, N/m")
      .def_readwrite("nu1", &FabricModuli::nu1, "Poisson ratio, load along warp")
      .def_readwrite("nu2", &FabricModuli::nu2, "Poisson ratio, load along weft")
      .def_readwrite("H1", &FabricModuli::H1, "bending modulus, warp, N*m")
      .def_readwrite("H2", &FabricModuli::H2, "bending modulus, weft, N*m")
      .def_readwrite("Hs", &FabricModuli::Hs, "twisting modulus, N*m")
      .def_readwrite("mu1", &FabricModuli::mu1, "bending Poisson ratio, warp")
      .def_readwrite("mu2", &FabricModuli::mu2, "bending Poisson ratio, weft")
      .def_readwrite("thickness_m", &FabricModuli::thickness_m, "thickness, m, or None")
      .def_readwrite("friction", &FabricModuli::friction, "friction coefficient, or None");

  py::class_<KesMeasurements>(m, "KesMeasurements", "Kawabata KES-F values in lab units.")
      .def(py::init<>())
      .def_readwrite("W", &KesMeasurements::W_mg_per_cm2, "mass per area, mg/cm^2")
      .def_readwrite("B1", &KesMeasurements::B1_gf_cm2_per_cm, "bending rigidity warp, gf*cm^2/cm")
      .def_readwrite("B2", &KesMeasurements::B2_gf_cm2_per_cm, "bending rigidity weft, gf*cm^2/cm")
      .def_readwrite("G", &KesMeasurements::G_gf_per_cm_deg, "shear stiffness, gf/(cm*deg)")
      .def_readwrite("EMT1", &KesMeasurements::EMT1_percent, "extension at Fm, warp, %")
      .def_readwrite("EMT2", &KesMeasurements::EMT2_percent, "extension at Fm, weft, %")
      .def_readwrite("LT1", &KesMeasurements::LT1, "tensile linearity, warp")
      .def_readwrite("LT2", &KesMeasurements::LT2, "tensile linearity, weft")
      .def_readwrite("D1", &KesMeasurements::D1_N_per_m, "tensile modulus warp given, N/m")
      .def_readwrite("D2", &KesMeasurements::D2_N_per_m, "tensile modulus weft given, N/m")
      .def_readwrite("Fm", &KesMeasurements::Fm_gf_per_cm, "KES maximum load, gf/cm")
      .def_readwrite("nu1", &KesMeasurements::nu1, "Poisson ratio warp")
      .def_readwrite("nu2", &KesMeasurements::nu2, "Poisson ratio weft")
      .def_readwrite("D45", &KesMeasurements::D45_N_per_m, "45-degree tensile modulus, N/m")
      .def_readwrite("Hs", &KesMeasurements::Hs_Nm, "twisting modulus, N*m")
      .def_readwrite("B45", &KesMeasurements::B45_gf_cm2_per_cm, "45-degree bending, gf*cm^2/cm")
      .def_readwrite("T", &KesMeasurements::T_mm, "thickness, mm")
      .def_readwrite("friction", &KesMeasurements::friction, "friction coefficient");

  py::class_<BiasMeasurements>(m, "BiasMeasurements", "Warp, weft and 45-degree moduli, SI.")
      .def(py::init<>())
      .def_readwrite("rho", &BiasMeasurements::rho, "kg/m^2")
      .def_readwrite("D1", &BiasMeasurements::D1, "N/m")
      .def_readwrite("D2", &BiasMeasurements::D2, "N/m")
      .def_readwrite("Ds", &BiasMeasurements::Ds, "N/m")
      .def_readwrite("D45", &BiasMeasurements::D45, "N/m")
      .def_readwrite("H1", &BiasMeasurements::H1, "N*m")
      .def_readwrite("H2", &BiasMeasurements::H2, "N*m")
      .def_readwrite("H45", &BiasMeasurements::H45, "N*m")
      .def_readwrite("mu1", &BiasMeasurements::mu1, "")
      .def_readwrite("mu2", &BiasMeasurements::mu2, "")
      .def_readwrite("thickness_m", &BiasMeasurements::thickness_m, "m")
      .def_readwrite("friction", &BiasMeasurements::friction, "");

  py::class_<Fabric>(m, "Fabric", "A validated orthotropic fabric (immutable).")
      .def(py::init<const FabricModuli&>(), py::arg("moduli"))
      .def_static("from_kes", &Fabric::from_kes, py::arg("kes"))
      .def_static("from_bias", &Fabric::from_bias, py::arg("bias"))
      .def_property_readonly("moduli", &Fabric::moduli)
      .def("C_membrane", &Fabric::C_membrane, "3x3 Voigt membrane tensor, N/m")
      .def("C_bending", &Fabric::C_bending, "3x3 Voigt bending tensor, N*m")
      .def("D_theta", &Fabric::D_theta, py::arg("theta_rad"))
      .def("H_theta", &Fabric::H_theta, py::arg("theta_rad"))
      .def("nu_theta", &Fabric::nu_theta, py::arg("theta_rad"))
      .def("D45", &Fabric::D45)
      .def("H45", &Fabric::H45)
      .def("bending_length_m", &Fabric::bending_length_m, py::arg("theta_rad"),
           py::arg("g_m_s2") = kStandardGravity_m_s2)
      .def("reciprocity_mismatch", &Fabric::reciprocity_mismatch)
      .def("bending_reciprocity_mismatch", &Fabric::bending_reciprocity_mismatch)
      .def("warnings", &Fabric::warnings);

  m.def("check_moduli", [](const FabricModuli& mo) {
    std::vector<std::string> out;
    for (const Violation& v : check_moduli(mo)) out.push_back(v.message());
    return out;
  }, py::arg("moduli"), "Messages of every rule the moduli break (empty when valid).");
}
