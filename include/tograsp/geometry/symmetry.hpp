#pragma once
// The paper's symmetry-aware object orientation (Sec. III-A2, Fig. 3). With u_k the columns
// of the object rotation W_O:
//   axial about axis a (bottle, a = z):          R_O = u_a
//   reflection across the plane normal to axis m  R_O = ([u_i; u_j], u_m u_m^T), {i, j, m} =
//   {0,1,2}
//     (knife: m = z, spoon: m = y)
// Rotations that give the same R_O look the same, and are not penalised by the loss or the
// orientation error.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace tograsp::geometry {

struct Symmetry {
  enum class Kind { kAxial, kReflection };
  Kind kind = Kind::kAxial;
  int axis = 2;  // the symmetry axis (axial) or the mirror-plane normal (reflection)
};

// Parses "axial" / "reflection" with an axis name x, y or z. Throws InputError naming `where`.
Symmetry parse_symmetry(const std::string& kind, const std::string& axis, const std::string& where);

// R_O stacked into a vector: 3 entries (axial) or 6 + 9 (reflection: the two kept columns,
// then u_m u_m^T row-major). The orientation loss is the MSE between two of these.
Eigen::VectorXd orientation_representation(const Eigen::Matrix3d& w, const Symmetry& s);

// Paper Sec. V-A1: the minimum, over all matrices with the same R_O as `predicted`, of the
// mean absolute Euler-angle difference (wrapped) to `truth`. Degrees. The axial minimum is
// found by sampling every 1 deg, then refined by golden-section search to ~1e-6 deg.
double orientation_error_deg(const Eigen::Matrix3d& predicted, const Eigen::Matrix3d& truth,
                             const Symmetry& s);

// The object's main axis: the symmetry axis if axial, else the lower-numbered column R_O keeps
// (x for knives and spoons: handle to tip or bowl).
int main_axis(const Symmetry& s);

// Whether `predicted` turns the object end for end: its main axis points more than 90 deg away
// from the truth's. Such errors put grasps on the wrong part.
bool reversed_main_axis(const Eigen::Matrix3d& predicted, const Eigen::Matrix3d& truth,
                        const Symmetry& s);
// The angle between the predicted and the true main axis, degrees in [0, 180].
double main_axis_angle_deg(const Eigen::Matrix3d& predicted, const Eigen::Matrix3d& truth,
                           const Symmetry& s);

// Object-frame rotations that turn the object end for end, the identity first: half turns about
// the two axes normal to the main axis (reflection), or one about x (axial: upside down).
std::vector<Eigen::Matrix3d> end_turns(const Symmetry& s);
// The one of them that keeps the frame's third axis (neither the main axis nor a reflection's
// normal: a knife's spine side, a spoon's bowl opening; x for an axial object).
Eigen::Matrix3d upright_end_turn(const Symmetry& s);

// Mean absolute difference of the Euler angles of two matrices, degrees, each wrapped.
double euler_mae_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

}  // namespace tograsp::geometry
