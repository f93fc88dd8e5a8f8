# Where a human hand may touch each category (parts from categories.yaml).
#   realistic: the synthetic training set (paper Sec. IV: grasps that do not reflect how people
#              hold the category are rejected, e.g. none on a knife blade).
#   tasks:     the activity set, one rule per task and category.
# A rule has `touch` (every contact on these parts) or `avoid` (no contact on these), and
# optionally `region` (contacts within [from, to] of the object's extent along an axis, 0 at
# the minimum) and `approach` (the hand's palm normal, in the object frame, within
# `within_deg` of `axis`).
realistic:
  bottle: {avoid: [cap]}
  knife: {avoid: [blade_edge, blade_spine]}
  spoon: {avoid: [bowl]}
tasks:
  pour:
    bottle: {touch: [body]}
  cut:
    # Palm on the spine side of the handle: the edge points away from the palm, downwards.
    knife: {touch: [handle], approach: {axis: [0, -1, 0], within_deg: 55}}
  stir:
    # The handle's far end: the 40 % of the spoon's length nearest the handle end.
    spoon: {touch: [handle], region: {axis: x, from: 0.0, to: 0.4}}
  handover:
    bottle: {touch: [shoulder, neck, cap]}
    knife: {touch: [blade_spine, blade_edge], approach: {axis: [0, -1, 0], within_deg: 55}}
    spoon: {touch: [bowl, neck]}
