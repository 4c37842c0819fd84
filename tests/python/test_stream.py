"""Stream scenes, depth rendering and the closed loop from Python, against
`dsavoid stream` (PYTHONPATH=build/python)."""
import csv
import json
import os
import subprocess

import numpy as np
import pytest

import dsavoid

SOURCE = os.environ.get(
    "DSAVOID_SOURCE_DIR",
    os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
BINARY = os.environ.get("DSAVOID_BIN",
                        os.path.join(SOURCE, "build", "bin", "dsavoid"))

# A small scene: a 160 x 120 camera over a table and a box, 0.5 s.
SCENE = """camera: {width: 160, height: 120, fx: 131, fy: 131, cx: 79.5,
         cy: 59.5, position: [1.1, -0.65, 0.9], look_at: [0.0, -0.65, 0.1],
         up: [0, 0, 1], range: [0.3, 4.0], latency: 0.03,
         noise: {model: kinect, dropout: 0.01}}
objects:
  - {name: table, primitive: box, size: [1.2, 1.4, 0.02],
     position: [0, -0.6, -0.01]}
  - {name: box, primitive: box, size: [0.12, 0.36, 0.24],
     position: [0, -0.65, 0.12]}
robot: {start: [0.0, -0.3, 0.25], target: [0.0, -1.0, 0.06],
        ds: {type: linear, gain: [1, 1, 1]}, rate: 500, max_speed: 0.5}
duration: 0.5
seed: 3
"""


@pytest.fixture
def scene_path(tmp_path):
    path = tmp_path / "scene.yaml"
    path.write_text(SCENE)
    return str(path)


def test_load_stream_scene(scene_path):
    scene = dsavoid.load_stream_scene(scene_path)
    assert scene.objects == ["table", "box"]
    assert scene.has_robot and scene.duration == 0.5
    assert scene.frame_count == 16  # floor(0.5 * 30) + 1
    camera = scene.camera
    assert (camera["width"], camera["height"]) == (160, 120)
    assert scene.intrinsics == (131.0, 131.0, 79.5, 59.5)
    pose = camera["pose"]
    assert pose.shape == (4, 4)
    np.testing.assert_allclose(pose[:3, 3], [1.1, -0.65, 0.9])
    # The optical axis (z of C) points at look_at.
    direction = np.array([-1.1, 0.0, -0.8])
    np.testing.assert_allclose(pose[:3, 2], direction / np.linalg.norm(
        direction), atol=1e-12)


def test_render_depth(scene_path):
    scene = dsavoid.load_stream_scene(scene_path)
    depth = dsavoid.render_depth(scene, 0.0)
    assert depth.shape == (120, 160) and depth.dtype == np.float32
    valid = np.isfinite(depth)
    assert valid.mean() > 0.5
    assert 0.3 <= depth[valid].min() and depth[valid].max() <= 4.0
    # The same frame twice (same seed), and exact depth differs by noise.
    assert np.array_equal(depth, dsavoid.render_depth(scene, 0.0),
                          equal_nan=True)
    exact = dsavoid.render_depth(scene, 0.0, exact=True)
    both = valid & np.isfinite(exact)
    # Kinect noise and disparity steps at f = 131 px: centimetres.
    assert 0.0 < np.median(np.abs(depth[both] - exact[both])) < 0.03
    # The centre pixel sees the box's top or side at about 1.0-1.3 m.
    assert 0.8 < exact[60, 80] < 1.4
    with pytest.raises(ValueError, match="t must be"):
        dsavoid.render_depth(scene, -1.0)
    with pytest.raises(ValueError, match="t must be"):
        dsavoid.render_depth(scene, np.nan)


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


def test_stream_is_the_cli_stream(scene_path, tmp_path):
    if not os.path.exists(BINARY):
        pytest.skip("no CLI binary")
    subprocess.run([BINARY, "stream", scene_path, "--frames", "6", "--out",
                    str(tmp_path / "cli"), "--no-depth"], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(tmp_path / "cli" / "summary.json") as f:
        cli = json.load(f)
    result = dsavoid.stream(scene_path, frames=6, out=str(tmp_path / "py"))
    summary = {k: v for k, v in result.items() if k != "trajectory"}
    assert set(summary) == set(cli)
    # The loop is deterministic: everything but the wall times agrees.
    for key in ("frames", "control_steps", "reached", "time_to_target",
                "min_clearance_m", "penetrations", "quasi_static_violations",
                "duration", "final_distance", "escapes", "faults", "fits"):
        assert summary[key] == cli[key], key
    assert [(t["id"], t["label"], t["refits"]) for t in summary["tracks"]] \
        == [(t["id"], t["label"], t["refits"]) for t in cli["tracks"]]
    # The trajectory arrays are trajectory.csv's columns.
    header, table = read_csv(tmp_path / "cli" / "trajectory.csv")
    tr = result["trajectory"]
    assert tr["x"].shape == (table.shape[0], 3)
    np.testing.assert_array_equal(tr["t"], table[:, header.index("t")])
    for k in range(3):
        np.testing.assert_array_equal(tr["x"][:, k],
                                      table[:, header.index(f"x{k + 1}")])
    np.testing.assert_array_equal(tr["gamma_min"],
                                  table[:, header.index("gamma_min")])
    np.testing.assert_array_equal(tr["waiting"],
                                  table[:, header.index("waiting")] != 0)
    # `out` wrote the same files as the CLI.
    for name in ("summary.json", "trajectory.csv", "overview.png"):
        assert (tmp_path / "py" / name).exists(), name
    assert read_csv(tmp_path / "py" / "trajectory.csv")[1].shape == \
        table.shape


def test_stream_on_a_loaded_scene_with_depth_frames(scene_path, tmp_path):
    scene = dsavoid.load_stream_scene(scene_path)
    result = dsavoid.stream(scene, frames=3, out=tmp_path / "o", depth=True,
                            trajectory_stride=10)
    assert result["frames"] == 3
    assert len(os.listdir(tmp_path / "o" / "depth")) == 3
    # Every 10th control step and the last.
    steps = result["control_steps"]
    assert len(result["trajectory"]["t"]) in (steps // 10 + 1, steps // 10 + 2)
    assert result["penetrations"] == 0


def test_stream_bad_input(scene_path, tmp_path):
    with pytest.raises(OSError, match="cannot read"):
        dsavoid.stream(str(tmp_path / "none.yaml"))
    with pytest.raises(OSError, match="cannot read"):
        dsavoid.load_stream_scene(str(tmp_path / "none.yaml"))
    no_robot = tmp_path / "render_only.yaml"
    no_robot.write_text(SCENE.split("robot:")[0] + "duration: 1\n")
    with pytest.raises(ValueError, match="render_only.yaml: robot: missing"):
        dsavoid.stream(str(no_robot))
    bad = tmp_path / "bad.yaml"
    bad.write_text(SCENE.replace("duration: 0.5", "duration: -1"))
    with pytest.raises(ValueError, match="bad.yaml: duration"):
        dsavoid.load_stream_scene(str(bad))
    bad.write_text(SCENE + "colour: red\n")
    with pytest.raises(ValueError, match="bad.yaml: colour: unknown key"):
        dsavoid.stream(str(bad))
    for frames in (0, -3, 1.5, "2", True):
        with pytest.raises(ValueError, match="frames"):
            dsavoid.stream(scene_path, frames=frames)
    with pytest.raises(ValueError, match="scene must be"):
        dsavoid.stream(3)
    with pytest.raises(ValueError, match="trajectory_stride"):
        dsavoid.stream(scene_path, frames=1, trajectory_stride=0)
    a_file = tmp_path / "file"
    a_file.write_text("x")
    with pytest.raises(OSError, match="is not a folder"):
        dsavoid.stream(scene_path, frames=1, out=str(a_file))
    with pytest.raises((OSError, ValueError), match="nowhere"):
        dsavoid.stream(scene_path, frames=1, library="/nowhere")
