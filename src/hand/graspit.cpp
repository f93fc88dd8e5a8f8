#include "tograsp/hand/graspit.hpp"

#include <tinyxml2.h>

#include <cmath>
#include <cstdlib>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"

namespace tograsp::hand {

using core::InputError;

namespace {
double number(const tinyxml2::XMLElement* joint, const char* name, const std::string& where) {
  const tinyxml2::XMLElement* e = joint->FirstChildElement(name);
  double v = 0;
  if (!e || e->QueryDoubleText(&v) != tinyxml2::XML_SUCCESS) {
    throw InputError(where, std::string("<joint><") + name + ">", "a number");
  }
  return v;
}
}  // namespace

GraspItHand load_graspit_hand(const std::filesystem::path& file) {
  const std::string where = file.string();
  const std::string text = core::read_file(file);
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) {
    throw InputError(where, "", std::string("well-formed XML (") + doc.ErrorStr() + ")");
  }
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) throw InputError(where, "<robot>", "a GraspIt robot file");
  GraspItHand hand;
  for (const auto* d = robot->FirstChildElement("dof"); d; d = d->NextSiblingElement("dof"))
    ++hand.dofs;
  for (const auto* c = robot->FirstChildElement("chain"); c; c = c->NextSiblingElement("chain")) {
    std::vector<GraspItJoint> chain;
    for (const auto* j = c->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
      GraspItJoint g;
      const auto* theta = j->FirstChildElement("theta");
      if (!theta || !theta->GetText())
        throw InputError(where, "<joint><theta>", "a DOF expression");
      g.theta = theta->GetText();
      if (g.theta.size() < 2 || g.theta[0] != 'd') {
        throw InputError(where, "<theta>" + g.theta, "an expression starting with d<N>");
      }
      g.dof = std::atoi(g.theta.c_str() + 1);
      g.d = number(j, "d", where);
      g.a = number(j, "a", where);
      g.alpha = number(j, "alpha", where);
      g.min_deg = number(j, "minValue", where);
      g.max_deg = number(j, "maxValue", where);
      chain.push_back(g);
    }
    hand.chains.push_back(std::move(chain));
  }
  if (hand.chains.size() != 5) {
    throw InputError(where, std::to_string(hand.chains.size()) + " <chain> elements",
                     "5 (index, middle, ring, pinky, thumb)");
  }
  return hand;
}

const std::array<int, 20>& graspit_dof_to_beta() {
  // GraspIt: index d0 abd, d1-d3 flex; middle d4-d7; ring d8-d11; pinky d12-d15;
  // thumb d16 (CMC abduction), d17 (CMC flexion), d18 (MCP), d19 (IP).
  static const std::array<int, 20> map = {6,  5,  7,  8,  10, 9,  11, 12, 14, 13,
                                          15, 16, 18, 17, 19, 20, 1,  0,  3,  4};
  return map;
}

const std::array<Finger, 5>& graspit_chain_fingers() {
  static const std::array<Finger, 5> f = {kIndex, kMiddle, kRing, kPinky, kThumb};
  return f;
}

std::vector<std::vector<double>> graspit_segment_lengths(const GraspItHand& hand) {
  std::vector<std::vector<double>> out;
  for (const auto& chain : hand.chains) {
    std::vector<double> lengths;
    for (std::size_t k = 1; k < chain.size(); ++k) {
      if (chain[k].a != 0) lengths.push_back(std::abs(chain[k].a) / 1000.0);
    }
    out.push_back(lengths);
  }
  return out;
}

}  // namespace tograsp::hand
