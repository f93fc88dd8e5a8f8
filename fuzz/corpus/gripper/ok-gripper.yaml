# The default parallel-jaw gripper of TOG-S and the robot side: the Franka Hand, metres. Frame (docs/grasps.md):
# z the approach, x the closing direction (fingers move along +-x), origin the tool centre
# point (TCP), midway between the fingertip pads.
name: franka-hand         # TOG-S and stability labels of other grippers carry their name
max_opening: 0.08          # distance between the pads when open
finger_length: 0.045       # along z, from the palm's face to the fingertip
finger_width: 0.02         # along y
finger_thickness: 0.01     # along x
pad_depth: 0.015           # the pads: the last 15 mm of each finger, centred 7.5 mm behind the TCP
palm: [0.06, 0.2, 0.05]    # box along x, y, z behind the fingers
max_force: 70              # N, closing force
