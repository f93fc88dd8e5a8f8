# Human hand defaults. Postures are beta in degrees, in 'tograsp hand info' order:
# thumb cmc_flex cmc_abd cmc_rot mcp ip | index mcp abd pip dip | middle … | ring … | pinky …
# They are canonical grasps of the Feix et al. GRASP taxonomy, set by hand on our model; the
# eigengrasps are their principal components (docs/grasps.md).
hand_length: 0.19
eigengrasps: 3
postures:
  open:              [ 0,  0,  0,  0,  0,   0,  0,  0,  0,   0, 0,  0,  0,   0, 0,  0,  0,   0, 0,  0,  0]
  large_diameter:    [30, 40, 10, 15, 15,  35, -5, 40, 25,  35, 0, 40, 25,  35, 3, 40, 25,  35, 6, 40, 25]
  medium_wrap:       [35, 40, 10, 20, 25,  50, -3, 60, 40,  50, 0, 60, 40,  50, 2, 60, 40,  50, 4, 60, 40]
  small_diameter:    [40, 45, 15, 30, 35,  60, -2, 80, 50,  60, 0, 80, 50,  60, 2, 80, 50,  60, 3, 80, 50]
  power_sphere:      [30, 50, 20, 20, 20,  40,-12, 45, 30,  40, 0, 45, 30,  40,10, 45, 30,  40,20, 45, 30]
  precision_sphere:  [35, 50, 25, 15, 20,  30,-12, 40, 30,  30, 0, 40, 30,  30,10, 40, 30,  30,18, 40, 30]
  tripod:            [40, 45, 25, 20, 30,  45, -5, 45, 30,  45, 2, 45, 30,  60, 0, 80, 50,  60, 0, 80, 50]
  palmar_pinch:      [45, 40, 20, 20, 25,  40, -5, 40, 30,  70, 0, 90, 60,  70, 0, 90, 60,  70, 0, 90, 60]
  lateral_pinch:     [10, 10,  0, 15, 20,  60,  0, 70, 40,  70, 0, 85, 55,  70, 0, 85, 55,  70, 0, 85, 55]
  extension:         [20, 50,  0,  5,  5,  30,  0,  5,  5,  30, 0,  5,  5,  30, 0,  5,  5,  30, 0,  5,  5]
