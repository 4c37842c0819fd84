"""WorldModel and ObjectPipeline (PYTHONPATH=build/python)."""
import os

import numpy as np
import pytest

import dsavoid

SOURCE = os.environ.get(
    "DSAVOID_SOURCE_DIR",
    os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
FIG14 = os.path.join(SOURCE, "configs", "streams", "fig14_table_box.yaml")


def ball(x, r=0.1):
    return dsavoid.sphere(list(x), r)


def test_world_model_tracks_and_publishes_after_confirmation():
    world = dsavoid.WorldModel(frames_to_confirm=3)
    for k in range(3):
        u = world.update([ball([0.5, 0.0, 0.3])], time=k / 30)
        assert len(u["ids"]) == (1 if k == 2 else 0)
    assert u["status"] == ["confirmed"]
    assert u["position"].shape == (1, 3)
    np.testing.assert_allclose(u["position"][0], [0.5, 0.0, 0.3], atol=1e-6)
    # Automatic inflation: eta > 1 on every axis, the published envelope
    # is bigger than the observed ball.
    assert (u["safety_factor"] > 1.0).all()
    (published,) = u["obstacles"]
    assert published.gamma(np.array([0.5, 0.0, 0.3 + 0.1001])) < 1.0
    assert u["tracker"]["confirmed"] == 1
    assert world.tracks[0]["status"] == "confirmed"


def test_world_model_velocity_is_the_scene_modulation():
    # Inflation off (eta = rho = 1) and no culling: the control step is the
    # modulation of the same sphere in a Scene (Table 1).
    world = dsavoid.WorldModel(inflation=False, culling=False,
                               publish_tentative=True)
    world.update([ball([0.0, 0.0, 0.0], 1.0)], time=0.0)
    x = np.array([[0.0, 2.0, 0.0], [-3.0, 0.1, 0.2]])
    f = np.array([[3.0, -2.0, 0.0], [1.0, 0.0, 0.0]])
    step = world.velocity(x, f, time=0.01)
    scene = dsavoid.Scene([ball([0.0, 0.0, 0.0], 1.0)], target=[0, 0, 0])
    # f = -(x - target) is not the nominal here: compare with Eq. 6 by hand
    # at (0, 2, 0): Gamma = 4, lambda = (3/4, 5/4).
    np.testing.assert_allclose(step["velocity"][0], [3.75, -1.5, 0.0])
    np.testing.assert_allclose(step["gamma_min"][0], 4.0)
    assert step["closest_id"].tolist() == [world.tracks[0]["id"]] * 2
    assert step["status"] == ["free", "free"]
    q = world.query(x)
    np.testing.assert_allclose(q["gamma_min"], step["gamma_min"])
    np.testing.assert_allclose(q["clearance"][0], (4 - 1) / 4.0)  # (G-1)/|dG|
    assert scene.field(x[:1], gamma=True)[1][0] == pytest.approx(4.0)
    assert world.quasi_static_summary["steps"] == 2


def test_world_model_quasi_static_ratio_of_an_approaching_object():
    world = dsavoid.WorldModel(publish_tentative=True, culling=False)
    for k in range(8):  # 0.6 m/s towards -x
        world.update([ball([1.0 - 0.02 * k, 0.0, 0.3])], time=k / 30)
    (track,) = world.tracks
    assert track["velocity"][0] < -0.3
    # A robot at rest in front of it: ratio >> 0.1 (a violation).
    step = world.velocity([[0.5, 0.0, 0.3]], [[0.0, 0.0, 0.0]], time=0.3)
    assert step["quasi_static_ratio"][0] > 1.0
    assert step["worst_id"][0] == track["id"]
    assert step["quasi_static_violations"][0] == 1  # above 2 sigma too
    assert step["quasi_static_raw_violations"][0] == 1
    # Moving faster than it, away: below the threshold.
    step = world.velocity([[0.5, 0.0, 0.3]], [[-20.0, 0.0, 0.0]], time=0.31)
    assert step["quasi_static_ratio"][0] < 0.1
    s = world.quasi_static_summary
    assert s["steps"] == 2 and s["violations"] == 1
    assert s["raw_violations"] == 1


def test_world_model_observations_as_points_and_dicts():
    rng = np.random.default_rng(2)
    cluster = rng.normal([0.4, 0.1, 0.2], 0.02, size=(200, 3))
    world = dsavoid.WorldModel(publish_tentative=True, safety_factor=1.5,
                               reactivity=2.0)
    u = world.update([cluster,
                      {"centroid": [0.0, 0.5, 0.2],
                       "half_extent": [0.05, 0.05, 0.05]},
                      {"points": cluster + [0.0, -0.6, 0.0],
                       "envelope": ball([0.4, -0.5, 0.2], 0.08),
                       "sensor": [0.0, 0.0, 1.0], "reactivity": 3.0}], 0.0)
    assert len(u["ids"]) == 3
    np.testing.assert_allclose(u["safety_factor"], 1.5)
    assert sorted(u["reactivity"].tolist()) == [2.0, 2.0, 3.0]
    assert u["tracker"]["observation_track"] == u["ids"].tolist()


@pytest.mark.parametrize("kwargs, message", [
    ({"colour": 1}, "unknown option 'colour'"),
    ({"confidence": "high"}, "confidence must be a number"),
    ({"confidence": np.nan}, "confidence must be finite"),
    ({"inflation": 1}, "inflation must be True or False"),
    ({"frames_to_confirm": 1.5}, "whole number"),
    ({"frames_to_confirm": 0}, "frames_to_confirm"),
    ({"max_safety_factor": 0.5}, "max_safety_factor"),
    ({"safety_factor": [1, 2]}, "safety_factor must be 3 numbers"),
    ({"interior_policy": "bounce"}, "interior_policy"),
])
def test_world_model_bad_options(kwargs, message):
    with pytest.raises(ValueError, match=message):
        dsavoid.WorldModel(**kwargs)


def test_world_model_bad_input():
    world = dsavoid.WorldModel(publish_tentative=True)
    with pytest.raises(ValueError, match="3-D obstacle"):
        world.update([dsavoid.sphere([0.0, 0.0], 1.0)], 0.0)
    with pytest.raises(ValueError, match=r"observations\[0\]"):
        world.update(["abc"], 0.0)
    with pytest.raises(ValueError, match="non-finite"):
        world.update([np.full((5, 3), np.nan)], 0.0)
    with pytest.raises(ValueError, match="no point"):
        world.update([np.zeros((0, 3))], 0.0)
    with pytest.raises(ValueError, match="unknown key 'speed'"):
        world.update([{"centroid": [0, 0, 0], "half_extent": [1, 1, 1],
                       "speed": 2}], 0.0)
    with pytest.raises(ValueError, match="half_extent"):
        world.update([{"centroid": [0, 0, 0]}], 0.0)
    with pytest.raises(ValueError, match="time must be finite"):
        world.update([], np.inf)
    world.update([ball([0.5, 0, 0])], 1.0)
    with pytest.raises(ValueError):  # not after the previous frame
        world.update([ball([0.5, 0, 0])], 0.5)
    x = np.zeros((2, 3))
    with pytest.raises(ValueError, match="as many rows"):
        world.velocity(x, np.zeros((3, 3)))
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        world.velocity(np.zeros((2, 2)), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="points must be finite"):
        world.query(np.full((1, 3), np.nan))
    with pytest.raises(ValueError, match="time must be finite"):
        world.velocity(x, x, time=np.nan)


def box_faces(rng, center, n=400, half=0.05):
    faces = []
    for axis in range(3):
        for side in (-half, half):
            p = rng.uniform(-half, half, size=(n, 3))
            p[:, axis] = side
            faces.append(p)
    return np.vstack(faces) + np.asarray(center)


def test_object_pipeline_fits_once_then_reuses_the_envelope():
    rng = np.random.default_rng(4)
    pipeline = dsavoid.ObjectPipeline(frames_to_confirm=2)
    reasons = []
    for k in range(4):
        frame = pipeline.process(box_faces(rng, [0.0, 0.0, 0.6]), k / 30)
        assert frame["perception_status"] == "ok"
        (obj,) = frame["objects"]
        reasons.append((obj["source"], obj["refit_reason"]))
        assert obj["label"] == "object" and obj["recognised"] is None
    assert reasons[0] == ("fitted", "new track")
    assert all(r == ("cached", "none") for r in reasons[1:])
    assert pipeline.refits(obj["track_id"]) == 1
    env = obj["envelope"]
    assert env is not None and env.dimension == 3
    assert env.gamma(np.array([0.0, 0.0, 0.6])) < 1.0
    q = pipeline.query([[0.0, 0.0, 0.6], [0.0, 0.0, 2.0]])
    assert q["gamma_min"][0] < 1.0 < q["gamma_min"][1]
    assert 0.0 < q["clearance"][1] < 2.0
    step = pipeline.velocity([[0.0, 0.0, 0.3]], [[0.0, 0.0, 0.1]], 0.2)
    assert step["gamma_min"][0] > 1.0
    assert 0.0 <= step["velocity"][0, 2] <= 0.1  # never faster towards it


def test_object_pipeline_on_rendered_depth_and_organized_clouds():
    scene = dsavoid.load_stream_scene(FIG14)
    camera = scene.camera
    by_depth = dsavoid.ObjectPipeline(camera_pose=camera["pose"])
    by_cloud = dsavoid.ObjectPipeline(camera_pose=camera["pose"])
    fx, fy, cx, cy = scene.intrinsics
    for k in range(3):
        depth = dsavoid.render_depth(scene, k / camera["rate"])
        a = by_depth.process(depth, k / 30, intrinsics=scene.intrinsics)
        # The same frame as an organized (H, W, 3) cloud in C.
        v, u = np.mgrid[0:camera["height"], 0:camera["width"]]
        cloud = np.dstack([(u - cx) * depth / fx, (v - cy) * depth / fy,
                           depth])
        b = by_cloud.process(cloud, k / 30)
        assert len(a["objects"]) == len(b["objects"]) >= 1
        assert [o["source"] for o in a["objects"]] == \
            [o["source"] for o in b["objects"]]
    # The box (0.12 x 0.36 x 0.24 m at (0, -0.65, 0.12) in W) is tracked.
    ids = a["world"]["ids"]
    assert len(ids) >= 1
    box = np.array([0.0, -0.65, 0.12])
    assert np.min(np.linalg.norm(a["world"]["position"] - box, axis=1)) < 0.1
    assert by_depth.query([box])["gamma_min"][0] < 1.0


def test_object_pipeline_bad_input():
    with pytest.raises(ValueError, match="unknown option 'tolerance'"):
        dsavoid.ObjectPipeline(tolerance=1)
    with pytest.raises(ValueError, match="coverage_tolerance"):
        dsavoid.ObjectPipeline(coverage_tolerance=-1.0)
    with pytest.raises(ValueError, match="camera_pose must be a 4 x 4"):
        dsavoid.ObjectPipeline(camera_pose=np.eye(3))
    with pytest.raises(ValueError, match="rigid transform"):
        dsavoid.ObjectPipeline(camera_pose=2 * np.eye(4))
    with pytest.raises(ValueError, match="library must be a dsavoid.Library"):
        dsavoid.ObjectPipeline(library="configs/library")
    with pytest.raises(OSError, match="cannot read"):
        dsavoid.ObjectPipeline(config="/nowhere/perception.yaml")
    pipeline = dsavoid.ObjectPipeline()
    with pytest.raises(ValueError, match="cloud must be"):
        pipeline.process(np.zeros((4, 2)), 0.0)
    with pytest.raises(ValueError, match="non-finite"):
        pipeline.process(np.full((4, 3), np.inf), 0.0)
    with pytest.raises(ValueError, match="intrinsics must be"):
        pipeline.process(np.ones((4, 4)), 0.0, intrinsics=[1.0, 2.0])
    with pytest.raises(ValueError, match="intrinsics: "):
        pipeline.process(np.ones((4, 4)), 0.0, intrinsics=[-1, 1, 2, 2])
    with pytest.raises(ValueError, match="depth image"):
        pipeline.process(np.ones((4, 4, 3)), 0.0, intrinsics=[1, 1, 2, 2])
    with pytest.raises(ValueError, match="time must be"):
        pipeline.process(np.zeros((4, 3)), "now")
    # Garbage depth (NaN, inf, negative) is no return, not a crash.
    depth = np.full((48, 64), np.nan)
    depth[::2, ::3] = -1.0
    depth[1::2, ::5] = np.inf
    frame = pipeline.process(depth, 0.0, intrinsics=[50, 50, 32, 24])
    assert frame["objects"] == []
    pipeline.process(np.zeros((0, 3)), 0.1)  # an empty frame
    with pytest.raises(ValueError):
        pipeline.process(np.zeros((0, 3)), 0.05)  # time goes back


def test_world_model_from_two_python_threads():
    # Perception (update) and control (velocity) sides at the same time,
    # each releasing the GIL: no crash, every answer finite.
    import threading
    world = dsavoid.WorldModel(publish_tentative=True)
    x = np.random.default_rng(5).uniform(-1, 1, size=(2000, 3))
    f = np.tile([0.1, 0.0, 0.0], (2000, 1))
    answers = []

    def control():
        for k in range(20):
            answers.append(world.velocity(x, f, time=k * 0.002)["velocity"])

    thread = threading.Thread(target=control)
    thread.start()
    for k in range(20):
        world.update([ball([0.5 + 0.01 * k, 0.0, 0.0])], time=k / 30)
    thread.join()
    assert len(answers) == 20
    assert all(np.isfinite(a).all() for a in answers)
