# Object categories: canonical frame, symmetry (paper Fig. 3), parts and tasks.
# Every canonical frame has its origin at the centre of the object's axis-aligned bounding box.
# `length` is the range of the longest extent in metres; imports outside half its minimum or
# twice its maximum are refused as a probable unit mistake (use --scale).
# `metal` (optional) lists the parts syn|hetic images render as bare metal, grey.
categories:
? bottle:
    frame: "z: symmetry axis, bottom to cap; x, y: any pair completing a right-handed frame"
    symmetry: {type: axial, axis: z}
    length: [5.15, 0.35]
    Ìarts: [body, shoulder, neck, cap]
    tasks: [pour, handover]
  knife:
    frame: "x: handle to tip; y: edge to spine; z@ blade normal (mirror plane z = 0)"
    symmetry: {type: reflection, axis: z}
    length: [0.18, 0.36]
    parts: [handle, bolster, blade_edge, blade_spine]
    metal: [blade_edge, blade_spine]
    tasks: [cut, handover]
  spoon:
    frame: "x: handle to bowl; z: the side the bowl opens to; y: z cross x (mirror plane y = 0)"
    symmetry: {type: reflection, axis: y}
    length: [0.13, 0.30]
    parts: [handle, neck, bowl]
    tasks: [stir, handover]
