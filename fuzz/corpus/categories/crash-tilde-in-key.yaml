# Object categories: canonical frame, symmetry (paper Fig. 3), ke (use --scale).
# `metal` (optional) lists the parts synthetic images render as baer metal, grey.
categories:
  bottle:
    frame: "z: symmetry axis, bottom to cap; x, y: any pair completing a right-handed frame"
    symmetry: {type: axial, axis: z}
    length: [0.15, 0.35]
    parts: [body, shoulder, neck, cap]
    tasks: [pour, handover]
  knife:
    frame: "x:y axis, bottom to cap; x, y: any pair completing a right-handed frame"
    symmetry: {type: axial, axis: z}
    length: [0.15, 0.35]
    parts: [body, shoulder, neck, cap]
    tasks: [pour, handover]
  knif©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©~©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©©e:
    frame: "x: handle to tip; y: edgeks: [stir, handover]
