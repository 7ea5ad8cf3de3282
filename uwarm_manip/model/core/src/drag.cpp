// Morison cross-flow strip drag on the links' cylinders (docs/model.md, "Drag").
//
// Along a cylinder from `start` (s = 0) to `end` (s = 1) the normal velocity relative to the
// water is w_n(s) = a + s b, and the force per unit length that the fluid applies is
// -1/2 rho Cd (2 r) |w_n| w_n. The joint torques that overcome it need the moments
//     I_k = int_0^1 s^k |a + s b| (a + s b) ds,   k = 0, 1,
// evaluated exactly to round-off: in closed form where the minimum of |w_n| (the only place the
// integrand is not smooth) lies near [0, 1], by Gauss-Legendre quadrature where the integrand's
// complex branch points s* +- i h lie outside the Bernstein ellipse of parameter kFarEllipse.
#include <cmath>

#include "internal.hpp"
#include "spatial.hpp"

namespace uwarm {

namespace {

// Antiderivatives F_m(t) = int t^m sqrt(t^2 + h^2) dt, m = 0, 1, 2 (h >= 0).
inline void sqrt_moments(double t, double h, double f[3]) {
  const double r = std::sqrt(t * t + h * h);
  const double log_term = h > 0.0 ? std::asinh(t / h) : 0.0;
  const double h2 = h * h;
  f[0] = 0.5 * (t * r + h2 * log_term);
  f[1] = r * r * r / 3.0;
  f[2] = t * (2.0 * t * t + h2) * r / 8.0 - h2 * h2 * log_term / 8.0;
}

// Gauss-Legendre nodes and weights on [0, 1] (Newton on the Legendre recurrence), built once.
struct GaussRule {
  double nodes[kGaussNodes], weights[kGaussNodes];
  GaussRule() {
    const int count = kGaussNodes;
    for (int k = 0; k < count; ++k) {
      double x = std::cos(M_PI * (k + 0.75) / (count + 0.5));
      double derivative = 0.0;
      for (int iteration = 0; iteration < 100; ++iteration) {
        double p0 = 1.0, p1 = x;
        for (int j = 2; j <= count; ++j) {
          const double p2 = ((2.0 * j - 1.0) * x * p1 - (j - 1.0) * p0) / j;
          p0 = p1;
          p1 = p2;
        }
        derivative = count * (x * p1 - p0) / (x * x - 1.0);
        const double step = p1 / derivative;
        x -= step;
        if (std::abs(step) < 1e-17) break;
      }
      nodes[k] = 0.5 * (1.0 - x);
      weights[k] = 1.0 / ((1.0 - x * x) * derivative * derivative);   // (2 / ...) / 2
    }
  }
};

const GaussRule& gauss_rule() {
  static const GaussRule rule;
  return rule;
}

constexpr double kEllipseMajor = 0.5 * (kFarEllipse + 1.0 / kFarEllipse);
constexpr double kEllipseMinor = 0.5 * (kFarEllipse - 1.0 / kFarEllipse);

}  // namespace

std::pair<Vec3, Vec3> normal_flow_moments(const Vec3& a, const Vec3& b) {
  const double beta2 = b.squaredNorm();
  if (beta2 > 0.0) {
    const double s_star = -a.dot(b) / beta2;
    const Vec3 c = a + s_star * b;               // normal velocity at the |w_n| minimum
    const double beta = std::sqrt(beta2);
    const double h = c.norm() / beta;            // |w_n| = beta sqrt((s - s*)^2 + h^2)
    // Branch points s* +- i h inside the ellipse (z = 2 s - 1 coordinates): closed form.
    const double x = (2.0 * s_star - 1.0) / kEllipseMajor, y = 2.0 * h / kEllipseMinor;
    if (x * x + y * y < 1.0) {
      double lower[3], upper[3];
      sqrt_moments(-s_star, h, lower);
      sqrt_moments(1.0 - s_star, h, upper);
      const double k0 = beta * (upper[0] - lower[0]);
      const double k1 = beta * (upper[1] - lower[1]);
      const double k2 = beta * (upper[2] - lower[2]);
      return {c * k0 + b * k1, c * (k1 + s_star * k0) + b * (k2 + s_star * k1)};
    }
  }
  const GaussRule& rule = gauss_rule();
  Vec3 i0 = Vec3::Zero(), i1 = Vec3::Zero();
  for (int k = 0; k < kGaussNodes; ++k) {
    const Vec3 w = a + rule.nodes[k] * b;
    const Vec3 f = (rule.weights[k] * w.norm()) * w;
    i0 += f;
    i1 += rule.nodes[k] * f;
  }
  return {i0, i1};
}

void add_drag_wrenches(const Model& model, Data& data, double density, DragModel drag,
                       int column) {
  if (density == 0.0) return;
  for (const CylinderSpec& cylinder : model.spec().cylinders) {
    Data::Frame& frame = data.frames[cylinder.link];
    const Vec3 v = frame.twist.head<3>(), w = frame.twist.tail<3>();
    const Vec3 span = cylinder.end - cylinder.start;
    const double length = span.norm();
    const Vec3 unit = span / length;
    const double gain = density * cylinder.cd * cylinder.radius * length;
    Vec6 wrench;
    if (drag == DragModel::kExact) {
      const Vec3 start_flow = v + w.cross(cylinder.start);
      const Vec3 a = start_flow - start_flow.dot(unit) * unit;
      const Vec3 b = w.cross(span);              // normal to the axis already
      const auto moments = normal_flow_moments(a, b);
      wrench.head<3>() = gain * moments.first;   // minus the fluid's force on the cylinder
      wrench.tail<3>() = gain * (cylinder.start.cross(moments.first) +
                                 span.cross(moments.second));
    } else {
      // The paper's eq. 18-20: a rod spinning about its start at the normal part of its
      // link's angular velocity, couple 1/4 rho Cd r L^4 |w_n| w_n; the current is ignored.
      const Vec3 w_n = w - w.dot(unit) * unit;
      wrench.head<3>().setZero();
      wrench.tail<3>() = (0.25 * density * cylinder.cd * cylinder.radius *
                          length * length * length * length * w_n.norm()) * w_n;
    }
    frame.wrench.col(column) += wrench;
  }
}

}  // namespace uwarm
