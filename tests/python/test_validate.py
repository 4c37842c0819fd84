"""dsavoid.validate against `dsavoid validate` (PYTHONPATH=build/python)."""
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


def off(vertices, faces):
    lines = ["OFF", f"{len(vertices)} {len(faces)} 0"]
    lines += [" ".join(repr(float(c)) for c in v) for v in vertices]
    lines += [f"{len(f)} " + " ".join(str(i) for i in f) for f in faces]
    return "\n".join(lines) + "\n"


def box(a, b, c):
    v = [[x, y, z] for x in (-a, a) for y in (-b, b) for z in (-c, c)]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6),
             (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = []
    for q in quads:
        faces += [(q[0], q[1], q[2]), (q[0], q[2], q[3])]
    return off(v, faces)


def prism(r, h, n):
    """A closed n-gon prism (a coarse can)."""
    t = 2 * np.pi * np.arange(n) / n
    v = [[r * np.cos(a), r * np.sin(a), z] for z in (-h, h) for a in t]
    v += [[0, 0, -h], [0, 0, h]]
    faces = []
    for k in range(n):
        j = (k + 1) % n
        faces += [(k, j, n + j), (k, n + j, n + k)]
        faces += [(2 * n, j, k), (2 * n + 1, n + k, n + j)]
    return off(v, faces)


@pytest.fixture
def meshes(tmp_path):
    d = tmp_path / "meshes"
    (d / "db" / "0").mkdir(parents=True)
    (d / "m1.off").write_text(box(0.15, 0.1, 0.05))
    (d / "db" / "0" / "m2.off").write_text(prism(0.05, 0.1, 12))
    (d / "bad.off").write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
    (d / "classes.csv").write_text("model,class\nm1,Box\nm2,Can\n")
    return str(d)


def test_validate_is_the_cli_validate(meshes, tmp_path):
    if not os.path.exists(BINARY):
        pytest.skip("no CLI binary")
    out = tmp_path / "out"
    subprocess.run([BINARY, "validate", "--meshes", meshes, "--out", str(out),
                    "--points", "400", "--max-parts", "3"], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(out / "summary.json") as f:
        cli = json.load(f)
    result = dsavoid.validate(meshes, points=400, max_parts=3, jobs=2)
    summary = {k: v for k, v in result.items() if k != "rows"}
    assert set(summary) == set(cli)
    assert set(summary["run"]) == set(cli["run"])
    for key in ("meshes", "skipped", "closed_meshes", "files"):
        assert summary[key] == cli[key], key
    assert summary["meshes"] == 2 and len(summary["skipped"]) == 1
    assert "bad.off" == summary["skipped"][0]["file"]
    # The same run object but the jobs (2 here, 1 there) and the times.
    assert list(summary["run"]) == list(cli["run"])
    for key in summary["run"]:
        if key not in ("jobs", "wall_s", "cpu_s"):
            assert summary["run"][key] == cli["run"][key], key
    for method, s in cli["methods"].items():
        mine = summary["methods"][method]
        if s is None:
            assert mine is None, method
            continue
        for key, value in s.items():
            if key != "median_fit_ms":
                assert mine[key] == value, (method, key)
    # The rows are results.csv's, in its order, to the last bit (but the
    # fit times).
    with open(out / "results.csv") as f:
        table = list(csv.DictReader(f))
    rows = result["rows"]
    assert len(rows) == len(table) == 2 * 8
    for row, line in zip(rows, table):
        for key in ("mesh", "class", "view", "method", "volume_method"):
            assert row[key] == line[key], key
        for key in ("volume", "coverage", "volume_ratio", "hausdorff"):
            assert row[key] == float(line[key]), key
    assert {r["class"] for r in rows} == {"Box", "Can"}
    assert rows[0]["method"] == "ours" and rows[1]["method"] == \
        "ours_decomposed"


def test_validate_single_views_and_classes(meshes, tmp_path):
    cla = tmp_path / "c.cla"
    cla.write_text("PSB 1\n1 1\n\nthing 0 1\n1\n")
    result = dsavoid.validate(meshes, views=2, points=300, classes=str(cla))
    views = sorted({r["view"] for r in result["rows"]})
    assert views == ["view0", "view1"]
    assert {r["class"] for r in result["rows"] if r["mesh"] == "m1"} == \
        {"thing"}
    assert {r["class"] for r in result["rows"] if r["mesh"] == "m2"} == {""}
    ours = [r for r in result["rows"] if r["method"] == "ours"]
    assert all(0.0 < r["coverage"] <= 1.0 for r in ours)
    assert result["methods"]["ours_decomposed"] is None


def test_validate_mesh_vertices(meshes):
    plain = dsavoid.validate(meshes, points=300, mesh_vertices=False)
    result = dsavoid.validate(meshes, points=300)
    assert plain["run"]["mesh_vertices"] is False
    assert result["run"]["mesh_vertices"] is True
    for r in result["rows"]:
        assert r["coverage"] == 1.0, (r["mesh"], r["method"])


def test_validate_bad_input(meshes, tmp_path):
    with pytest.raises(OSError, match="validate: meshes_dir: '.*' is not a "
                       "folder"):
        dsavoid.validate(str(tmp_path / "missing"))
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="no .off, .obj or .ply mesh"):
        dsavoid.validate(str(tmp_path / "empty"))
    for kwargs, message in [
            ({"views": 0}, "views"), ({"views": "some"}, "views"),
            ({"views": 1.5}, "views"), ({"views": 1001}, "views"),
            ({"points": 5}, "points"), ({"jobs": 0}, "jobs"),
            ({"max_parts": 1}, "max_parts"), ({"max_parts": 65}, "max_parts"),
            ({"size": -1.0}, "size"), ({"size": float("nan")}, "size"),
            ({"seed": -1}, "seed"),
            ({"max_volume_ratio": 0.5}, "max_volume_ratio"),
            ({"noise_margin": -0.1}, "noise_margin")]:
        with pytest.raises(ValueError, match=message):
            dsavoid.validate(meshes, **kwargs)
    with pytest.raises(OSError, match="cannot read"):
        dsavoid.validate(meshes, classes=str(tmp_path / "none.csv"))
    bad = tmp_path / "bad.csv"
    bad.write_text("name,label\nm1,Box\n")
    with pytest.raises(ValueError, match="bad.csv: line 1: expected the "
                       "header model,class"):
        dsavoid.validate(meshes, classes=str(bad))
    cla = tmp_path / "bad.cla"
    cla.write_text("PSB 2\n")
    with pytest.raises(ValueError, match="bad.cla: \\(file\\): expected the "
                       "header 'PSB 1'"):
        dsavoid.validate(meshes, classes=str(cla))
