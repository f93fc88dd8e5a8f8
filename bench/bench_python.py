"""The Python call's overhead over the C++ work it runs (issue: <= 5 %), on the robot side's
real bench view (the Clorox Kinect cloud, as bench_robot's BM_RealCloud).

    PYTHONPATH=build/python python3 bench/bench_python.py [../shared/data]

Per call: the wall time of `Models.grasp` in Python, against the sum of the per-stage seconds
the C++ side measures inside it (the arrays into a view, tag, segmentation, scoring,
selection). The difference is what the binding costs: argument checks, the array conversions
and the result's objects.
"""
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import tograsp

data = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).resolve().parents[2] / "shared" / "data")
cloud = data / "pcd" / "milk_cartoon_all_small_clorox.pcd"
if not cloud.exists():
    print(f"bench_python: no {cloud}: skipped")
    sys.exit(0)
import open3d as o3d  # noqa: E402 (only to read the cloud)

pcd = o3d.io.read_point_cloud(str(cloud), remove_nan_points=False, remove_infinite_points=False)
points = np.asarray(pcd.points, dtype=np.float32).reshape(480, 640, 3)
colours = np.asarray(pcd.colors).reshape(480, 640, 3)
roi = [0.1, -0.5, 0.6, 0.45, 0.2, 1.3]
models = tograsp.Models()
models.grasp(points, colors=colours, task="pour", roi=roi)  # the models load once
walls, cpp = [], []
for _ in range(7):
    t0 = time.perf_counter()
    r = models.grasp(points, colors=colours, task="pour", roi=roi)
    walls.append(time.perf_counter() - t0)
    cpp.append(sum(r.seconds.values()))
over = [w - c for w, c in zip(walls, cpp)]
m = statistics.median
print("| view | calls | Python wall (s) | C++ stages (s) | overhead (ms) | overhead |")
print("|---|---|---|---|---|---|")
print(f"| Clorox, 640 x 480 organised, colours | {len(walls)} | {m(walls):.3f} | {m(cpp):.3f} | "
      f"{1e3 * m(over):.1f} (min {1e3 * min(over):.1f}, max {1e3 * max(over):.1f}) | "
      f"{100 * m(over) / m(cpp):.1f} % |")
