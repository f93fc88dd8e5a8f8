# A wide parallel-jaw gripper: the Robotiq 2F-140 (140 mm stroke), metres, in the frame of
# configs/gripper.yaml. Sizes rounded from the maker's public data sheet; the linkage is modelled
# as two straight fingers on a palm, as for the Franka Hand. Its TOG-S: models/togs-robotiq-2f-140.
name: robotiq-2f-140
max_opening: 0.14          # distance between the pads when open
finger_length: 0.065       # along z, from the palm's face to the fingertip
finger_width: 0.027        # along y (the pad's width)
finger_thickness: 0.012    # along x
pad_depth: 0.02            # the pads: the last 20 mm of each finger
palm: [0.15, 0.075, 0.1]   # box along x, y, z behind the fingers
max_force: 125             # N, the largest closing force
