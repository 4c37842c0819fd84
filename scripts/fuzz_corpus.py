#!/usr/bin/env python3
"""Writes the seed corpus of every fuzz target (tests/fuzz/fuzz_targets.h)
from the project's own fixtures: OUT/<target>/<seed>.

    scripts/fuzz_corpus.py OUT

Clouds and meshes are written here in every encoding the readers take (PCD
ascii / binary / binary_compressed, PLY ascii / binary little and big
endian), YAML seeds are the shipped configs, CSV and npy seeds small point
tables. Standard library only; deterministic."""
import math
import os
import shutil
import struct
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def points(n=24):
    """A small deterministic cloud on a ball."""
    out = []
    for i in range(n):
        t = 2 * math.pi * i / n
        z = -1 + 2 * (i + 0.5) / n
        r = math.sqrt(1 - z * z)
        out.append((0.1 * r * math.cos(3 * t), 0.1 * r * math.sin(3 * t), 0.1 * z))
    return out


def lzf_literal(data):
    """LZF with literal runs only (control byte c < 32: c + 1 literal bytes),
    a valid stream for any LZF decoder."""
    out = bytearray()
    for i in range(0, len(data), 32):
        chunk = data[i:i + 32]
        out.append(len(chunk) - 1)
        out += chunk
    return bytes(out)


def pcd_seeds(pts):
    header = ("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
              "COUNT 1 1 1\nWIDTH %d\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
              "POINTS %d\n" % (len(pts), len(pts)))
    ascii_ = header + "DATA ascii\n" + "".join(
        "%.6f %.6f %.6f\n" % p for p in pts)
    binary = (header + "DATA binary\n").encode() + b"".join(
        struct.pack("<3f", *p) for p in pts)
    # binary_compressed stores the fields one after the other (SoA).
    soa = b"".join(struct.pack("<%df" % len(pts), *[p[k] for p in pts])
                   for k in range(3))
    packed = lzf_literal(soa)
    compressed = ((header + "DATA binary_compressed\n").encode() +
                  struct.pack("<II", len(packed), len(soa)) + packed)
    organized = ascii_.replace("WIDTH %d\nHEIGHT 1" % len(pts),
                               "WIDTH %d\nHEIGHT 2" % (len(pts) // 2))
    return {"ascii.pcd": ascii_.encode(), "binary.pcd": binary,
            "compressed.pcd": compressed, "organized.pcd": organized.encode()}


TETRA_V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
TETRA_F = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]


def ply_seeds(pts):
    seeds = {}
    head = ("ply\nformat %s 1.0\nelement vertex %d\nproperty float x\n"
            "property float y\nproperty float z\n")
    # Cloud (first byte odd: the cloud reader) in three encodings.
    seeds["cloud_ascii.ply"] = b"\x01" + (
        head % ("ascii", len(pts)) + "end_header\n" +
        "".join("%.6f %.6f %.6f\n" % p for p in pts)).encode()
    for name, fmt, order in (("le", "binary_little_endian", "<"),
                             ("be", "binary_big_endian", ">")):
        seeds["cloud_%s.ply" % name] = b"\x01" + (
            head % (fmt, len(pts)) + "end_header\n").encode() + b"".join(
                struct.pack(order + "3f", *p) for p in pts)
    # Mesh (first byte even: the mesh reader).
    mesh_head = head % ("ascii", 4) + (
        "element face 4\nproperty list uchar int vertex_indices\nend_header\n")
    seeds["mesh_ascii.ply"] = b"\x00" + (
        mesh_head + "".join("%g %g %g\n" % v for v in TETRA_V) +
        "".join("3 %d %d %d\n" % f for f in TETRA_F)).encode()
    mesh_le = (head % ("binary_little_endian", 4) +
               "element face 4\nproperty list uchar int vertex_indices\n"
               "end_header\n").encode()
    mesh_le += b"".join(struct.pack("<3f", *v) for v in TETRA_V)
    mesh_le += b"".join(struct.pack("<B3i", 3, *f) for f in TETRA_F)
    seeds["mesh_le.ply"] = b"\x00" + mesh_le
    return seeds


def off_seeds():
    seeds = {"tetra.off": ("OFF\n4 4 6\n" + "".join(
        "%g %g %g\n" % v for v in TETRA_V) + "".join(
            "3 %d %d %d\n" % f for f in TETRA_F)).encode()}
    meshes = os.path.join(ROOT, "data", "meshes")
    for name in sorted(os.listdir(meshes)):
        if name.endswith(".off"):
            with open(os.path.join(meshes, name), "rb") as f:
                data = f.read()
            if len(data) <= 64 * 1024:
                seeds[name] = data
    return seeds


def obj_seeds():
    text = "# tetrahedron\n" + "".join("v %g %g %g\n" % v for v in TETRA_V)
    text += "".join("f %d %d %d\n" % tuple(i + 1 for i in f) for f in TETRA_F)
    slashes = text.replace("f 1 3 2", "f 1/1/1 3/3/3 2/2/2").replace(
        "f 1 2 4", "f -4 -3 -1")
    return {"tetra.obj": text.encode(), "slashes.obj": slashes.encode()}


def files(folder, suffix):
    out = {}
    path = os.path.join(ROOT, folder)
    for name in sorted(os.listdir(path)):
        if name.endswith(suffix):
            with open(os.path.join(path, name), "rb") as f:
                out[name] = f.read()
    return out


def csv_seeds():
    with open(os.path.join(ROOT, "data", "default_points.csv"), "rb") as f:
        lines = f.read().split(b"\n")
    two = b"\n".join(lines[:40]) + b"\n"
    three = b"x1,x2,x3\n" + b"".join(
        b"%.17g,%.17g,%.17g\n" % p for p in points(12))
    # First byte: the dimension 2 + b % 6.
    return {"d2.csv": b"\x00" + two, "d3.csv": b"\x01" + three,
            "crlf.csv": b"\x00" + two.replace(b"\n", b"\r\n")}


def npy_seeds():
    pts = points(8)
    header = "{'descr': '<f8', 'fortran_order': False, 'shape': (%d, 3), }" % (
        len(pts))
    header += " " * ((-(10 + len(header) + 1)) % 64) + "\n"
    data = (b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) +
            header.encode() + b"".join(struct.pack("<3d", *p) for p in pts))
    return {"d3.npy": b"\x01" + data}


def classes_seeds():
    """classes.csv (first byte even) and the benchmark's .cla (odd), as the
    validate tests write them, and the shared PSB classes.csv if present."""
    seeds = {
        "classes.csv": b"\x00model,class\nm1,Box\nm2,Can\nm3,Ball\n",
        "extra_crlf.csv": b"\x00model,class,extra\r\nm1,Box,1\r\n\r\nm2,Can\r\n",
        "test.cla": b"\x01PSB 1\n2 3\n\nmug 0 2\n4\n7\n\nlamp 0 1\n9\n",
        "nested.cla": b"\x01PSB 1\n3 2\n\nfurniture 0 0\n\n"
                      b"chair furniture 1\n12\n\ntable furniture 1\n345\n",
    }
    psb = os.path.join(os.path.dirname(ROOT), "shared", "data", "psb",
                       "classes.csv")
    if os.path.isfile(psb) and os.path.getsize(psb) <= 64 * 1024:
        with open(psb, "rb") as f:
            seeds["psb_classes.csv"] = b"\x00" + f.read()
    return seeds


def perception_config_seeds():
    """The shipped perception config, the empty config and one that sets
    the optional values (crop box, up direction) and decomposition."""
    seeds = files("configs", "perception.yaml")
    seeds["empty.yaml"] = b"{}\n"
    seeds["set.yaml"] = (
        b"version: 1\nfilter:\n  crop_box: {min: [-1, -1, 0], max: [1, 1, 2]}\n"
        b"  voxel_size: 0\nplane:\n  up: [0, 0, 1]\n  objects: above\n"
        b"fit:\n  decomposition: {max_parts: 4}\n"
        b"  outliers: {enabled: true}\norganized: {enabled: false}\n")
    return seeds


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: scripts/fuzz_corpus.py OUT")
    out = sys.argv[1]
    pts = points()
    scenes = files("configs/scenes", ".yaml")
    scenes.update(files("configs/templates", ".yaml"))
    library = files("configs/library", ".yaml")
    targets = {
        "pcd": pcd_seeds(pts), "ply": ply_seeds(pts), "off": off_seeds(),
        "obj": obj_seeds(), "scene": scenes,
        "stream": files("configs/streams", ".yaml"),
        "library_entry": library,
        "field_csv": csv_seeds(), "field_npy": npy_seeds(),
        "classes": classes_seeds(),
        "perception_config": perception_config_seeds(),
    }
    for target, seeds in targets.items():
        folder = os.path.join(out, target)
        shutil.rmtree(folder, ignore_errors=True)
        os.makedirs(folder)
        for name, data in seeds.items():
            with open(os.path.join(folder, name), "wb") as f:
                f.write(data)
    print("fuzz corpus: %d targets, %d seeds -> %s" % (
        len(targets), sum(len(s) for s in targets.values()), out))


if __name__ == "__main__":
    main()
