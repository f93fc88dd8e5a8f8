# tograsp demo: every built stage at small scale. Relative paths are relative to this file.
objects:
  per_category: 10        # procedural objects per category (bottle, knife, spoon)
  sheet_columns: 10
grasps:
  per_object: 4           # realistic human grasps per object (the synthetic set's)
  task_per_object: 4      # task grasps per test-split object and task (the activity set's)
synth:
  count: 512             # synthetic HOPS samples from the realistic grasps
hops:
  epochs: 3               # HOPS training epochs on the synthetic samples (a smoke run)
  batch: 32
seg:
  epochs: 8               # segmentation network epochs on the synthetic samples (pre-processing)
  batch: 16
tog:
  stability_per_object: 20  # MuJoCo-labelled candidate grasps per object (TOG-S training data)
  epochs: 3                 # TOG-S and TOG-T epochs
