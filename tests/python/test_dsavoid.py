"""The Python module on the built library (PYTHONPATH=build/python)."""
import os
import subprocess

import numpy as np
import pytest

import dsavoid

SOURCE = os.environ.get(
    "DSAVOID_SOURCE_DIR",
    os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
DEFAULT_SCENE = os.path.join(SOURCE, "configs", "scenes", "default.yaml")

SPHERE_SCENE = """dimension: 2
ds: {type: linear, target: [3, 0], gain: [1, 1]}
obstacles:
  - {name: ball, center: [0, 0], shape: {type: sphere, radius: 1}}
simulation: {starts: [[-3, 0.1]], dt: 0.01, duration: 5}
"""


@pytest.fixture
def sphere_scene(tmp_path):
    path = tmp_path / "scene.yaml"
    path.write_text(SPHERE_SCENE)
    return dsavoid.load_scene(str(path))


def test_field_matches_table1(sphere_scene):
    # At (0, 2): Gamma = 4, lambda = (3/4, 5/4), f = (3, -2) (Eq. 6).
    v, f, gamma = sphere_scene.field(np.array([[0.0, 2.0]]), nominal=True,
                                     gamma=True)
    assert v.tolist() == [[3.75, -1.5]]
    assert f.tolist() == [[3.0, -2.0]]
    assert gamma.tolist() == [4.0]
    only_v = sphere_scene.field([[0, 2]])  # lists and ints are converted
    assert only_v.shape == (1, 2) and only_v[0, 0] == 3.75
    _, g = sphere_scene.field(np.zeros((3, 2)) + 5, gamma=True)
    assert g.shape == (3,)


def test_field_is_the_cli_field(tmp_path):
    rng = np.random.default_rng(1)
    points = rng.uniform(-4, 4, size=(500, 2))
    np.save(tmp_path / "p.npy", points)
    binary = os.environ.get("DSAVOID_BIN", os.path.join(
        SOURCE, "build", "bin", "dsavoid"))
    if not os.path.exists(binary):
        pytest.skip("no CLI binary")
    subprocess.run([binary, "field", "--scene", DEFAULT_SCENE, "--points",
                    str(tmp_path / "p.npy"), "--out", str(tmp_path / "o.npy"),
                    "--format", "npy"], check=True)
    table = np.load(tmp_path / "o.npy")
    scene = dsavoid.load_scene(DEFAULT_SCENE)
    v, f, g = scene.field(points, nominal=True, gamma=True, threads=1)
    assert np.array_equal(table[:, 4:6], v)
    assert np.array_equal(table[:, 2:4], f)
    assert np.array_equal(table[:, 6], g)
    # Same bits whatever the threads.
    assert np.array_equal(scene.field(points, threads=2), v)


def test_scene_built_in_python():
    ball = dsavoid.sphere([0.0, 0.0], 1.0)
    scene = dsavoid.Scene([ball], target=[3.0, 0.0], gain=[1.0, 1.0])
    assert scene.field(np.array([[0.0, 2.0]])).tolist() == [[3.75, -1.5]]
    rotation = np.array([[0.0, -1.0], [1.0, 0.0]])
    e = dsavoid.superellipsoid([1.0, 2.0], [1.0, 2.0], powers=[1, 2],
                               rotation=rotation, safety_factor=[1.2, 1.1],
                               reactivity=2.0, tail_effect=False)
    assert e.reactivity == 2.0 and not e.tail_effect
    assert e.center.tolist() == [1.0, 2.0]
    assert e.gamma(np.array([1.0, 2.0])) < 1.0
    scene = dsavoid.Scene([ball, e], target=[3.0, 0.0],
                          matrix=np.eye(2), interior_policy="clamp")
    assert scene.field(np.array([[5.0, 5.0]])).shape == (1, 2)
    assert len(scene.obstacles) == 2


def test_simulate(sphere_scene):
    result = sphere_scene.simulate()
    (trajectory,) = result["trajectories"]
    assert trajectory["x"].shape[1] == 2
    assert trajectory["x"].shape[0] == trajectory["t"].shape[0]
    assert trajectory["gamma_min"].min() >= 1.0
    summary = result["summary"]
    assert isinstance(summary, dict)
    other = sphere_scene.simulate(starts=np.array([[-3.0, -0.5], [-2, 1]]))
    assert len(other["trajectories"]) == 2
    free = dsavoid.Scene([], target=[1.0, 1.0])
    with pytest.raises(ValueError, match="no simulation key"):
        free.simulate()


def test_fit_a_box_cloud():
    rng = np.random.default_rng(3)
    # The faces of a 0.1 m cube at (0, 0, 0.5).
    faces = []
    for axis in range(3):
        for side in (-0.05, 0.05):
            p = rng.uniform(-0.05, 0.05, size=(400, 3))
            p[:, axis] = side
            faces.append(p)
    cloud = np.vstack(faces) + np.array([0.0, 0.0, 0.5])
    result = dsavoid.fit(cloud)
    assert result["report"]["status"] == "ok"
    assert len(result["obstacles"]) >= 1
    assert "obstacles:" in result["obstacles_yaml"]
    scene = dsavoid.Scene(result["obstacles"], target=[1.0, 0.0, 0.5])
    assert scene.field(np.array([[0.0, 0.0, 0.5]]), gamma=True)[1][0] < 1.0


@pytest.mark.parametrize("points, message", [
    (np.zeros((3, 3)), r"points must have shape \(N, 2\), got \(3, 3\)"),
    (np.zeros(2), r"points must have shape \(N, 2\), got \(2,\)"),
    (np.zeros((1, 2, 1)), r"points must have shape"),
    (np.array([[np.nan, 0.0]]), "not finite"),
    (np.array([[0.0, np.inf]]), "not finite"),
    ("abc", "points must"),
])
def test_bad_points_raise(sphere_scene, points, message):
    with pytest.raises(ValueError, match=message):
        sphere_scene.field(points)


def test_bad_files_and_values(tmp_path):
    with pytest.raises(OSError, match="none.yaml: \\(file\\): cannot read"):
        dsavoid.load_scene(str(tmp_path / "none.yaml"))
    bad = tmp_path / "bad.yaml"
    bad.write_text("dimension: 2\nds: {type: linear, target: [3, 0]\n")
    with pytest.raises(ValueError, match="bad.yaml"):
        dsavoid.load_scene(str(bad))
    bad.write_text("dimension: 2\nds: {type: linear, target: [3, 0], "
                   "gain: 1}\ncolour: red\n")
    with pytest.raises(ValueError, match="bad.yaml: colour: unknown key"):
        dsavoid.load_scene(str(bad))
    with pytest.raises(ValueError, match="radius"):
        dsavoid.sphere([0.0, 0.0], -1.0)
    with pytest.raises(ValueError, match="center must be finite"):
        dsavoid.sphere([np.nan, 0.0], 1.0)
    with pytest.raises(ValueError, match="rotation must be 2 x 2"):
        dsavoid.sphere([0.0, 0.0], 1.0, rotation=np.eye(3))
    with pytest.raises(ValueError, match="dimension"):
        dsavoid.Scene([dsavoid.sphere([0.0, 0.0, 0.0], 1.0)], target=[1, 1])
    with pytest.raises(ValueError, match="interior_policy"):
        dsavoid.Scene([], target=[1, 1], interior_policy="bounce")
    with pytest.raises(ValueError, match="gain"):
        dsavoid.Scene([], target=[1, 1], gain=[1, 2, 3])
    with pytest.raises(ValueError, match=r"cloud must have shape \(N, 3\)"):
        dsavoid.fit(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="non-finite"):
        dsavoid.fit(np.full((4, 3), np.nan))
    with pytest.raises(OSError, match="cannot read"):
        dsavoid.fit(np.zeros((4, 3)), config=str(tmp_path / "none.yaml"))
