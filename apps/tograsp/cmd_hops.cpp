// tograsp hops train
#include <spdlog/spdlog.h>

#include <fmt/format.h>
#include "context.hpp"

#include <iostream>
#include <nlohmann/json.hpp>

#include "tograsp/core/error.hpp"
#include "tograsp/core/files.hpp"
#include "tograsp/nets/hops_eval.hpp"
#include "tograsp/nets/hops_trainer.hpp"

namespace tograsp::cli {

namespace {

// Tables shaped like the paper's: one column per model (name=dir), one row per category.
void eval(const CLI::App& cmd, const Context& ctx, const std::vector<std::string>& models,
          const std::string& data, const std::string& split, const std::string& out) {
  std::vector<std::pair<std::string, std::map<std::string, nets::HopsMetrics>>> results;
  for (const auto& m : models) {
    const auto eq = m.find('=');
    const std::string name =
        eq == std::string::npos ? std::filesystem::path(m).filename().string() : m.substr(0, eq);
    const std::string dir = eq == std::string::npos ? m : m.substr(eq + 1);
    results.emplace_back(name, nets::evaluate_hops({dir, data, split}));
  }
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, per_cat] : results) {
    for (const auto& [cat, r] : per_cat) {
      j[name][cat] = {{"samples", r.samples},
                      {"object_position_mm", r.object_position_mm},
                      {"object_orientation_deg", r.object_orientation_deg},
                      {"shape_f1", r.shape_f1},
                      {"hand_position_mm", r.hand_position_mm},
                      {"hand_orientation_deg", r.hand_orientation_deg},
                      {"joint_mae_deg", r.joint_mae_deg},
                      {"hp_error_mm", r.hp_error_mm}};
    }
  }
  std::string md = fmt::format("# HOPS evaluation on the {} split of {}\n", split, data);
  auto table = [&](const std::string& title,
                   const std::vector<std::pair<std::string, std::string>>& cols) {
    md += "\n## " + title + "\n\n| category |";
    for (const auto& [name, per_cat] : results) {
      for (const auto& c : cols) md += " " + name + " " + c.second + " |";
    }
    md += "\n|---|";
    for (std::size_t k = 0; k < results.size() * cols.size(); ++k) md += "---|";
    md += "\n";
    for (const auto& [cat, unused] : results.front().second) {
      md += "| " + cat + " |";
      for (const auto& [name, per_cat] : results) {
        for (const auto& c : cols) {
          md += per_cat.count(cat) ? fmt::format(" {:.2f} |", j[name][cat][c.first].get<double>())
                                   : " - |";
        }
      }
      md += "\n";
    }
  };
  table("Object pose (paper Figs. 5 and 8)",
        {{"object_position_mm", "position (mm)"}, {"object_orientation_deg", "orientation (deg)"}});
  table("Shape retrieval F1 (paper Fig. 6)", {{"shape_f1", "F1"}});
  table("Hand (paper Fig. 7)", {{"hp_error_mm", "HP error (mm)"},
                                {"joint_mae_deg", "joints (deg)"},
                                {"hand_orientation_deg", "orientation (deg)"}});
  core::write_file_atomic(std::filesystem::path(out) / "eval.json", j.dump(1) + "\n");
  core::write_file_atomic(std::filesystem::path(out) / "eval.md", md);
  ctx.save_settings(cmd, std::filesystem::path(out) / "settings-eval.json");
  std::cout << md;
}

}  // namespace

void add_hops_commands(CLI::App& app, Context& ctx) {
  CLI::App* hops = app.add_subcommand("hops", "The hand-object pose and shape network");
  hops->require_subcommand(1);
  static nets::TrainOptions t;
  static std::string data, out;
  static bool no_hand = false, no_refine = false, joints = false, no_augment = false;
  static std::vector<std::string> models;
  static std::string split = "test", eval_out;
  auto* ev = hops->add_subcommand(
      "eval", "The paper's metrics per category, one column per model (Markdown + JSON)");
  ev->add_option("--model", models, "Model directory, optionally name=dir (repeatable)")
      ->required();
  ev->add_option("--data", data, "Dataset directory")->required();
  ev->add_option("--split", split, "Split to evaluate");
  ev->add_option("--out", eval_out, "Output directory")->required();
  ev->callback(
      [&ctx, ev] { ctx.action = [&ctx, ev] { eval(*ev, ctx, models, data, split, eval_out); }; });

  auto* tr = hops->add_subcommand(
      "train", "Train on a synthetic dataset (checkpoints, curve, metrics in --out)");
  tr->add_option("--data", data, "Dataset directory (from 'synth generate')")->required();
  tr->add_option("--out", out, "Model directory")->required();
  tr->add_option("--epochs", t.epochs, "Epochs");
  tr->add_option("--batch", t.batch_size, "Batch size")->check(CLI::Range(1, 4096));
  tr->add_option("--lr", t.learning_rate, "Adam learning rate");
  tr->add_flag("--resume", t.resume, "Continue from the last checkpoint in --out");
  tr->add_flag("--no-augment", no_augment, "No colour or box jitter");
  tr->add_flag("--no-hand-input", no_hand,
               "Ablation (Fig. 5): the object predictor without the hand");
  tr->add_flag("--no-refinement", no_refine,
               "Ablation (Fig. 7): no object-informed hand refinement");
  tr->add_flag("--hand-joints", joints,
               "Ablation (Fig. 8): H-JP, joint positions as the hand input");
  tr->callback([&ctx, tr] {
    ctx.action = [&ctx, tr] {
      t.data = data;
      t.out = out;
      t.seed = ctx.seed;
      t.augment = !no_augment;
      t.network.object_uses_hand = !no_hand;
      t.network.hand_refinement = !no_refine;
      t.network.hand_as_joints = joints;
      const auto s = nets::train_hops(t);
      ctx.save_settings(*tr, std::filesystem::path(out) / "settings.json");
      spdlog::info("{} epochs, last train loss {:.4f}, validation {:.4f}, {:.1f} samples/s",
                   s.epochs_run, s.last_train_loss, s.last_val_loss, s.samples_per_second);
    };
  });
}

}  // namespace tograsp::cli
