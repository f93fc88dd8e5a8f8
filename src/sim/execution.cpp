#include "tograsp/sim/execution.hpp"

#include <fmt/format.h>

#include <cmath>

#include "tograsp/core/error.hpp"
#include "tograsp/core/parallel.hpp"
#include "tograsp_builtin_configs.hpp"

namespace tograsp::sim {

using core::InputError;
using Eigen::Vector3d;

ErrorModel ErrorModel::from_config(const core::Config& c) {
  c.check_keys({"translation_sd", "rotation_sd_deg", "friction"});
  ErrorModel m;
  m.translation_sd = c.get<double>("translation_sd");
  m.rotation_sd_deg = c.get<double>("rotation_sd_deg");
  // Spreads of a few centimetres or tens of degrees are no calibrated robot's.
  if (!(m.translation_sd >= 0 && m.translation_sd <= 0.05))
    throw InputError(c.where("translation_sd"), fmt::format("{}", m.translation_sd),
                     "a spread in [0, 0.05] m");
  if (!(m.rotation_sd_deg >= 0 && m.rotation_sd_deg <= 30))
    throw InputError(c.where("rotation_sd_deg"), fmt::format("{}", m.rotation_sd_deg),
                     "a spread in [0, 30] degrees");
  const auto f = c.get<std::vector<double>>("friction");
  if (f.size() != 2 || !(f[0] > 0 && f[0] <= f[1] && f[1] <= 10))
    throw InputError(c.where("friction"), "", "[min, max] with 0 < min <= max <= 10");
  m.friction_min = f[0], m.friction_max = f[1];
  return m;
}

ErrorModel ErrorModel::builtin() {
  static const ErrorModel m =
      from_config(core::Config::parse(builtin_configs::kExecution, "<builtin>/execution.yaml"));
  return m;
}

ErrorModel ErrorModel::load(const std::filesystem::path& file) {
  if (file.empty()) return builtin();
  if (!std::filesystem::is_regular_file(file))
    throw InputError(file.string(), "", "an execution error YAML file (configs/execution.yaml)");
  return from_config(core::Config::load(file));
}

nlohmann::json ErrorModel::to_json() const {
  return {{"translation_sd", translation_sd},
          {"rotation_sd_deg", rotation_sd_deg},
          {"friction", {friction_min, friction_max}}};
}

std::vector<Perturbation> draw_perturbations(const ErrorModel& m, int count, core::Rng& rng) {
  std::vector<Perturbation> out(static_cast<std::size_t>(std::max(count, 0)));
  const double r = m.rotation_sd_deg * M_PI / 180;
  for (auto& p : out) {
    // Every draw takes the same numbers from the stream, zero spreads included: the draws of
    // one model do not shift when another's spread is changed.
    const Vector3d t(rng.normal(0, 1), rng.normal(0, 1), rng.normal(0, 1));
    const Vector3d w(rng.normal(0, 1), rng.normal(0, 1), rng.normal(0, 1));
    const double u = rng.uniform();
    p.delta.translation() = m.translation_sd * t;
    const Vector3d a = r * w;
    if (a.norm() > 0) p.delta.linear() = Eigen::AngleAxisd(a.norm(), a.normalized()).matrix();
    p.friction = m.friction_min + u * (m.friction_max - m.friction_min);
  }
  return out;
}

geometry::Pose perturbed(const geometry::Pose& chosen, const Perturbation& p) {
  return chosen * p.delta;
}

std::vector<char> robust_lift(const LiftTrial& trial, const geometry::Pose& chosen,
                              const std::vector<Perturbation>& perturbations) {
  std::vector<char> held(perturbations.size(), 0);
  core::parallel_for(perturbations.size(), [&](std::size_t k) {
    held[k] = trial.run(perturbed(chosen, perturbations[k]), perturbations[k].friction).stable;
  });
  return held;
}

double robust_antipodal(const geometry::Mesh& mesh, const geometry::Pose& chosen,
                        const grasp::Gripper& gripper,
                        const std::vector<Perturbation>& perturbations, double cone_scale) {
  if (perturbations.empty()) return 0;
  int n = 0;
  for (const auto& p : perturbations)
    n += antipodal(mesh, perturbed(chosen, p), gripper, cone_scale * p.friction).stable;
  return static_cast<double>(n) / static_cast<double>(perturbations.size());
}

}  // namespace tograsp::sim
