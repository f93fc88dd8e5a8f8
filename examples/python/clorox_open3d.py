"""The real Clorox cloud through tograsp from Python, shown with Open3D.

    PYTHONPATH=build/python xvfb-run -a python3 examples/python/clorox_open3d.py \
        ../shared/data/pcd/milk_cartoon_all_small_clorox.pcd clorox-pour.png

Reads the Kinect scene with Open3D (organised: NaN points kept, so the grid stays 640 x 480),
asks for `pour` grasps on the Clorox bottle with the Robotiq 2F-140 (the Franka Hand's 8 cm
cannot close on its 12 cm body), and draws the cloud and the chosen grippers' outlines, best in green,
in Open3D's window, saved to a PNG. Open3D's Filament renderer needs EGL, which Debian's build
lacks; its legacy window runs under Xvfb (xvfb-run), on any machine without a display.
"""
import sys
from pathlib import Path

import numpy as np
import open3d as o3d

import tograsp

REPO = Path(__file__).resolve().parents[2]


def gripper_lines(gripper, grasp, colour):
    """The gripper's palm and fingers as box outlines at the grasp's pose and opening."""
    lines = o3d.geometry.LineSet()
    for centre, half in gripper.boxes(grasp.opening):
        box = o3d.geometry.OrientedBoundingBox(centre, np.eye(3), 2 * half)
        box.color = colour  # Open3D 0.16 leaves a new box's colour uninitialised
        lines += o3d.geometry.LineSet.create_from_oriented_bounding_box(box)
    lines.transform(grasp.pose)
    lines.paint_uniform_color(colour)
    return lines


def main(cloud_file, png):
    pcd = o3d.io.read_point_cloud(str(cloud_file), remove_nan_points=False,
                                  remove_infinite_points=False)
    points = np.asarray(pcd.points, dtype=np.float32).reshape(480, 640, 3)
    colours = np.asarray(pcd.colors).reshape(480, 640, 3)
    gripper = tograsp.Gripper(REPO / "configs" / "gripper-robotiq-2f-140.yaml")
    models = tograsp.Models()
    result = models.grasp(points, colors=colours, task="pour", gripper=gripper,
                          roi=[0.1, -0.5, 0.6, 0.45, 0.2, 1.3], fallback=True)
    print(result)
    for stage, s in result.seconds.items():
        print(f"  {stage:14s} {s:6.3f} s")
    for k, g in enumerate(result):
        print(f"  #{k + 1}: task {g.task:.2f}, stability {g.stability:.2f}, "
              f"opening {g.opening * 1e3:.0f} mm, TCP {np.round(g.pose[:3, 3], 3)} m")

    shown = pcd.remove_non_finite_points()
    vis = o3d.visualization.Visualizer()
    vis.create_window(visible=False, width=960, height=720)
    vis.add_geometry(shown)
    for k, g in enumerate(result):
        vis.add_geometry(gripper_lines(gripper, g, [0.0, 0.8, 0.1] if k == 0 else [1.0, 0.5, 0.0]))
    view = vis.get_view_control()
    centre = result.T_input_camera @ result.T_camera_object[:, 3]
    view.set_lookat(centre[:3])
    view.set_front([0.25, 0.15, 1.0])  # the cloud's frame is OpenGL's: the camera looks along -z
    view.set_up([0.0, 1.0, 0.0])
    view.set_zoom(0.12)
    options = vis.get_render_option()
    options.point_size = 3.0
    options.line_width = 4.0  # where the driver allows; Mesa's llvmpipe draws 1 pixel
    vis.poll_events()
    vis.update_renderer()
    vis.capture_screen_image(str(png), do_render=True)
    vis.destroy_window()
    print(f"wrote {png}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(Path(sys.argv[1]), Path(sys.argv[2]))
