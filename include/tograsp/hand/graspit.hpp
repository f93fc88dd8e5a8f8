#pragma once
// Reading GraspIt!'s human hand model (HumanHand20DOF.xml) to cross-check ours: its 20 DOFs
// mapped onto our 21 (docs/hand.md), its phalanx lengths and joint ranges.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "tograsp/hand/hand_model.hpp"

namespace tograsp::hand {

struct GraspItJoint {
  std::string theta;               // e.g. "d17+49.5": the DOF it follows and an offset in degrees
  int dof = -1;                    // the d<N> index
  double d = 0, a = 0, alpha = 0;  // Denavit-Hartenberg, millimetres / degrees
  double min_deg = 0, max_deg = 0;
};

struct GraspItHand {
  std::vector<std::vector<GraspItJoint>> chains;  // index, middle, ring, pinky, thumb
  int dofs = 0;
};

// Parses the robot file (tinyxml2). Throws InputError naming the file and element.
GraspItHand load_graspit_hand(const std::filesystem::path& file);

// Our beta index for each GraspIt DOF d0..d19 (our thumb_cmc_rot has no counterpart).
const std::array<int, 20>& graspit_dof_to_beta();

// Our finger of each GraspIt chain, in file order.
const std::array<Finger, 5>& graspit_chain_fingers();

// Phalanx lengths (m) that the DH parameters give: per chain, |a| of the joints after the
// first (fingers: proximal, middle, distal; thumb: metacarpal, proximal).
std::vector<std::vector<double>> graspit_segment_lengths(const GraspItHand& hand);

}  // namespace tograsp::hand
