// Declarations shared by the core's translation units (not part of the public API).
#pragma once

#include <Eigen/SVD>

#include "uwarm_manip/core.hpp"

namespace uwarm {

// Gauss-Legendre nodes of the drag quadrature, used only where the integrand is analytic on a
// Bernstein ellipse of parameter >= kFarEllipse around [0, 1]: error ~ kFarEllipse^(-2 nodes)
// = 6^-24 ~ 5e-19 of the integrand's scale.
constexpr int kGaussNodes = 12;
constexpr double kFarEllipse = 6.0;

// Singular values of J below this fraction of the largest count as lost directions: J's rank,
// its pseudo-inverse and the measures (0 at a singular J) follow from them. The SVD resolves
// singular values to ~1e-16 of the largest, so this keeps every pose with cond(J) < 1e10.
constexpr double kRankTolerance = 1e-10;

// Drag wrenches of every cylinder (body frame of its link, about the link origin), added to
// column `column` of the links' wrench matrices: the exact strip integral or the paper's
// closed form. `density` in kg/m^3.
void add_drag_wrenches(const Model& model, Data& data, double density, DragModel drag,
                       int column);

// SVD of the task map A whose transpose is `map_t` (n x m, overwritten: it holds the QR
// factorization afterwards) into `out` (right singular vectors only when `right`). `warm`:
// start from the left singular vectors already in `out` (those of a similar map: fewer Jacobi
// sweeps, the same accuracy).
void task_svd(Data::MatNM& map_t, Data::TaskSvd& out, bool right, bool warm = false);

// The ellipsoids and the capability zonotope of one medium (0 water, 1 air) from its mass
// matrix data.mass[medium] and bias data.bias, with data.jac (of rank `rank`), data.jdot_qd,
// data.tool_velocity, J's SVD data.svd, J^+ Jdot qd (data.pinv_jdot) and J J^+ Jdot qd
// (data.range_jdot); writes into `out`.
// Returns false if M is not positive definite.
bool manipulability(const Model& model, Data& data, int medium, int rank, double* out);

// The capability zonotope of one medium: centre the shifted centre already in `out`,
// generators tau_max_i (J M^-1)[:, i] from data.solved; writes generators, guaranteed
// acceleration, volume, max deceleration. With J of rank < m the zonotope is flat: volume 0 and
// guaranteed acceleration <= 0 (round-off of its flat facets must not hold a ball).
void capability(const Model& model, Data& data, const MediumOffsets& offsets, int rank,
                double* out);

}  // namespace uwarm
