// The one declaration of every output of the core (docs/architecture.md, "One table of
// outputs"). Everything else derives from these tables: the output buffer's `Layout` and its
// resolved `Offsets`, the typed views of a result (`Result`, core.hpp), the Python
// `Evaluation` views and scalar table (exported by the bindings as `_core.SCHEMA`), the CSV /
// Parquet columns, the node's Float64 topics and diagnostics keys, and the output tables in
// docs/. Adding an output is one row here (and the kernel that writes it).
//
// Fields: X(name, shape, kind, unit, alias, description). `name` is a C++ identifier: the
// accessor of the typed views and the last part of the buffer name ("water/scaled/measure").
// Shapes are in the arm's n joints (kJoints) and m task rows (kTaskRows); matrices row-major.
// Kinds: kNumber; kFlag (0 or 1); kOptional (NaN where undefined or absent: an empty CSV cell,
// a JSON null, no Float64 message). Alias: kOwn, or where the field shares the values of
// another (kInertiaOnly: the shifted ellipsoid's is the inertia-only ellipsoid's, as the
// definitions say; kShiftedCenter: the capability zonotope's centre is the shifted centre).
//
// Units SI; frames: the arm's base frame (REP 103) for every input and task-space result.
#pragma once

#include <climits>
#include <cstddef>

namespace uwarm {

constexpr int kJoints = -1;     // an extent of n (joints)
constexpr int kTaskRows = -2;   // an extent of m (task rows)

struct Shape {
  int rank;
  int dims[2];
};
constexpr Shape scalar() { return Shape{0, {0, 0}}; }
constexpr Shape vec(int rows) { return Shape{1, {rows, 0}}; }
constexpr Shape mat(int rows, int cols) { return Shape{2, {rows, cols}}; }

enum class Kind { kNumber = 0, kFlag = 1, kOptional = 2 };
enum class Alias { kOwn = 0, kInertiaOnly = 1, kShiftedCenter = 2 };

// The parts of a result: the state (the sample's inputs, as evaluated), the kinematics, and per
// medium its equation-of-motion terms, each ellipsoid and the capability zonotope.
enum class Part { kState = 0, kKinematics = 1, kMedium = 2, kEllipsoid = 3, kCapability = 4 };

// Media: X(identifier, name). The dynamics are evaluated in both.
#define UWARM_MEDIA(X) \
  X(kWater, "water")   \
  X(kAir, "air")

// Ellipsoid kinds: X(name).
#define UWARM_ELLIPSOID_KINDS(X) \
  X(inertia_only)                \
  X(scaled)                      \
  X(shifted)

#define UWARM_STATE_FIELDS(X)                                                                  \
  X(q, vec(kJoints), kNumber, "rad | m", kOwn, "joint positions")                           \
  X(qd, vec(kJoints), kNumber, "rad/s | m/s", kOwn, "joint velocities")                     \
  X(current, vec(3), kNumber, "m/s", kOwn,                                                  \
    "water velocity relative to the world, base frame")                                        \
  X(gravity, vec(3), kNumber, "m/s^2", kOwn, "gravity, base frame")                         \
  X(base_twist, vec(6), kNumber, "m/s | rad/s", kOwn,                                       \
    "velocity [v; w] of the arm's base relative to the world, base frame")                    \
  X(base_accel, vec(6), kNumber, "m/s^2 | rad/s^2", kOwn,                                   \
    "acceleration [a; alpha] of the arm's base relative to the world, base frame")

#define UWARM_KINEMATIC_FIELDS(X)                                                              \
  X(ee_position, vec(3), kNumber, "m", kOwn, "tool point, base frame")                      \
  X(J, mat(kTaskRows, kJoints), kNumber, "m/rad | 1 (angular rows: 1 | rad/m)", kOwn,      \
    "task Jacobian: the task rows of the tool's geometric Jacobian [J_v; J_w] (the tool "      \
    "point's velocity, the last link's angular velocity) per unit joint velocity")             \
  X(Jdot_qd, vec(kTaskRows), kNumber, "m/s^2 | rad/s^2", kOwn,                              \
    "tool acceleration (linear rows) and last link's angular acceleration (angular rows) at "  \
    "zero joint acceleration, relative to the base")                                          \
  X(kinematic_measure, scalar(), kNumber, "m^m", kOwn,                                         \
    "kinematic manipulability sqrt(det(J J^T))")

#define UWARM_MEDIUM_FIELDS(X)                                                                 \
  X(M, mat(kJoints, kJoints), kNumber, "kg m^2 | kg", kOwn,                                 \
    "joint-space inertia (with added mass in water, and armature)")                            \
  X(C, vec(kJoints), kNumber, "N m | N", kOwn, "Coriolis and centrifugal torques C(q, qd) qd") \
  X(D, vec(kJoints), kNumber, "N m | N", kOwn, "drag torques (0 in air)")                   \
  X(G, vec(kJoints), kNumber, "N m | N", kOwn, "gravity (minus buoyancy in water) torques") \
  X(F, vec(kJoints), kNumber, "N m | N", kOwn, "joint friction torques")                    \
  X(bias, vec(kJoints), kNumber, "N m | N", kOwn, "bias torques h = C + D + G + F")         \
  X(vehicle_bias, vec(kJoints), kNumber, "N m | N", kOwn,                                   \
    "the part of the bias due to the base's motion (0 on a still base)")                       \
  X(vehicle_bias_fraction, scalar(), kNumber, "-", kOwn,                                       \
    "largest share of a joint's torque limit that the base's motion takes")

#define UWARM_ELLIPSOID_FIELDS(X)                                                              \
  X(measure, scalar(), kNumber, "(m/s^2)^m", kInertiaOnly,                                     \
    "dynamic manipulability measure: the product of the semi-axes")                           \
  X(semi_axes, vec(kTaskRows), kNumber, "m/s^2", kInertiaOnly, "semi-axes, descending")     \
  X(axes, mat(kTaskRows, kTaskRows), kNumber, "-", kInertiaOnly,                            \
    "row k: unit direction of semi-axis k (largest-magnitude component positive)")            \
  X(center, vec(kTaskRows), kNumber, "m/s^2", kOwn, "centre")                               \
  X(saturated, scalar(), kFlag, "-", kInertiaOnly, "a joint cannot hold the bias torque")      \
  X(torque_margin, vec(kJoints), kNumber, "N m | N", kInertiaOnly,                          \
    "torque left for acceleration per joint (tau_max, or tau_max - |h_s| when scaled)")

#define UWARM_CAPABILITY_FIELDS(X)                                                             \
  X(center, vec(kTaskRows), kNumber, "m/s^2", kShiftedCenter,                               \
    "centre of the zonotope of reachable tool accelerations (the shifted centre)")            \
  X(generators, mat(kJoints, kTaskRows), kNumber, "m/s^2", kOwn,                            \
    "row i: tau_max_i (J M^-1)[:, i]")                                                         \
  X(guaranteed_acceleration, scalar(), kOptional, "m/s^2", kOwn,                               \
    "radius of the largest ball about zero in the slice at zero angular acceleration (a "     \
    "translational task: in the set; <= 0: the tool cannot hold zero acceleration; "          \
    "undefined without linear rows)")                                                         \
  X(volume, scalar(), kNumber, "(m/s^2)^m", kOwn,                                              \
    "volume of the reachable accelerations (rad/s^2 on angular rows)")                        \
  X(max_deceleration, scalar(), kOptional, "m/s^2", kOwn,                                      \
    "largest acceleration against the tool point's velocity, angular rows free (undefined "   \
    "while the point is still or without linear rows)")                                       \
  X(guaranteed_angular_acceleration, scalar(), kOptional, "rad/s^2", kOwn,                     \
    "the same radius over the angular rows in the slice at zero linear acceleration "         \
    "(undefined without angular rows)")                                                       \
  X(max_angular_deceleration, scalar(), kOptional, "rad/s^2", kOwn,                            \
    "largest angular acceleration against the last link's angular velocity, linear rows "     \
    "free (undefined while it does not turn or without angular rows)")

// ------------------------------------------------------------------------- what is reported
// The values the adapters report, each under one key that is at once its CSV / Parquet column,
// its diagnostics key and (with kTopic) the name of its std_msgs/Float64 topic under the node's
// namespace. `field` names the buffer field ({medium} and {kind} expand to every medium and
// ellipsoid kind: the rows without {medium} first, then per medium its rows; {kind_label} is
// the kind with '-' for '_'); `element` the entry of its flattened values (kLast = the last
// one; kWhole = the whole field, a vector diagnostics value); unit and description empty: the
// field's; the kind is the field's. Table order is the CSV's, the diagnostics' and the
// topics'. A new output is a row in its part's field table above and, if it is reported, a row
// here; one that a task space does not have is kOptional and NaN (absent), and its `rows`
// ("linear" | "angular") say which task rows it needs (docs/model.md section 8; "" for any).
enum Where : unsigned { kTopic = 1u, kColumn = 2u, kDiagnostics = 4u };
constexpr int kLast = -1;
constexpr int kWhole = INT_MIN;
constexpr unsigned kScalarOutput = kTopic | kColumn | kDiagnostics;

struct Report {
  const char* key;
  const char* field;
  int element;
  unsigned where;
  const char* unit;
  const char* description;
  const char* rows = "";
};

constexpr Report kReports[] = {
    {"q", "q", kWhole, kDiagnostics, "", ""},
    {"qd", "qd", kWhole, kDiagnostics, "", ""},
    {"water_current", "current", kWhole, kDiagnostics, "", ""},
    {"gravity", "gravity", kWhole, kDiagnostics, "", ""},
    {"base_twist", "base_twist", kWhole, kDiagnostics, "", ""},
    {"base_accel", "base_accel", kWhole, kDiagnostics, "", ""},
    {"ee_position", "ee_position", kWhole, kDiagnostics, "", ""},
    {"kinematic/measure", "kinematic_measure", 0, kScalarOutput, "", ""},
    {"{medium}/{kind}/measure", "{medium}/{kind}/measure", 0, kScalarOutput, "",
     "{kind_label} dynamic manipulability measure in {medium}"},
    {"{medium}/scaled/min_acceleration", "{medium}/scaled/semi_axes", kLast, kScalarOutput,
     "", "smallest semi-axis of the scaled ellipsoid in {medium}: the acceleration the tool can "
         "still reach in its weakest direction (0 when saturated)"},
    {"{medium}/scaled/saturated", "{medium}/scaled/saturated", 0, kColumn | kDiagnostics, "",
     "a joint cannot hold the bias torque in {medium}"},
    {"{medium}/capability/guaranteed_acceleration", "{medium}/capability/guaranteed_acceleration",
     0, kScalarOutput, "",
     "acceleration the tool point can reach in every direction in {medium} while it keeps its "
     "orientation (<= 0: it cannot hold zero acceleration; undefined without linear task rows)",
     "linear"},
    {"{medium}/capability/guaranteed_angular_acceleration",
     "{medium}/capability/guaranteed_angular_acceleration", 0, kScalarOutput, "",
     "angular acceleration the tool can reach about every axis in {medium} while its point "
     "holds still (undefined without angular task rows)",
     "angular"},
    {"{medium}/capability/max_deceleration", "{medium}/capability/max_deceleration", 0,
     kScalarOutput, "",
     "largest acceleration against the tool velocity in {medium} (undefined while the tool is "
     "still)",
     "linear"},
    {"{medium}/capability/max_angular_deceleration",
     "{medium}/capability/max_angular_deceleration", 0, kScalarOutput, "",
     "largest angular acceleration against the tool angular velocity in {medium} (undefined "
     "while it does not turn)",
     "angular"},
    {"{medium}/capability/volume", "{medium}/capability/volume", 0, kColumn | kDiagnostics, "",
     "volume of the reachable accelerations in {medium}"},
    {"{medium}/vehicle_bias_fraction", "{medium}/vehicle_bias_fraction", 0, kScalarOutput, "",
     "largest share of a joint's torque limit that the vehicle's motion takes in {medium} (0 on "
     "a still base)"},
    {"{medium}/bias", "{medium}/bias", kWhole, kDiagnostics, "", ""},
    {"{medium}/{kind}/semi_axes", "{medium}/{kind}/semi_axes", kWhole, kDiagnostics, "", ""},
    {"{medium}/{kind}/center", "{medium}/{kind}/center", kWhole, kDiagnostics, "", ""},
    {"{medium}/scaled/torque_margin", "{medium}/scaled/torque_margin", kWhole, kDiagnostics, "",
     ""},
};

}  // namespace uwarm
