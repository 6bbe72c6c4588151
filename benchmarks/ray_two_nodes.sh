#!/usr/bin/env bash
# A two-node Ray cluster on this machine (the README's "A Ray cluster", both nodes local): a head node and
# a second node with one CPU each, then the README's commands pointed at it:
#   1. gsj evaluate --ray ADDRESS: the JSON equals the one-process JSON (decision times aside); its two
#      actors need one CPU each and each node has one, so Ray places one on each node;
#   2. gsj tune --ray ADDRESS: a 4-trial ASHA sweep of short trials, the best YAML read by gsj train.
# The nodes are started with --block in the background and stopped by their pids (never `ray stop`, which
# would stop every Ray on the machine).
#
# Usage: bash benchmarks/ray_two_nodes.sh [PORT]      (default 6390; the work folder is a fresh mktemp -d)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
export PATH="$ROOT/.venv/bin:$PATH" MPLBACKEND=Agg
PORT=${1:-6390}
ADDR=127.0.0.1:$PORT
WORK=$(mktemp -d /tmp/gsj_two_nodes.XXXXXX)
pids=()
cleanup() {
  for ((i=${#pids[@]}-1; i>=0; i--)); do kill "${pids[i]}" 2>/dev/null || true; sleep 2; done
}
trap cleanup EXIT

ray start --head --port="$PORT" --num-cpus=1 --include-dashboard=false --temp-dir="$WORK/ray" --block \
  > "$WORK/head.log" 2>&1 &
pids+=($!)
for _ in $(seq 60); do python -c "import ray; ray.init(address='$ADDR', logging_level='ERROR')" 2>/dev/null && break; sleep 1; done
ray start --address="$ADDR" --num-cpus=1 --block > "$WORK/node2.log" 2>&1 &
pids+=($!)
python - "$ADDR" <<'EOF'
import sys, time
import ray
ray.init(address=sys.argv[1], logging_level="ERROR")
for _ in range(60):
    alive = [n for n in ray.nodes() if n["Alive"]]
    if len(alive) == 2:
        break
    time.sleep(1)
print("nodes:", [(n["NodeID"][:8], n["Resources"].get("CPU")) for n in alive])
assert len(alive) == 2 and all(n["Resources"].get("CPU") == 1.0 for n in alive), "expected two nodes of one CPU"
EOF

cd "$WORK"
EVAL=(gsj evaluate --suite heldout --limit 12 --methods greedy,oracle --seed 0 --no-progress)
t0=$(date +%s.%N); "${EVAL[@]}" --json one.json > one.txt; t1=$(date +%s.%N)
"${EVAL[@]}" --json cluster.json --ray "$ADDR" > cluster.txt; t2=$(date +%s.%N)
python - <<EOF
import json
def strip(path):
    recs = json.load(open(path))
    for r in recs:
        for k in ("solve_ms", "solve_ms_median", "solve_ms_max"):
            r.pop(k)
        for t in r["targets"]:
            t.pop("solve_ms")
    return recs
assert strip("one.json") == strip("cluster.json"), "the cluster's answers differ from one process'"
print("evaluate: the cluster's JSON equals one process' (decision times aside); "
      "one process %.1f s, the cluster (2 nodes) %.1f s" % ($t1 - $t0, $t2 - $t1))
EOF

cat > tiny.yml <<'EOF'
gsj/TunnelReach-v0:
  n_envs: 2
  n_timesteps: 512
  policy: 'MlpPolicy'
  n_steps: 64
  batch_size: 64
  n_epochs: 2
  learning_rate: !!float 3e-4
  policy_kwargs: "dict(net_arch=[32, 32])"
  search_space:
    learning_rate: loguniform(1e-4, 1e-3)
    env_kwargs.refresh_every: choice([500, 1000])
EOF
t0=$(date +%s)
gsj tune --conf-file tiny.yml --num-samples 4 --eval-freq 128 --eval-episodes 6 --out "$WORK/sweep" --ray "$ADDR"
echo "tune: 4 trials on the cluster in $(( $(date +%s) - t0 )) s"
gsj train --conf-file "$WORK/sweep/best.yml" -n 128 --eval-freq 0 --no-tensorboard --no-progress --out "$WORK/best_run" \
  | tail -2
echo "ok: two nodes, evaluate and tune on them ($WORK)"
