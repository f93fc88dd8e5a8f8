"""The Python module against the CLI on the same inputs, its errors, its arrays, its GIL.

Run by CTest (python.pytest) with PYTHONPATH=build/python and TOGRASP_CLI set to the built
`tograsp`; tests that need ../shared/data or the MediaPipe models skip without them.
"""
import json
import os
import shutil
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

import tograsp

CLI = os.environ.get("TOGRASP_CLI", "tograsp")
DATA = Path(os.environ.get("TOGRASP_DATA", "/nonexistent"))
MODELS = Path(__file__).resolve().parents[2] / "models"


def cli(*args, cwd=None):
    """Runs the CLI; returns its stderr. Fails the test on a non-zero exit."""
    r = subprocess.run([CLI, "--log-level", "warn", *map(str, args)], capture_output=True,
                       text=True, cwd=cwd)
    assert r.returncode == 0, r.stderr
    return r.stderr


def bottle_scene(radius=0.035, width=200, height=150):
    """An organised cloud (camera frame, metres, NaN where nothing is hit) of a table and a
    bottle standing on it (a cylinder 14 cm tall, a 2.6 cm neck up to 20 cm), seen from 55 cm,
    45 degrees down; and a box around the bottle in the camera frame."""
    f = 170.0
    cam = np.array([0.0, -0.4, 0.4])  # world: table z = 0, cylinder axis the z axis
    look = np.array([0.0, 0.0, 0.08]) - cam
    z = look / np.linalg.norm(look)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    R = np.stack([x, y, z], axis=1)  # world from camera
    u, v = np.meshgrid(np.arange(width) - width / 2 + 0.5, np.arange(height) - height / 2 + 0.5)
    d = (R @ np.stack([u / f, v / f, np.ones_like(u)], axis=-1)[..., None])[..., 0]
    t = np.full(u.shape, np.inf)
    plane = -cam[2] / d[..., 2]
    t = np.where(plane > 0, plane, t)
    def cylinder(t, r, z0, z1):  # the nearer of t and the hits on a closed upright cylinder
        a = d[..., 0] ** 2 + d[..., 1] ** 2
        b = 2 * (cam[0] * d[..., 0] + cam[1] * d[..., 1])
        c = cam[0] ** 2 + cam[1] ** 2 - r * r
        disc = b * b - 4 * a * c
        side = (-b - np.sqrt(np.maximum(disc, 0))) / (2 * a)
        zs = cam[2] + side * d[..., 2]
        t = np.where((disc > 0) & (side > 0) & (zs > z0) & (zs < z1), np.minimum(t, side), t)
        top = (z1 - cam[2]) / d[..., 2]
        pt = cam + top[..., None] * d
        return np.where((top > 0) & (pt[..., 0] ** 2 + pt[..., 1] ** 2 < r * r),
                        np.minimum(t, top), t)

    h = 0.2
    t = cylinder(cylinder(t, radius, 0.0, 0.14), 0.013, 0.14, h)  # body, then neck
    world = cam + np.where(np.isfinite(t), t, np.nan)[..., None] * d
    points = ((world - cam) @ R).astype(np.float32)
    corners = np.array([[sx * 0.06, sy * 0.06, sz] for sx in (-1, 1) for sy in (-1, 1)
                        for sz in (-0.01, h + 0.02)])
    cc = (corners - cam) @ R
    return points, [*cc.min(axis=0), *cc.max(axis=0)]


def write_pcd(points, path):
    h, w, _ = points.shape
    with open(path, "w") as f:
        f.write("VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                f"WIDTH {w}\nHEIGHT {h}\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {w * h}\nDATA ascii\n")
        np.savetxt(f, points.reshape(-1, 3), fmt="%.9g")


@pytest.fixture(scope="module")
def models():
    return tograsp.Models()


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    """Three procedural objects per category, as models/library makes them (ids ending in 1:
    the test split)."""
    lib = tmp_path_factory.mktemp("lib") / "lib"
    cli("objects", "generate", "--count", 3, "--out", lib)
    return lib


@pytest.fixture(scope="module")
def scene():
    return bottle_scene()


# The tests that compare grasps ask for a bottle handover: the 7 cm body has no stable pour
# grasp for the Franka Hand's 80 mm (the release TOG-T marks only the body for pour).
def test_grasp_equals_the_cli(models, scene, tmp_path):
    points, roi = scene
    write_pcd(points, tmp_path / "scene.pcd")
    box = ",".join(f"{v:.9g}" for v in roi)
    cli("grasp", "--cloud", tmp_path / "scene.pcd", "--roi", box, "--task", "handover",
        "--category", "bottle", "--out", tmp_path / "out")
    ref = json.loads((tmp_path / "out" / "grasps.json").read_text())
    roi = [float(v) for v in box.split(",")]
    got = models.grasp(points, task="handover", category="bottle", roi=roi)
    assert got.category == ref["category"] == "bottle"
    assert dict(got.counts) == ref["counts"]
    assert got.counts["candidates"] > 500
    assert len(got) == len(ref["grasps"]) > 0
    for g, r in zip(got, ref["grasps"]):
        assert np.allclose(g.T_camera_gripper, np.array(r["T_camera_gripper"]), atol=1e-6)
        assert g.task == pytest.approx(r["task_score"], abs=1e-5)
        assert g.stability == pytest.approx(r["stability"], abs=1e-5)
        assert g.opening == pytest.approx(r["opening"], abs=1e-9)
        # No viewpoint: the input's frame is the camera's.
        assert np.allclose(g.pose, g.T_camera_gripper)
    assert list(got.seconds)[:4] == ["view", "tag", "segment", "load models"]


def test_unorganised_points_with_a_viewpoint_come_back_in_their_frame(models, scene):
    """The same cloud, unorganised and moved into a world frame with the sensor's pose given:
    the grasps' poses come back in that world frame, and agree with the camera-frame run."""
    points, roi = scene
    T = np.eye(4)
    c, s = np.cos(0.4), np.sin(0.4)
    T[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    T[:3, 3] = [0.3, -0.2, 0.9]
    flat = points.reshape(-1, 3)
    flat = flat[np.isfinite(flat).all(axis=1)]
    world = (flat @ T[:3, :3].T + T[:3, 3]).astype(np.float32)
    got = models.grasp(world, task="handover", category="bottle", roi=roi, viewpoint=T,
                       cluster=False)
    assert np.allclose(got.T_input_camera, T, atol=1e-6)
    assert len(got) > 0
    for g in got:
        assert np.allclose(g.pose, T @ g.T_camera_gripper, atol=1e-9)


def test_normals_given_are_used(models, scene):
    points, roi = scene
    base = models.grasp(points, task="handover", category="bottle", roi=roi)
    # Every normal turned to point along the camera's x: the candidates' approach changes.
    normals = np.zeros_like(points)
    normals[..., 0] = 1
    turned = models.grasp(points, normals, task="handover", category="bottle", roi=roi,
                          fallback=True)
    assert base.counts["candidates"] == turned.counts["candidates"]
    assert [g.normal.tolist() for g in base] != [g.normal.tolist() for g in turned]


def test_depth_image_equals_the_cloud(models, scene):
    """A depth image of the same scene through the intrinsics that made it."""
    points, roi = scene
    h, w, _ = points.shape
    k = tograsp.Intrinsics(fx=170, fy=170, cx=w / 2 - 0.5, cy=h / 2 - 0.5, width=w, height=h)
    depth = np.nan_to_num(points[..., 2], nan=0.0).astype(np.float32)
    rgb = np.full((h, w, 3), 160, np.uint8)
    from_depth = models.grasp(depth=depth, rgb=rgb, intrinsics=k, task="handover",
                              category="bottle", roi=roi)
    from_cloud = models.grasp(points, task="handover", category="bottle", roi=roi, intrinsics=k)
    assert from_depth.counts == from_cloud.counts
    assert len(from_cloud) > 0
    for a, b in zip(from_depth, from_cloud):
        assert np.allclose(a.T_camera_gripper, b.T_camera_gripper, atol=1e-5)


def test_bad_arrays_are_refused_with_their_name(models, scene):
    points, roi = scene
    with pytest.raises(ValueError, match=r"points: expected a float array of shape \(N, 3\)"):
        models.grasp(points.astype(np.int32), task="pour", roi=roi)
    with pytest.raises(ValueError, match=r"shape \(10, 2\)"):
        models.grasp(np.zeros((10, 2), np.float32), task="pour", roi=roi)
    with pytest.raises(ValueError, match="points: expected a NumPy array"):
        models.grasp([[0.0, 0.0, 1.0]], task="pour", roi=roi)
    with pytest.raises(ValueError, match="colors: expected uint8 RGB"):
        models.grasp(points, colors=np.zeros((5, 3), np.uint8), task="pour", roi=roi)
    with pytest.raises(ValueError, match="normals: expected one normal per point"):
        models.grasp(points, np.zeros((5, 3), np.float32), task="pour", roi=roi)
    with pytest.raises(ValueError, match="width and height from 1 to 16384"):
        tograsp.Intrinsics(500, 500, 320, 240, 1_000_000, 1_000_000)
    with pytest.raises(ValueError, match="depth: expected a depth image"):
        models.grasp(depth=np.zeros((4, 4), np.int64), rgb=np.zeros((4, 4, 3), np.uint8),
                     intrinsics=tograsp.Intrinsics(1, 1, 0, 0, 4, 4), task="pour")


def test_errors_map_to_python_exceptions(models, scene, tmp_path):
    points, roi = scene
    with pytest.raises(ValueError, match="task fly: expected a task of some category"):
        models.grasp(points, task="fly", roi=roi)
    with pytest.raises(ValueError, match="roi: expected 6 numbers"):
        models.grasp(points, task="pour", roi=[0, 0, 1])
    # No roi, no cluster, no tag in the view: the largest cluster, and the result says so.
    assert models.grasp(points, task="pour").found_by == "cluster (no tag visible)"
    assert models.grasp(points, task="pour", roi=roi).found_by == "roi"
    with pytest.raises(FileNotFoundError):
        tograsp.Models(tmp_path / "nothing")
    with pytest.raises(FileNotFoundError):
        models.grasp(points, task="pour", roi=roi, gripper=tmp_path / "no.yaml")
    with pytest.raises(OSError):
        tograsp.load_mesh(tmp_path / "missing.obj")
    (tmp_path / "bad.obj").write_text("v 0 0 0\nv 1 0 0\nf 1 2 7\n")
    with pytest.raises(ValueError, match="bad.obj"):
        tograsp.load_mesh(tmp_path / "bad.obj")
    # A models folder without TOG models: ValueError naming what is missing.
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="togt"):
        tograsp.Models(tmp_path / "empty").grasp(points, task="pour", roi=roi)


def test_the_gil_is_released_while_grasping(models, scene):
    points, roi = scene
    models.grasp(points, task="pour", roi=roi)  # models loaded: what follows is the view alone
    done = threading.Event()
    worker = threading.Thread(
        target=lambda: (models.grasp(points, task="pour", roi=roi), done.set()))
    ticks = 0
    worker.start()
    while not done.is_set():
        ticks += 1
    worker.join()
    # Holding the GIL for the call would leave this thread a handful of turns, not thousands.
    assert ticks > 100_000


def test_mesh_and_voxels_are_numpy_views():
    v = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float) * 0.1
    f = np.array([[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4],
                  [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5]])
    mesh = tograsp.Mesh(v, f)
    assert mesh.vertices.shape == (8, 3) and mesh.faces.dtype == np.int32
    assert np.shares_memory(mesh.vertices, mesh.vertices)  # the mesh's own memory, no copy
    assert np.array_equal(mesh.vertices, v)
    grid = tograsp.voxelize(mesh)
    occ = grid.occupancy
    assert occ.shape == (50, 50, 50) and occ.dtype == np.uint8
    # A cube fills the 48 inner voxels of each side (pad 1), and touches no more.
    assert 48 ** 3 <= occ.sum() <= 50 ** 3 and occ.sum() == grid.count()
    assert occ[25, 25, 25] == 1 and occ[0, 0, 0] == 0
    assert grid.voxel_size == pytest.approx(0.1 / 48)
    with pytest.raises(ValueError, match="faces: expected an array of shape"):
        tograsp.Mesh(v, f[:, :2])
    # Surface samples: on the cube's faces, with their axis-aligned unit normals; the same seed,
    # the same points.
    points, normals = tograsp.sample_surface(mesh, 500, seed=4)
    assert points.shape == normals.shape == (500, 3)
    on_face = np.isclose(points, 0).any(1) | np.isclose(points, 0.1).any(1)
    assert on_face.all() and (points >= -1e-12).all() and (points <= 0.1 + 1e-12).all()
    assert np.allclose(np.abs(normals).max(1), 1) and np.allclose(np.linalg.norm(normals, axis=1), 1)
    assert np.array_equal(points, tograsp.sample_surface(mesh, 500, seed=4)[0])
    assert not np.array_equal(points, tograsp.sample_surface(mesh, 500, seed=5)[0])


def test_stability_labels_equal_the_cli(library, tmp_path):
    lib = tmp_path / "lib"
    shutil.copytree(library, lib)
    cli("--seed", 3, "stability", "label", "--lib", lib, "--per-object", 4, "--category", "knife")
    ref = [json.loads(line) for line in
           (lib / "stability" / "knife" / "knife_0001.jsonl").read_text().splitlines()]
    knife = lib / "knife" / "knife_0001"
    plain = tograsp.load_mesh(knife / "mesh.ply")
    parts = json.loads((knife / "parts.json").read_text())
    mesh = tograsp.Mesh(plain.vertices, plain.faces, parts["face_parts"], parts["names"])
    assert list(mesh.part_names) == parts["names"]
    assert np.array_equal(mesh.face_parts, parts["face_parts"])
    stored = tograsp.load_object(lib, "knife_0001")
    assert np.array_equal(stored.vertices, mesh.vertices)
    assert np.array_equal(stored.face_parts, mesh.face_parts)
    with pytest.raises(ValueError, match="knife_9999"):
        tograsp.load_object(lib, "knife_9999")
    with pytest.raises(FileNotFoundError):
        tograsp.load_object(tmp_path / "nolib", "knife_0001")
    labels = tograsp.label_stability(mesh, 4, seed=3, name="knife/knife_0001")
    assert labels == ref
    assert {label["stable"] for label in labels} == {True, False}
    assert labels != tograsp.label_stability(mesh, 4, seed=4, name="knife/knife_0001")
    # Each candidate lifted alone gives its label again (the trial is deterministic).
    for label in labels:
        r = tograsp.lift(mesh, np.array(label["T_object_gripper"]))
        assert (r["stable"], r["outcome"]) == (label["stable"], label["outcome"])
        assert r["shift"] == label["shift"] and r["turn_deg"] == label["turn_deg"]
    with pytest.raises(ValueError, match="T_object_gripper"):
        tograsp.lift(mesh, 2 * np.eye(4))
    with pytest.raises(ValueError, match="count: expected at least 1"):
        tograsp.label_stability(mesh, 0)
    shared = tograsp.label_stability(mesh, 4, seed=3, name="knife/knife_0001", repeats=3)
    assert [l["T_object_gripper"] for l in shared] == [l["T_object_gripper"] for l in ref]
    assert all(l["held_share"] in (0, 0.25, 0.5, 0.75, 1) for l in shared)
    with pytest.raises(ValueError, match="jitter: expected above 0"):
        tograsp.label_stability(mesh, 1, repeats=1, jitter_mm=0)
    with pytest.raises(ValueError, match="part label"):
        tograsp.Mesh(plain.vertices, plain.faces, [0] * len(plain.faces), [])


def test_label_noise_repeats_every_label_unmoved(library, tmp_path):
    lib = tmp_path / "lib"
    shutil.copytree(library, lib)
    cli("stability", "label", "--lib", lib, "--per-object", 6, "--category", "knife")
    script = Path(__file__).resolve().parents[2] / "analysis" / "label_noise.py"
    r = subprocess.run([sys.executable, script, lib, "--shift-mm", "0", "--trials", "2"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    row = next(line for line in r.stdout.splitlines() if line.startswith("| knife |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    held, fell = int(cells[1]), int(cells[3])
    assert held > 0 and fell > 0
    assert cells[2] == f"100 % ({2 * held}/{2 * held})" and cells[4] == f"0 % (0/{2 * fell})"


def test_regions_equal_the_cli(models, library, tmp_path):
    knife = library / "knife" / "knife_0001"
    mesh = tograsp.load_mesh(knife / "mesh.ply")
    r = models.regions(mesh, "knife", "cut")
    assert r["suitability"].shape == r["stability"].shape == (len(mesh.faces),)
    cli("regions", "--object", knife / "mesh.ply", "--category", "knife", "--task", "cut",
        "--out", tmp_path / "reg")
    ref = json.loads((tmp_path / "reg" / "regions.json").read_text())
    v, fa = mesh.vertices, mesh.faces
    area = 0.5 * np.linalg.norm(np.cross(v[fa[:, 1]] - v[fa[:, 0]], v[fa[:, 2]] - v[fa[:, 0]]),
                                axis=1)
    suitable = (area * (r["suitability"] >= 0.5)).sum() / area.sum()
    assert suitable == pytest.approx(ref["suitable_area"], abs=1e-6)
    # The release TOG-T cuts with the handle: its faces score above the blade's.
    parts = json.loads((knife / "parts.json").read_text())
    labels = np.array(parts["face_parts"])
    handle = labels == parts["names"].index("handle")
    blade = labels == parts["names"].index("blade_edge")
    assert r["suitability"][handle].mean() > r["suitability"][blade].mean() + 0.3
    with pytest.raises(ValueError, match="task stir: expected a task of a knife"):
        models.regions(mesh, "knife", "stir")


@pytest.mark.skipif(not (DATA / "photos-ho3d").is_dir() or not (MODELS / "mediapipe").is_dir(),
                    reason="needs ../shared/data/photos-ho3d and the MediaPipe models")
def test_hands_detect_equals_the_cli(tmp_path):
    photo = DATA / "photos-ho3d" / "train_ABF10_0878.png"
    image = tograsp.read_image(photo)
    assert image.shape == (224, 224, 3) and image.dtype == np.uint8
    hands = tograsp.hands.detect(image)
    cli("hands", "detect", "--image", photo, "--out", tmp_path / "h")
    ref_hands = json.loads((tmp_path / "h" / f"{photo.stem}.json").read_text())["hands"]
    assert len(hands) == len(ref_hands) >= 1
    for h, r in zip(hands, ref_hands):
        assert h.landmarks.shape == (21, 3)
        assert np.allclose(h.landmarks, np.array(r["landmarks_px"]), atol=1e-3)
        assert np.allclose(h.world, np.array(r["world_m"]), atol=1e-6)
        assert h.right == (r["hand"] == "right")
    with pytest.raises(ValueError, match=r"image: expected a uint8 RGB image"):
        tograsp.hands.detect(image.astype(np.float32))


@pytest.mark.skipif(not (DATA / "photos-ho3d").is_dir(), reason="needs ../shared/data")
def test_hops_on_a_photo(models, library):
    photo = DATA / "photos-ho3d" / "train_ABF10_0878.png"
    image = tograsp.read_image(photo)
    mask = np.zeros(image.shape[:2], bool)
    mask[80:141, 34:187] = True  # the bleach bottle's box (tests/data/photos-ho3d.json)
    a = models.hops(image, [40, 13, 130, 100], mask, "bottle", fov=50, library=library)
    b = models.hops(image, [40, 13, 130, 100], mask, "bottle", fov=50, library=library)
    assert a["mesh_id"] in ("bottle_0000", "bottle_0002")  # the library's train and val meshes
    assert 0 <= a["probability"] <= 1
    assert len(a["hand"]["joints"]) == 21
    assert a["T_camera_object"][2, 3] > 0.1  # in front of the camera
    assert np.array_equal(a["T_camera_object"], b["T_camera_object"])  # deterministic
    with pytest.raises(ValueError, match="hand_box: expected 4 numbers"):
        models.hops(image, [1, 2, 3], mask, "bottle", library=library)
    with pytest.raises(ValueError, match="category 'cup'"):
        models.hops(image, [40, 13, 130, 100], mask, "cup", library=library)
    with pytest.raises(FileNotFoundError):
        models.hops(image, [40, 13, 130, 100], mask, "bottle", library=library / "none")


@pytest.mark.skipif(not (DATA / "photos-ho3d").is_dir() or not (MODELS / "mediapipe").is_dir(),
                    reason="needs ../shared/data/photos-ho3d and the MediaPipe models")
def test_mine_equals_the_cli(models, library, tmp_path):
    names = ["train_ABF10_0878.png", "evaluation_SM1_0623.png", "train_SMu1_1585.png"]
    (tmp_path / "labels.txt").write_text("".join(f"{n} 0 pour\n" for n in names))
    cli("mine", "--images", DATA / "photos-ho3d", "--labels", tmp_path / "labels.txt",
        "--hand", "mediapipe", "--fov", 60, "--lib", library, "--out", tmp_path / "mined")
    ref = {}
    for f in (tmp_path / "mined").glob("**/*.jsonl"):
        for line in f.read_text().splitlines():
            r = json.loads(line)
            ref[Path(r["image"]).name] = r
    images = [tograsp.read_image(DATA / "photos-ho3d" / n) for n in names]
    got = models.mine(images, ["pour"] * 3, hand="mediapipe", fov=60, library=library)
    assert len(got) == 3 and len(ref) == 3
    assert any(r["status"] == "mined" for r in got)
    for n, r in zip(names, got):
        assert r["status"] == ref[n]["status"], n
        assert r.get("rejection") == ref[n].get("rejection"), n
        if r["status"] == "mined":
            assert r["mesh_id"] == ref[n]["mesh_id"]
            for k in ("point", "normal"):
                assert np.allclose(r["grasp"][k], ref[n]["grasp"][k], atol=1e-6), n
    with pytest.raises(ValueError, match="task fly: expected a task of some category"):
        models.mine(images[:1], ["fly"], hand="mediapipe", library=library)
    with pytest.raises(ValueError, match="one task"):
        models.mine(images, ["pour"], hand="mediapipe", library=library)
    with pytest.raises(ValueError, match=r"images\[0\]: expected a uint8 RGB image"):
        models.mine([images[0][..., 0]], ["pour"], library=library)


@pytest.mark.skipif(not (DATA / "ycb").is_dir(), reason="needs ../shared/data/ycb")
def test_import_mesh_equals_the_cli(tmp_path):
    obj = DATA / "ycb" / "knife" / "textured.obj"
    mesh, T, ends = tograsp.import_mesh(obj, "knife")
    cli("objects", "import", "--category", "knife", "--in", obj, "--out", tmp_path / "lib")
    (ref_file,) = (tmp_path / "lib" / "knife").glob("*/mesh.ply")
    ref = tograsp.load_mesh(ref_file)
    assert len(mesh.faces) == len(ref.faces)
    extent = mesh.vertices.max(axis=0) - mesh.vertices.min(axis=0)
    assert np.allclose(extent, ref.vertices.max(axis=0) - ref.vertices.min(axis=0), atol=1e-6)
    assert extent[0] == extent.max()  # a knife's length along x
    assert T.shape == (4, 4) and ends["sure"] and ends["contrast"] > 1
    with pytest.raises(ValueError, match="shape"):  # a fork is no spoon
        tograsp.import_mesh(DATA / "ycb" / "fork" / "textured.obj", "spoon")
