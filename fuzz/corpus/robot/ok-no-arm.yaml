T_base_camera: [1, 0, 0, 0.5,
                0, -0.573576, 0.819152, -0.5,
                0, -0.819152, -0.573576, 0.6,
                0, 0, 0, 1]
workspace: [-0.2, -0.7, -0.1, 1.0, 0.7, 0.9]   # TCP box in the base frame: min x y z, max x y z
approach_axis: [0, 0, -1]                      # from above ...
approach_cone_deg: 70                          # ... within 70 degrees
T_tip_tcp: [1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0.10,  0, 0, 0, 1]   # TCP 10 cm beyond the flange
