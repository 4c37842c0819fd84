"""The Python module on the built library (PYTHONPATH=build/python)."""
import os
import subprocess
import sys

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
    # The CSV's shortest digits read back to the same bits (Python's float()
    # rounds correctly).
    np.savetxt(tmp_path / "p.csv", points, delimiter=",", header="x1,x2",
               comments="", fmt="%.17g")
    subprocess.run([binary, "field", "--scene", DEFAULT_SCENE, "--points",
                    str(tmp_path / "p.csv"), "--out", str(tmp_path / "o.csv")],
                   check=True)
    lines = (tmp_path / "o.csv").read_text().splitlines()
    assert lines[0] == "x1,x2,f1,f2,v1,v2,gamma_min"
    csv = np.array([[float(c) for c in line.split(",")] for line in lines[1:]])
    assert np.array_equal(csv, table)


def test_quickstart_example_runs(tmp_path):
    # examples/quickstart.py as the README runs it (the plot only when
    # matplotlib is installed).
    out = tmp_path / "quickstart.png"
    result = subprocess.run(
        [sys.executable, os.path.join(SOURCE, "examples", "quickstart.py"),
         str(out)], check=True, capture_output=True, text=True)
    assert "field at 40000 points" in result.stdout
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        assert "no plot" in result.stdout
    else:
        assert out.stat().st_size > 0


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


LIBRARY = os.path.join(SOURCE, "configs", "library")


def can_view(rng, center, n=1500, noise=0.001):
    """The side of a soup can (r 3.4 cm, h 10.2 cm, axis along y) a camera
    at the origin sees, with Gaussian noise."""
    r, h = 0.034, 0.102
    points = []
    while len(points) < n:
        if rng.uniform() < 0.7:
            theta = rng.uniform(0.0, 2.0 * np.pi)
            normal = np.array([np.cos(theta), 0.0, np.sin(theta)])
            p = center + r * normal + [0.0, rng.uniform(-h / 2, h / 2), 0.0]
        else:  # the top cap (towards -y, the camera's side)
            rho, theta = r * np.sqrt(rng.uniform()), rng.uniform(0, 2 * np.pi)
            normal = np.array([0.0, -1.0, 0.0])
            p = center + [rho * np.cos(theta), -h / 2, rho * np.sin(theta)]
        if normal @ (-p) > 0:
            points.append(p + rng.normal(0.0, noise, 3))
    return np.array(points)


def test_library_entries():
    library = dsavoid.load_library(LIBRARY)
    assert {"drawer", "mug", "box", "table", "can"} <= set(library.names)
    assert len(library) == len(library.names)
    mug = library.entry("mug")
    assert mug["descriptor"] == "envelope"
    assert mug["preferences"]["reactivity"] is None
    box = library.entry("box")
    np.testing.assert_allclose(box["preferences"]["safety_factor"],
                               [2.5, 1.5, 1.2])
    with pytest.raises(KeyError, match="no library entry 'lamp'"):
        library.entry("lamp")


def test_library_recognizes_a_can_and_places_its_envelope():
    # One view (seed 7). Over seeds 0-7 at this place and at
    # (-0.1, 0, 0.8), 16 of 16 such views are recognised as the can within
    # 3 mm (0.1-1.7 mm, fitness >= 0.998), none accepted off or refused
    # (docs/library.md has the recognizer's measured accuracy).
    library = dsavoid.load_library(LIBRARY)
    center = np.array([0.02, 0.1, 0.6])
    cloud = can_view(np.random.default_rng(7), center)
    result = library.recognize(cloud)
    assert result["status"] == "recognised", result["reason"]
    assert result["name"] == "can"
    assert result["pose"].shape == (4, 4)
    assert np.linalg.norm(result["pose"][:3, 3] - center) < 0.005
    assert result["fitness"] > 0.9
    # The placed envelope contains the can's axis.
    scene = dsavoid.Scene([result["obstacle"]], target=[1.0, 0.0, 0.0])
    axis = center + np.outer(np.linspace(-0.04, 0.04, 5), [0.0, 1.0, 0.0])
    assert (scene.field(axis, gamma=True)[1] < 1.0).all()


def test_library_bad_input():
    with pytest.raises((OSError, ValueError), match="nowhere"):
        dsavoid.load_library("/nowhere")
    library = dsavoid.load_library(LIBRARY)
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        library.recognize(np.zeros((10, 2)))
    with pytest.raises(ValueError, match="non-finite"):
        library.recognize(np.full((10, 3), np.nan))
    with pytest.raises(ValueError, match="viewpoint"):
        library.recognize(np.zeros((10, 3)), viewpoint=[0.0, 0.0])
