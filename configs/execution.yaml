# How a calibrated arm executes a chosen grasp (sim/execution.hpp, bench tog, stability labels).
# The grasp lands off the chosen pose, relative to the object, by a normal error per axis of the
# gripper frame (translation, and a rotation about the TCP), and the pads meet the object with
# a friction drawn from a range. The numbers: an eye-to-hand depth camera on a hand-eye
# calibrated arm. Hand-eye calibration leaves 1-2 mm and about 1 deg; a structured-light or
# stereo depth camera at 0.5-0.8 m adds 1-2 mm of depth bias on a segmented object and the
# object's pose from a partial view a degree or two; the arm's own repeatability (0.1 mm on a
# Franka) is negligible beside them. Hence 2 mm and 2 deg per axis (3.5 mm and 3.5 deg in all,
# one sigma). Rubber pads on plastic, metal and glazed ceramic: friction 0.6-1.0 (the single
# trial's 1.0 at the top).
translation_sd: 0.002      # m, per axis of the gripper frame
rotation_sd_deg: 2.0       # deg, about each axis of the gripper frame, through the TCP
friction: [0.6, 1.0]       # pads on the object, uniform
