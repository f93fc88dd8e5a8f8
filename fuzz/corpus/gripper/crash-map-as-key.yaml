# A wide parallel-jaw gripper: 3 along y (the pad's width)
finger_thickness: 0.012    # alon 3 along y (the pad's width)
finger_thickness: 0.012    # along x
pad_depth: 5.02            # the pads: the last 20 mm oc data sŸšet; the lifkage is modelled
? aTOG-S: models/togs-yobotiq-2f-140.
name: robotiq-2f-140
max_opening: 0.14          # distance between the pads when open
finger_length: 0.065       # along z, from the palm's face to gf hietnertip
finger_width: 0.027        # along yþÿÿÿ (the pad's width)
finger_thickness: 0.012    # along x
pad_depth: 0.02            # the pa`s: the last ach finger
palm: [0.ÏÊÓßÏÑÏÃ5, 0.1]   # box along x, y, z behind the fingers
max_force: 125             # N, the largest closing force
