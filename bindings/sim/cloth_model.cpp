// Bindings of cpp/fabricdrape/sim/cloth_model.hpp.
#include "fabricdrape/sim/cloth_model.hpp"

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "defines.hpp"

namespace py = pybind11;
using namespace fabricdrape;

void define_cloth_model(py::module_& m) {
  py::class_<AirDragParameters>(m, "AirDragParameters")
      .def(py::init<>())
      .def_readwrite("air_density_kg_m3", &AirDragParameters::air_density_kg_m3,
                     "density of the still air, kg/m^3 (0: no drag)")
      .def_readwrite("drag_coefficient", &AirDragParameters::drag_coefficient,
                     "normal pressure drag coefficient C_d (0: no drag)");
  py::class_<DampingParameters>(m, "DampingParameters")
      .def(py::init<>())
      .def_readwrite("alpha_1_s", &DampingParameters::alpha_1_s, "mass damping, 1/s")
      .def_readwrite("membrane_beta_s", &DampingParameters::membrane_beta_s,
                     "membrane strain-rate damping, s")
      .def_readwrite("air_drag", &DampingParameters::air_drag,
                     "quadratic pressure drag of still air on the triangles");
  py::class_<ContactParameters>(m, "ContactParameters")
      .def(py::init<>())
      .def_readwrite("dhat_m", &ContactParameters::dhat_m, "barrier support, m")
      .def_readwrite("thickness_m", &ContactParameters::thickness_m, "contact offset, m")
      .def_readwrite("kappa_1_s2", &ContactParameters::kappa_1_s2, "stiffness, 1/s^2, or None");
  py::class_<FrictionParameters>(m, "FrictionParameters")
      .def(py::init<>())
      .def_readwrite("mu", &FrictionParameters::mu)
      .def_readwrite("eps_v_m_s", &FrictionParameters::eps_v_m_s);
  py::class_<ClothModelOptions>(m, "ClothModelOptions")
      .def(py::init<>())
      .def_readwrite("gravity_m_s2", &ClothModelOptions::gravity_m_s2)
      .def_readwrite("damping", &ClothModelOptions::damping)
      .def_readwrite("contact", &ClothModelOptions::contact)
      .def_readwrite("friction", &ClothModelOptions::friction)
      .def_readwrite("friction_eps_v_m_s", &ClothModelOptions::friction_eps_v_m_s)
      .def_readwrite("friction_secant_speed_m_s", &ClothModelOptions::friction_secant_speed_m_s)
      .def_readwrite("contact_impact_speed_m_s", &ClothModelOptions::contact_impact_speed_m_s)
      .def_readwrite("contact_damping_1_s", &ClothModelOptions::contact_damping_1_s)
      .def_readwrite("project_psd", &ClothModelOptions::project_psd)
      .def_readwrite("self_collision", &ClothModelOptions::self_collision,
                     "self-contact barrier + continuous collision detection (default on)")
      .def_readwrite("body_vertex_contact", &ClothModelOptions::body_vertex_contact,
                     "mesh-body vertices against cloth triangles (default on)")
      .def_readwrite("body_edge_contact", &ClothModelOptions::body_edge_contact,
                     "with body_vertex_contact: body edges against cloth edges (default on)")
      .def_readwrite("self_contact_damping_1_s", &ClothModelOptions::self_contact_damping_1_s,
                     "normal damping of the self-contact pairs, 1/s")
      .def_readwrite("self_friction_mu", &ClothModelOptions::self_friction_mu,
                     "cloth-on-cloth Coulomb coefficient (None: the fabric's friction)");
  py::class_<ClothEnergies>(m, "ClothEnergies")
      .def_readonly("membrane_J", &ClothEnergies::membrane_J)
      .def_readonly("bending_J", &ClothEnergies::bending_J)
      .def_readonly("gravity_J", &ClothEnergies::gravity_J)
      .def_readonly("contact_J", &ClothEnergies::contact_J)
      .def_readonly("self_contact_J", &ClothEnergies::self_contact_J);
  py::class_<MembraneStrains>(m, "MembraneStrains")
      .def_readonly("green", &MembraneStrains::green, "#F x 3 [E11, E22, gamma12]")
      .def_readonly("max_principal", &MembraneStrains::max_principal, "#F")
      .def_readonly("max_strain", &MembraneStrains::max_strain)
      .def_readonly("mean_strain", &MembraneStrains::mean_strain);
  py::class_<ClothModel, std::shared_ptr<ClothModel>>(m, "ClothModel",
                                                      "Immutable cloth: mesh, fabrics, forces.")
      .def(py::init<ClothMesh, std::vector<Fabric>, ClothModelOptions>(), py::arg("mesh"),
           py::arg("fabric_per_panel"), py::arg("options") = ClothModelOptions())
      .def_property_readonly("mesh", &ClothModel::mesh)
      .def_property_readonly("num_nodes", &ClothModel::num_nodes)
      .def_property_readonly("masses_kg", &ClothModel::masses_kg, "#V, kg")
      .def_property_readonly("contact_parameters", &ClothModel::contact_parameters)
      .def_property_readonly("friction_parameters", &ClothModel::friction_parameters)
      .def("admissible", [](const ClothModel& c, const Eigen::VectorXd& x,
                            const std::vector<PosedObstacle>& obst) {
        return c.admissible(x, obst);
      }, py::arg("x_m"), py::arg("obstacles"))
      .def("energies", [](const ClothModel& c, const Eigen::VectorXd& x,
                          const std::vector<PosedObstacle>& obstacles) {
        return c.energies(x, obstacles);
      }, py::arg("x_m"), py::arg("obstacles"))
      .def("strains", [](const ClothModel& c, const Eigen::VectorXd& x) {
        return c.membrane().strains(x);
      }, py::arg("x_m"), "Green strains per triangle at x (3 #V, m).")
      .def("curvatures", [](const ClothModel& c, const Eigen::VectorXd& x) {
        return c.bending().curvatures(x);
      }, py::arg("x_m"), "#F x 3 [k11, k22, 2 k12], 1/m.")
      .def("max_penetration_m", [](const ClothModel& c, const Eigen::VectorXd& x,
                                   const std::vector<PosedObstacle>& obst) {
        return c.barrier(obst).max_penetration_m(x);
      }, py::arg("x_m"), py::arg("obstacles"), "deepest node below an obstacle surface, m")
      .def("normal_force_N", [](const ClothModel& c, const Eigen::VectorXd& x,
                                const std::vector<PosedObstacle>& obst) {
        return c.barrier(obst).normal_force_N(x);
      }, py::arg("x_m"), py::arg("obstacles"), "#V contact normal force per node, N")
      .def("forces", [](const ClothModel& c, const Eigen::VectorXd& x, const Eigen::VectorXd& v,
                        const std::vector<PosedObstacle>& obst) {
        Eigen::VectorXd F(x.size());
        c.forces(x, v, obst, F);
        return F;
      }, py::arg("x_m"), py::arg("v_m_s"), py::arg("obstacles"),
           "total force on the nodes (3 #V, N); x must be admissible")
      .def("contact_forces", [](const ClothModel& c, const Eigen::VectorXd& x,
                                const Eigen::VectorXd& v, const std::vector<PosedObstacle>& obst,
                                bool body_vertex_pairs) {
        Eigen::VectorXd F;
        c.contact_forces(x, v, obst, F, body_vertex_pairs);
        return F;
      }, py::arg("x_m"), py::arg("v_m_s"), py::arg("obstacles"),
           py::arg("body_vertex_pairs") = true,
           "barrier + friction + contact damping force on the nodes (3 #V, N); with "
           "body_vertex_pairs=False the node contacts' only")
      .def("body_vertex_reactions_N", &ClothModel::body_vertex_reactions_N, py::arg("x_m"),
           py::arg("v_m_s"), py::arg("obstacles"),
           "per obstacle: force of the cloth on each contact point (mesh-body vertices, "
           "samples of a cylinder's rims or a box's edges) through the body-vertex pairs "
           "(P x 3, N; 0 x 3 for smooth shapes)")
      .def_property_readonly("self_collision", [](const ClothModel& c) {
        return c.self_contact() != nullptr;
      })
      .def("self_contact_pairs", [](const ClothModel& c, const Eigen::VectorXd& x) {
        std::vector<SelfContactPair> pairs;
        if (c.self_contact()) c.self_contact()->active_pairs(x, pairs);
        Eigen::MatrixXd out(pairs.size(), 6);
        for (size_t k = 0; k < pairs.size(); ++k) {
          out(k, 0) = pairs[k].edge_edge ? 1 : 0;
          for (int j = 0; j < 4; ++j) out(k, 1 + j) = pairs[k].nodes[j];
          out(k, 5) = pairs[k].gap_m;
        }
        return out;
      }, py::arg("x_m"),
           "self-contact pairs within the barrier's support at x: #pairs x 6 rows "
           "[edge_edge (0/1), node0..node3 (point + triangle, or edge a + edge b), gap_m]");
}
