// Human grasps on disk: one JSON line per grasp, a file per object (docs/formats.md).
#include <nlohmann/json.hpp>
#include <sstream>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/grasp/planner.hpp"

namespace tograsp::grasp {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using geometry::Pose;

nlohmann::json grasp_to_json(const HumanGrasp& g, const objects::Category& category) {
  const nlohmann::json pose = geometry::pose_to_json(g.T_object_hand);
  nlohmann::json contacts = nlohmann::json::array();
  for (const auto& c : g.contacts) {
    contacts.push_back({{"link", hand::link_names()[c.link]},
                        {"part", c.part >= 0 ? category.parts[c.part] : ""},
                        {"point", {c.point.x(), c.point.y(), c.point.z()}},
                        {"normal", {c.normal.x(), c.normal.y(), c.normal.z()}}});
  }
  return {{"T_object_hand", pose},
          {"beta", std::vector<double>(g.beta.data(), g.beta.data() + hand::kJoints)},
          {"contacts", contacts},
          {"epsilon", g.epsilon},
          {"volume", g.volume},
          {"energy", g.energy},
          {"penetration_m", g.penetration},
          {"attempt", g.attempt}};
}

HumanGrasp grasp_from_json(const nlohmann::json& j, const objects::Category& category,
                           const std::string& where) {
  HumanGrasp g;
  try {
    const auto rows = j.at("T_object_hand").get<std::vector<std::vector<double>>>();
    if (rows.size() != 4) throw core::InputError(where, "T_object_hand", "4 rows");
    Eigen::Matrix4d t;
    for (int r = 0; r < 4; ++r) {
      if (rows[r].size() != 4) throw core::InputError(where, "T_object_hand", "4 columns");
      for (int c = 0; c < 4; ++c) t(r, c) = rows[r][c];
    }
    g.T_object_hand.matrix() = t;
    const auto beta = j.at("beta").get<std::vector<double>>();
    if (beta.size() != static_cast<std::size_t>(hand::kJoints))
      throw core::InputError(where, "beta", "21 angles");
    for (int i = 0; i < hand::kJoints; ++i) g.beta[i] = beta[i];
    for (const auto& c : j.at("contacts")) {
      Contact k;
      const auto p = c.at("point").get<std::vector<double>>(),
                 n = c.at("normal").get<std::vector<double>>();
      if (p.size() != 3 || n.size() != 3)
        throw core::InputError(where, "contact", "3-D point and normal");
      k.point = Vector3d(p[0], p[1], p[2]);
      k.normal = Vector3d(n[0], n[1], n[2]);
      const std::string link = c.at("link").get<std::string>(),
                        part = c.at("part").get<std::string>();
      const auto& links = hand::link_names();
      const auto it = std::find(links.begin(), links.end(), link);
      if (it == links.end())
        throw core::InputError(where, "contact link '" + link + "'", "a hand link name");
      k.link = static_cast<int>(it - links.begin());
      k.part = part.empty() ? -1 : category.part_index(part, where);
      g.contacts.push_back(k);
    }
    g.epsilon = j.at("epsilon").get<double>();
    g.volume = j.at("volume").get<double>();
    g.energy = j.at("energy").get<double>();
    g.penetration = j.at("penetration_m").get<double>();
    g.attempt = j.at("attempt").get<int>();
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError(where, "grasp record",
                           std::string("the documented fields (") + e.what() + ")");
  }
  return g;
}

std::vector<std::filesystem::path> grasp_files(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw core::InputError(dir.string(), "", "a grasp directory (from 'grasps plan')");
  }
  std::vector<std::filesystem::path> files;
  for (const auto& f : std::filesystem::recursive_directory_iterator(dir)) {
    if (f.is_regular_file() && f.path().extension() == ".jsonl" &&
        !core::is_temporary_name(f.path())) {
      files.push_back(f.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<HumanGrasp> read_grasps(const std::filesystem::path& file,
                                    const objects::Category& category, std::string* rule) {
  std::vector<HumanGrasp> out;
  std::istringstream in(core::read_file(file));
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    const std::string where = file.string() + ":" + std::to_string(n);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
      if (rule) *rule = j.at("rule").get<std::string>();
    } catch (const nlohmann::json::exception& e) {
      throw core::InputError(where, "", std::string("a JSON grasp record (") + e.what() + ")");
    }
    out.push_back(grasp_from_json(j, category, where));
  }
  return out;
}

}  // namespace tograsp::grasp
