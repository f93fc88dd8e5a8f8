#pragma once
// The counts of `tograsp demo` (configs/demo.yaml): how much each stage makes and trains.
#include "tograsp/core/config.hpp"

namespace tograsp::cli {

struct DemoConfig {
  int per_category = 10;
  int sheet_columns = 10;
  int grasps_per_object = 4;
  int task_grasps_per_object = 4;
  int synth_count = 512;
  int hops_epochs = 3, hops_batch = 32;
  int seg_epochs = 8, seg_batch = 16;
  int stability_per_object = 20, tog_epochs = 3;
};

// Throws InputError naming the file and key for an unknown key or a count below 1.
DemoConfig read_demo_config(const core::Config& cfg);

}  // namespace tograsp::cli
