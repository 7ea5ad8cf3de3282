// The compiled core from C++, without Python: the paper's 2-link arm (docs/model.md section 5,
// the same arm as config/arms/paper_2link.yaml) built by hand as an ArmSpec, one state
// evaluated, a few outputs read through the typed result (`uwarm::Result`) and printed as
// "name: value ..." (17 significant digits).
//
// Build from the repository root (README, "Using the core from C++"):
//   c++ $(python3 uwarm_manip/model/build_info.py --cflags) \
//       uwarm_manip/model/core/examples/evaluate_arm.cpp \
//       $(python3 uwarm_manip/model/build_info.py --sources) -o evaluate_arm
// Run: ./evaluate_arm [q1 q2 qd1 qd2]   (rad, rad/s; default 0.3 1.1 0.7 -0.4)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "uwarm_manip/core.hpp"

namespace {

using uwarm::Mat3;
using uwarm::Mat6;
using uwarm::Vec3;

Mat3 skew(const Vec3& v) {
  Mat3 s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

// 6x6 inertia about a frame origin, [v; w] order (docs/model.md section 2.1): mass (kg), centre
// of mass c (m) and inertia about the centre of mass (kg m^2), all in that frame.
Mat6 spatial_inertia(double mass, const Vec3& com, const Mat3& inertia_com) {
  const Mat3 c = skew(com);
  Mat6 out;
  out << mass * Mat3::Identity(), -mass * c, mass * c, inertia_com - mass * c * c;
  return out;
}

// X^T I X: an inertia about a link frame placed at (r, p) in the joint frame, about the joint
// frame's origin in its axes (X maps joint-frame twists to link-frame twists).
Mat6 to_joint_frame(const Mat3& r, const Vec3& p, const Mat6& inertia) {
  Mat6 x = Mat6::Zero();
  x.topLeftCorner<3, 3>() = r.transpose();
  x.topRightCorner<3, 3>() = -r.transpose() * skew(p);
  x.bottomRightCorner<3, 3>() = r.transpose();
  return x.transpose() * inertia * x;
}

// One revolute D-H joint (Fu, Gonzalez & Lee: RotZ(q) TransZ(d) TransX(a) RotX(alpha), here
// with d = theta = alpha = 0) carrying the paper's link: a uniform aluminium rod of length a,
// radius 0.1 m, specific gravity 2.7, thin-rod inertia, 10 % added mass, Cd 1.1.
//
// The core's frame i is the joint frame after its motion. Its placement in frame i-1 at q = 0 is
// the previous joint's joint-to-link transform (TransX(a_prev)) composed with this joint's
// parent-to-joint transform (identity). The link frame (D-H frame i) sits at TransX(a) in it:
// link data given in the link frame move into the joint frame through (r, p) = (I, [a, 0, 0]).
struct PaperLink {
  double a;              // m, link length (D-H a)
  double effort_limit;   // N m
};

constexpr double kRadius = 0.1, kMaterial = 2700.0, kCd = 1.1, kAddedRatio = 0.1;

uwarm::JointSpec paper_joint(const PaperLink& link, double previous_a) {
  const double volume = M_PI * kRadius * kRadius * link.a;       // m^3
  const double mass = kMaterial * volume;                        // kg (84.823 for a = 1)
  // Link frame: the rod runs from the previous joint, [-a, 0, 0], to the origin.
  const Vec3 com_link(-0.5 * link.a, 0.0, 0.0);
  const Vec3 unit = Vec3::UnitX();
  const double normal = mass * link.a * link.a / 12.0, axial = mass * kRadius * kRadius / 2.0;
  const Mat3 inertia_com = normal * (Mat3::Identity() - unit * unit.transpose()) +
                           axial * unit * unit.transpose();
  const Mat6 rigid_link = spatial_inertia(mass, com_link, inertia_com);

  const Mat3 r = Mat3::Identity();
  const Vec3 p(link.a, 0.0, 0.0);
  uwarm::JointSpec joint;
  joint.revolute = true;
  joint.placement_rotation = Mat3::Identity();
  joint.placement_translation = Vec3(previous_a, 0.0, 0.0);
  joint.axis = Vec3::UnitZ();
  joint.rigid_inertia = to_joint_frame(r, p, rigid_link);
  joint.added_inertia = to_joint_frame(r, p, kAddedRatio * rigid_link);
  joint.mass = mass;
  joint.mass_com = mass * (r * com_link + p);
  joint.volume = volume;
  joint.volume_cob = volume * (r * com_link + p);               // centre of buoyancy = COM
  joint.effort_limit = link.effort_limit;
  return joint;
}

uwarm::ArmSpec paper_arm() {
  const PaperLink links[2] = {{1.0, 5000.0}, {1.0, 1500.0}};
  uwarm::ArmSpec spec;
  double previous_a = 0.0;
  for (int i = 0; i < 2; ++i) {
    spec.joints.push_back(paper_joint(links[i], previous_a));
    // The rod's drag cylinder, [-a, 0, 0] to the origin of the link frame, in the joint frame.
    const Vec3 to_link(links[i].a, 0.0, 0.0);
    uwarm::CylinderSpec cylinder;
    cylinder.link = i;
    cylinder.start = Vec3(-links[i].a, 0.0, 0.0) + to_link;
    cylinder.end = Vec3::Zero() + to_link;
    cylinder.radius = kRadius;
    cylinder.cd = kCd;
    spec.cylinders.push_back(cylinder);
    previous_a = links[i].a;
  }
  spec.tool = Vec3(previous_a, 0.0, 0.0);    // the tip: origin of D-H frame 2
  spec.task_rows = {0, 1};                    // x, y
  spec.fluid_density = 1000.0;
  spec.gravity = Vec3(0.0, -9.81, 0.0);       // vertical plane, y up
  spec.current = Vec3::Zero();
  return spec;
}

// "name: value ..." of one field of the typed result (a scalar, a vector or a row-major
// matrix, its entries in buffer order).
void print(const char* name, double value) { std::printf("%s: %.17g\n", name, value); }

template <typename Derived>
void print(const char* name, const Eigen::DenseBase<Derived>& values) {
  std::printf("%s:", name);
  for (Eigen::Index r = 0; r < values.rows(); ++r) {
    for (Eigen::Index c = 0; c < values.cols(); ++c) std::printf(" %.17g", values(r, c));
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  double state[4] = {0.3, 1.1, 0.7, -0.4};    // q1, q2 (rad), qd1, qd2 (rad/s)
  if (argc != 1 && argc != 5) {
    std::fprintf(stderr, "usage: %s [q1 q2 qd1 qd2]\n", argv[0]);
    return 2;
  }
  for (int k = 1; k < argc; ++k) state[k - 1] = std::strtod(argv[k], nullptr);
  try {
    const uwarm::Model model(paper_arm());    // validates the spec (std::invalid_argument)
    uwarm::Data data(model);                  // workspace: reuse it for every evaluation
    std::vector<double> out(model.layout().size());
    uwarm::SampleInput input;
    input.q = state;
    input.qd = state + 2;                     // current, gravity: the spec's; base at rest
    if (!uwarm::evaluate(model, data, input, out.data())) {
      std::fprintf(stderr, "evaluation failed: a mass matrix is not positive definite\n");
      return 1;
    }
    // Named, typed views of the buffer (no name look-ups): result.medium(...).scaled.measure.
    const uwarm::Result result(model, out.data());
    const uwarm::MediumResult& water = result.medium(uwarm::Medium::kWater);
    const uwarm::MediumResult& air = result.medium(uwarm::Medium::kAir);
    print("ee_position", result.ee_position);
    print("J", result.J);
    print("Jdot_qd", result.Jdot_qd);
    print("kinematic_measure", result.kinematic_measure);
    print("water/M", water.M);
    print("water/C", water.C);
    print("water/D", water.D);
    print("water/G", water.G);
    print("water/bias", water.bias);
    print("air/M", air.M);
    print("air/bias", air.bias);
    print("water/inertia_only/semi_axes", water.inertia_only.semi_axes);
    print("water/scaled/measure", water.scaled.measure);
    print("water/scaled/semi_axes", water.scaled.semi_axes);
    print("water/scaled/axes", water.scaled.axes);
    print("water/shifted/center", water.shifted.center);
    print("air/scaled/measure", air.ellipsoid(uwarm::EllipsoidKind::scaled).measure);
    print("air/shifted/center", air.shifted.center);
    print("water/capability/guaranteed_acceleration", water.capability.guaranteed_acceleration);
    print("water/capability/volume", water.capability.volume);
    print("water/capability/max_deceleration", water.capability.max_deceleration);
    print("air/capability/generators", air.capability.generators);
  } catch (const std::exception& exc) {
    std::fprintf(stderr, "%s\n", exc.what());
    return 1;
  }
  return 0;
}
