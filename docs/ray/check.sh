#!/usr/bin/env bash
# Runs docs/ray/dataset.py on a local Ray cluster of two worker nodes and checks that the
# merged dataset equals the one `ema-twin dataset` writes on one machine, byte for byte (CSV)
# and value for value (Parquet). Needs a Python with Ray (`pip install ray`), as PYTHON.
#
#     PYTHON=/path/to/python bash docs/ray/check.sh [RUNS] [SHARDS]
set -euo pipefail
cd "$(dirname "$0")/../.."
python="${PYTHON:-python3}"
runs="${1:-60}"
shards="${2:-7}"
cargo build --release --quiet
bin="$PWD/target/release/ema-twin"
work="$(mktemp -d)"
port=$((20000 + RANDOM % 20000))
cleanup() {
  "$python" -m ray.scripts.scripts stop --force >/dev/null 2>&1 || true
  rm -rf "$work"
}
trap cleanup EXIT
ray() { "$python" -m ray.scripts.scripts "$@"; }
# Ray asks for a token shared by the cluster's nodes: one of its own, for this check alone.
export RAY_AUTH_TOKEN_PATH="$work/token"
"$python" -c 'import secrets; print(secrets.token_hex(32))' > "$RAY_AUTH_TOKEN_PATH"
# A head node that runs no tasks, and two worker nodes of one CPU each.
ray start --head --node-ip-address 127.0.0.1 --port "$port" --num-cpus 0 --disable-usage-stats >/dev/null
ray start --address "127.0.0.1:$port" --node-ip-address 127.0.0.1 --num-cpus 1 >/dev/null
ray start --address "127.0.0.1:$port" --node-ip-address 127.0.0.1 --num-cpus 1 >/dev/null
"$bin" dataset --runs "$runs" --out "$work/single.csv" >/dev/null
for format in csv parquet; do
  "$python" docs/ray/dataset.py --binary "$bin" --address "127.0.0.1:$port" --runs "$runs" \
    --shards "$shards" --format "$format" --work "$work/$format" --out "$work/merged-$format.$format"
done
cmp "$work/single.csv" "$work/merged-csv.csv"
# The Parquet merge, written back as CSV by a merge of one part, is the same bytes again.
"$bin" dataset merge "$work/merged-parquet.parquet" --out "$work/back.csv" >/dev/null
cmp "$work/single.csv" "$work/back.csv"
nodes=$(ray status --address "127.0.0.1:$port" 2>/dev/null | grep -c "node_" || true)
echo "ray check passed: $runs runs in $shards shards on $nodes nodes; merged CSV and Parquet equal the single-machine dataset"
