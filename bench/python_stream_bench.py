#!/usr/bin/env python3
"""dsavoid.stream against `dsavoid stream` on the same scene, same frames,
interleaved in one run: wall and CPU time of the whole call (the CLI's
include its process start and library loading; CPU of every thread, the
renderer's TBB workers included), and the loop's own CPU (cpu_s perception +
control of each summary: its two threads). The CLI runs twice: as is, and
with glibc's mmap threshold fixed at 32 MiB (MALLOC_MMAP_THRESHOLD_), the
state a long-lived Python process reaches after its first run with out=
(docs/performance.md: the per-frame buffers then stop being mmapped and
page-faulted afresh every frame). Both write summary.json, trajectory.csv and overview.png (the CLI
with --no-depth; Python with out=); Python also without out.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_stream_bench.py \
        [--frames 30] [--repeat 3] [--scene configs/streams/fig14_table_box.yaml]
"""
import argparse
import json
import os
import resource
import statistics
import subprocess
import tempfile
import time

import dsavoid

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--scene", default=os.path.join(
        ROOT, "configs", "streams", "fig14_table_box.yaml"))
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--bin", default=os.path.join(ROOT, "build", "bin",
                                                      "dsavoid"))
    args = parser.parse_args()
    fixed = dict(os.environ, MALLOC_MMAP_THRESHOLD_=str(32 << 20),
                 MALLOC_TRIM_THRESHOLD_=str(256 << 20))
    runs = {"cli": [], "cli, mmap threshold 32 MiB": [], "python, out=": [],
            "python": []}
    cpus = {k: [] for k in runs}
    loops = {k: [] for k in runs}

    def cpu(who):
        u = resource.getrusage(who)
        return u.ru_utime + u.ru_stime

    def loop_cpu(summary):
        return summary["cpu_s"]["perception"] + summary["cpu_s"]["control"]

    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeat):
            for name, env in (("cli", None),
                              ("cli, mmap threshold 32 MiB", fixed)):
                out = os.path.join(tmp, f"{len(runs[name])}{env is None}")
                t, c = time.perf_counter(), cpu(resource.RUSAGE_CHILDREN)
                subprocess.run([args.bin, "stream", args.scene, "--frames",
                                str(args.frames), "--out", out, "--no-depth"],
                               check=True, stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL, env=env)
                runs[name].append(time.perf_counter() - t)
                cpus[name].append(cpu(resource.RUSAGE_CHILDREN) - c)
                with open(os.path.join(out, "summary.json")) as f:
                    cli = json.load(f)
                loops[name].append(loop_cpu(cli))
            t, c = time.perf_counter(), cpu(resource.RUSAGE_SELF)
            py = dsavoid.stream(args.scene, frames=args.frames,
                                out=os.path.join(tmp, f"py{r}"))
            runs["python, out="].append(time.perf_counter() - t)
            cpus["python, out="].append(cpu(resource.RUSAGE_SELF) - c)
            loops["python, out="].append(loop_cpu(py))
            t, c = time.perf_counter(), cpu(resource.RUSAGE_SELF)
            bare = dsavoid.stream(args.scene, frames=args.frames)
            runs["python"].append(time.perf_counter() - t)
            cpus["python"].append(cpu(resource.RUSAGE_SELF) - c)
            loops["python"].append(loop_cpu(bare))
            assert py["control_steps"] == cli["control_steps"]
            assert py["min_clearance_m"] == cli["min_clearance_m"]
    base = statistics.median(runs["cli"])
    base_cpu = statistics.median(cpus["cli"])
    print(f"{os.path.relpath(args.scene, ROOT)}, {args.frames} frames, "
          f"{cli['control_steps']} control steps, median of {args.repeat}; "
          f"load average {os.getloadavg()[0]:.1f}")
    print("| run | call wall | wall / CLI | call CPU | CPU / CLI | loop CPU |")
    print("|---|---:|---:|---:|---:|---:|")
    for name in runs:
        call = statistics.median(runs[name])
        c = statistics.median(cpus[name])
        loop = statistics.median(loops[name])
        print(f"| {name} | {call:.2f} s | {call / base:.2f} | {c:.2f} s | "
              f"{c / base_cpu:.2f} | {loop:.2f} s |")
    print(f"python, out=, first run of the process: "
          f"{runs['python, out='][0]:.2f} s wall, "
          f"{cpus['python, out='][0]:.2f} s CPU, loop CPU "
          f"{loops['python, out='][0]:.2f} s")


if __name__ == "__main__":
    main()
