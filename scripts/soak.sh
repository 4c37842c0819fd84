#!/usr/bin/env bash
# Randomized safety at scale (issue 13, docs/reliability.md): the million
# trajectories of `dsavoid soak`, split into shards.
#
#   scripts/soak.sh [--scenes N] [--shards K] [--out DIR]
#       runs shards 0..K-1 of scenes 0..N-1 (default 100000 scenes x 10
#       trajectories, K = 8) one after the other on every core, then merges
#       them into DIR/summary.json (default soak/);
#   scripts/soak.sh --shard I/K [--scenes N] [--out DIR]
#       runs shard I only into DIR/shard_I.json (one array job of a cluster:
#       e.g. Slurm `--array=0-K-1` with I = $SLURM_ARRAY_TASK_ID);
#   scripts/soak.sh --merge [--out DIR]
#       merges every DIR/shard_*.json into DIR/summary.json;
#   --fit (with any of the above): the fit soak instead, `dsavoid soak
#       --fit` on --scenes N clouds (default 10000) into DIR (default
#       soak-fit/);
#   --stream (with any of the above): the stream soak instead, `dsavoid
#       soak --stream` on --scenes N random stream scenes (default 1000)
#       into DIR (default soak-stream/).
#
# A shard already written (its JSON present) is not run again, so an
# interrupted run resumes. Exit code 1 if a trajectory (cloud, scene) broke
# a property.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
scenes=""
shards=8
out=""
fit=0
stream=0
shard=""
merge_only=0
while (($#)); do
  case "$1" in
    --scenes) scenes="$2"; shift 2 ;;
    --shards) shards="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --shard) shard="$2"; shift 2 ;;
    --merge) merge_only=1; shift ;;
    --fit) fit=1; shift ;;
    --stream) stream=1; shift ;;
    *) echo "soak.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
if [ "$fit" = 1 ] && [ "$stream" = 1 ]; then
  echo "soak.sh: give either --fit or --stream, not both" >&2; exit 2
elif [ "$stream" = 1 ]; then
  scenes="${scenes:-1000}"; out="${out:-soak-stream}"
  kind=(--stream)
elif [ "$fit" = 1 ]; then
  scenes="${scenes:-10000}"; out="${out:-soak-fit}"
  kind=(--fit --clouds)
else
  scenes="${scenes:-100000}"; out="${out:-soak}"
  kind=(--scenes)
fi
bin="${DSAVOID_BIN:-$root/build/bin/dsavoid}"
if [ ! -x "$bin" ]; then
  source "$root/scripts/setup.sh"
  dsavoid_build dsavoid dsavoid-full
fi
mkdir -p "$out"

run_shard() {  # I K
  local file="$out/shard_$1.json"
  if [ -s "$file" ]; then return 0; fi
  echo "soak: shard $1/$2 of $scenes ${kind[*]}" >&2
  # Exit 1 (a failed trajectory) still writes the shard; the merge reports it.
  "$bin" soak "${kind[@]}" "$scenes" --shard "$1/$2" --out "$file" ||
    [ $? -eq 1 ]
}

if [ -n "$shard" ]; then
  run_shard "${shard%/*}" "${shard#*/}"
  exit 0
fi
if [ "$merge_only" = 0 ]; then
  for ((i = 0; i < shards; ++i)); do run_shard "$i" "$shards"; done
fi
shopt -s nullglob
files=("$out"/shard_*.json)
"$bin" soak --merge "${files[@]}" --out "$out/summary.json"
echo "soak: $out/summary.json" >&2
