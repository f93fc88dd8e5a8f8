"""The shape of a ROS 2 subscriber's callback around tograsp, without ROS.

A node would convert its sensor_msgs/PointCloud2 to an (H, W, 3) float32 array (e.g. with
sensor_msgs_py.point_cloud2.read_points_numpy) and call `on_cloud` from its callback; the
models load once, at start-up, and the GIL is released while grasps are computed, so the
node's executor keeps spinning. Here the "message" is a PCD file read with Open3D:

    PYTHONPATH=build/python python3 examples/python/ros_callback.py \
        ../shared/data/pcd/milk_cartoon_all_small_clorox.pcd
"""
import sys
from pathlib import Path

import numpy as np

import tograsp

MODELS = tograsp.Models()  # loaded once per process; each task's networks on first use
# The Clorox bottle's body is wider than the Franka Hand's 8 cm: a 14 cm gripper.
GRIPPER = tograsp.Gripper(Path(__file__).resolve().parents[2] / "configs" /
                          "gripper-robotiq-2f-140.yaml")


def on_cloud(points, task="pour", roi=None):
    """An organised cloud (H, W, 3), camera frame, metres -> [(4x4 pose, opening m, score)],
    best first; [] when no grasp is valid."""
    try:
        # fallback: with no grasp both networks accept, the best task-suitable ones (flagged).
        result = MODELS.grasp(points, task=task, roi=roi, cluster=roi is None, top=3,
                              gripper=GRIPPER, fallback=True)
    except ValueError as e:  # a bad view: log it and wait for the next one
        print(f"no grasps: {e}", file=sys.stderr)
        return []
    return [(g.pose, g.opening, g.score) for g in result]


if __name__ == "__main__":
    import open3d as o3d

    pcd = o3d.io.read_point_cloud(sys.argv[1], remove_nan_points=False,
                                  remove_infinite_points=False)
    cloud = np.asarray(pcd.points, dtype=np.float32).reshape(480, 640, 3)
    for pose, opening, score in on_cloud(cloud, roi=[0.1, -0.5, 0.6, 0.45, 0.2, 1.3]):
        print(f"score {score:.2f}, opening {opening * 1e3:.0f} mm, TCP {np.round(pose[:3, 3], 3)}")
    print(f"{len(on_cloud(cloud[:2]))} grasps from the view's first two rows (no points: logged)")
