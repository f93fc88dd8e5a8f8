#pragma once
// Simulated RGB-D views for tests, the demo and the benchmark: a table, an AprilTag lying on it
// and an object standing next to the tag in its canonical orientation (the paper's setup, Sec.
// V-C), or on a rest above it, ray-cast with the renderer. World frame = the tag frame; the table
// top is z = 0.
#include <cstdint>
#include <string>

#include "tograsp/geometry/mesh.hpp"
#include "tograsp/robot/view.hpp"

namespace tograsp::robot {

struct SceneOptions {
  std::string family = "tag36h11";
  int tag_id = 0;
  double tag_size = 0.06;                                // black square edge, m
  Eigen::Vector2d object_at = Eigen::Vector2d(0, 0.15);  // object's footprint centre, tag frame
  double yaw_deg = 0;                                    // the object turned about z
  // > 0: the object lies on a rest this high (m), a block 3 cm long and 1 cm wide under the
  // middle of its bounding box along its x axis, both ends overhanging (a knife or spoon rest).
  double rest_height = 0;
  // The camera around the scene; farther than `distance` (m) when the whole object and tag
  // would not fit the image with a 5 % border.
  double distance = 0.6, elevation_deg = 55, azimuth_deg = -90;
  int width = 640, height = 480;
  double fov_deg = 58;     // horizontal
  double depth_noise = 0;  // standard deviation of the depth, m
};

// Instance labels of SimulatedView::frame.label.
inline constexpr int kTableLabel = 1, kTagLabel = 2, kObjectLabel = 3, kRestLabel = 4;

struct SimulatedView {
  View view;
  render::Frame frame;
  geometry::Pose T_camera_tag, T_camera_object;  // object: the mesh's own frame
  Eigen::Vector4d table;  // plane n.x + d = 0 in the camera frame, n towards the camera
};

// Throws InputError for an invalid mesh or options (unknown family, bad sizes).
SimulatedView simulate_view(const geometry::Mesh& object, const SceneOptions& options,
                            std::uint64_t seed);

}  // namespace tograsp::robot
