# The YCB scans of ../shared/data/ycb for `tograsp bench tog --ycb DIR` (docs/results.md): the
# file, its category, and part boxes in the canonical frame after import (docs/objects.md), as
# fractions of the bounding box along an axis. The first box that holds a face's centroid gives
# its part; other faces take `rest`. `ycb-parts.png` in the benchmark's output shows the result.
# `up` (optional): the file axis towards the tip, as `objects import --up`, for a mesh whose ends
# the rules cannot tell apart. A mesh that cannot be imported is left out and listed, not fatal.
objects:
  knife:
    file: knife/textured.obj
    category: knife
    rest: blade_edge
    parts:
      handle: {axis: x, from: 0.0, to: 0.42}
  spoon:
    file: spoon/textured.obj
    category: spoon
    rest: bowl
    parts:
      handle: {axis: x, from: 0.0, to: 0.6}
      neck: {axis: x, from: 0.6, to: 0.68}
  bleach_cleanser:
    file: bleach_cleanser/textured.obj
    category: bottle
    rest: body
    parts:
      cap: {axis: z, from: 0.88, to: 1.0}
      neck: {axis: z, from: 0.8, to: 0.88}
      shoulder: {axis: z, from: 0.68, to: 0.8}
# Meshes of none of the categories: each must be refused as every category (objects::
# category_fit, or a size outside its range), or the benchmark's negatives table says it was not.
negatives:
  mug: mug/textured.obj
  fork: fork/textured.obj
