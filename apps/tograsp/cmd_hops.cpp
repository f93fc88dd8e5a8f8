// tograsp hops train
#include <spdlog/spdlog.h>

#include "context.hpp"
#include "tograsp/nets/hops_trainer.hpp"

namespace tograsp::cli {

void add_hops_commands(CLI::App& app, Context& ctx) {
  CLI::App* hops = app.add_subcommand("hops", "The hand-object pose and shape network");
  hops->require_subcommand(1);
  static nets::TrainOptions t;
  static std::string data, out;
  static bool no_hand = false, no_refine = false, joints = false, no_augment = false;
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
