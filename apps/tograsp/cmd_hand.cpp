// tograsp hand info | pose
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <iostream>

#include "context.hpp"
#include "tograsp/core/error.hpp"
#include "tograsp/geometry/mesh_io.hpp"
#include "tograsp/hand/graspit.hpp"
#include "tograsp/hand/hand_model.hpp"
#include "tograsp/objects/sheet.hpp"

namespace tograsp::cli {

namespace fs = std::filesystem;
using core::InputError;

namespace {

constexpr double kDeg = M_PI / 180.0;

void info(double length, const std::string& graspit_file) {
  const hand::HandModel model(length);
  std::cout << fmt::format("# Hand model ({:.0f} mm hand length)\n\n", length * 1000)
            << "| beta | joint | lower (deg) | upper (deg) |\n|---|---|---|---|\n";
  for (int i = 0; i < hand::kJoints; ++i) {
    const auto& j = hand::joints()[i];
    std::cout << fmt::format("| {} | {} | {:.0f} | {:.0f} |\n", i, j.name, j.lower / kDeg,
                             j.upper / kDeg);
  }
  static const char* const kFingers[] = {"thumb", "index", "middle", "ring", "pinky"};
  std::cout << "\n| finger | base (mm, hand frame) | segments (mm) |\n|---|---|---|\n";
  for (int f = 0; f < 5; ++f) {
    const auto& b = model.bases()[f];
    const auto& s = model.segment_lengths()[f];
    std::cout << fmt::format("| {} | ({:.1f}, {:.1f}, {:.1f}) | {:.1f}, {:.1f}, {:.1f} |\n",
                             kFingers[f], b.x() * 1000, b.y() * 1000, b.z() * 1000, s[0] * 1000,
                             s[1] * 1000, s[2] * 1000);
  }
  if (graspit_file.empty()) return;
  const hand::GraspItHand gh = hand::load_graspit_hand(graspit_file);
  const auto lengths = hand::graspit_segment_lengths(gh);
  std::cout << "\n## GraspIt! HumanHand20DOF cross-check\n\n"
            << "| GraspIt DOF | range (deg) | ours | range (deg) |\n|---|---|---|---|\n";
  for (const auto& chain : gh.chains) {
    for (const auto& j : chain) {
      const auto& o = hand::joints()[hand::graspit_dof_to_beta()[j.dof]];
      std::cout << fmt::format("| d{} (theta {}) | {:.0f} .. {:.0f} | {} | {:.0f} .. {:.0f} |\n",
                               j.dof, j.theta, j.min_deg, j.max_deg, o.name, o.lower / kDeg,
                               o.upper / kDeg);
    }
  }
  std::cout << "\n| finger | GraspIt segments (mm) | ours (mm) |\n|---|---|---|\n";
  for (std::size_t c = 0; c < lengths.size(); ++c) {
    const int f = hand::graspit_chain_fingers()[c];
    std::string g, o;
    for (std::size_t k = 0; k < lengths[c].size(); ++k) {
      g += fmt::format("{}{:.1f}", k ? ", " : "", lengths[c][k] * 1000);
      o += fmt::format("{}{:.1f}", k ? ", " : "", model.segment_lengths()[f][k] * 1000);
    }
    std::cout << fmt::format("| {} | {} | {} |\n", kFingers[f], g, o);
  }
}

// CLI11 has checked that there are 21 values.
hand::Beta parse_beta(const std::vector<double>& degrees) {
  hand::Beta b;
  for (int i = 0; i < hand::kJoints; ++i) b[i] = degrees[i] * kDeg;
  hand::HandModel::check(b, "--beta");
  return b;
}

void pose(const CLI::App& cmd, const Context& ctx, double length,
          const std::vector<double>& degrees, const fs::path& out, const std::string& png) {
  const hand::HandModel model(length);
  const hand::Beta beta = degrees.empty() ? hand::Beta::Zero() : parse_beta(degrees);
  std::vector<int> links;
  geometry::Mesh skin = model.skin(beta, &links);
  // Coloured by finger: link 0 is the palm, then three links per finger.
  skin.part_names = {"palm", "thumb", "index", "middle", "ring", "pinky"};
  for (const auto& f : skin.faces) skin.face_parts.push_back((links[f[0]] + 2) / 3);
  geometry::save_mesh(skin, out);
  fs::path settings = out;
  ctx.save_settings(cmd, settings.replace_extension(".settings.json"));
  if (!png.empty())
    objects::write_contact_sheet({{&skin, "hand", out.filename().string()}}, png, 1, 360);
  spdlog::info("wrote {} ({} vertices)", out.string(), skin.vertices.size());
}

}  // namespace

void add_hand_commands(CLI::App& app, Context& ctx) {
  CLI::App* hand = app.add_subcommand("hand", "The kinematic human hand");
  hand->require_subcommand(1);
  static double length = 0.19;
  static std::string graspit, out, png;
  static std::vector<double> beta;
  auto* inf = hand->add_subcommand("info", "DOFs, limits and segment lengths (Markdown)");
  inf->add_option("--length", length, "Hand length, wrist crease to middle fingertip (m)");
  inf->add_option("--graspit", graspit, "Also compare with GraspIt's HumanHand20DOF.xml");
  inf->callback([&ctx] { ctx.action = [] { info(length, graspit); }; });
  auto* ps = hand->add_subcommand("pose", "Write the hand skin for a joint configuration");
  ps->add_option("--length", length, "Hand length (m)");
  ps->add_option("--beta", beta,
                 "21 joint angles in degrees, in 'hand info' order (default: all 0)")
      ->expected(hand::kJoints)
      ->delimiter(',');
  ps->add_option("--out", out, "Mesh file (.obj, .ply, .stl, .glb)")->required();
  ps->add_option("--png", png, "Also a picture, coloured by link");
  ps->callback([&ctx, ps] { ctx.action = [&ctx, ps] { pose(*ps, ctx, length, beta, out, png); }; });
}

}  // namespace tograsp::cli
