"""Runs one ema-twin dataset as shards on a Ray cluster and merges them.

    python docs/ray/dataset.py --runs 100000 --shards 64 --out big.parquet [--address auto]

Each shard is a Ray task that calls the `ema-twin` binary (`dataset --shard K/M`), so the
cluster's nodes need the same binary (the manifests name its build, and `dataset merge`
refuses shards of different builds). The shard files go to --work (a folder every node can
write to and the driver can read: a shared file system on a real cluster); the merge runs on
the driver and checks that the shards' manifests agree and cover every run once.

Ray schedules, retries and places the tasks; ema-twin only computes rows. Nothing here is
specific to Ray beyond `ray.remote`: the same contract runs as a Slurm job array or a
Kubernetes Indexed Job (docs/scale.md).
"""

import argparse
import os
import subprocess
import sys

import ray


def shard_task(binary, runs, seed, index, count, path, extra):
    """Writes shard `index` of `count` to `path`; returns what ema-twin printed."""
    cmd = [binary, "dataset", "--runs", str(runs), "--seed", str(seed),
           "--shard", f"{index}/{count}", "--jobs", "1", "--out", path, *extra]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"shard {index}/{count} failed ({done.returncode}): {done.stderr.strip()}")
    return done.stdout.strip()


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--binary", default=os.environ.get("EMA_TWIN", "ema-twin"), help="the ema-twin binary")
    p.add_argument("--runs", type=int, default=667)
    p.add_argument("--seed", type=int, default=2018)
    p.add_argument("--shards", type=int, required=True)
    p.add_argument("--out", required=True, help="merged dataset (.csv or .parquet)")
    p.add_argument("--work", default="shards", help="folder for the shard files")
    p.add_argument("--format", choices=["csv", "parquet"], default="csv", help="format of the shard files")
    p.add_argument("--address", default=None, help="Ray cluster address (default: start a local one)")
    p.add_argument("--cpus-per-task", type=float, default=1.0)
    p.add_argument("extra", nargs="*", help="further `dataset` options after --, e.g. -- --ideal")
    a = p.parse_args(argv)

    binary = os.path.abspath(a.binary) if os.path.sep in a.binary else a.binary
    os.makedirs(a.work, exist_ok=True)
    ray.init(address=a.address)
    task = ray.remote(num_cpus=a.cpus_per_task, max_retries=2)(shard_task)
    paths = [os.path.abspath(os.path.join(a.work, f"shard-{k:05d}-of-{a.shards}.{a.format}"))
             for k in range(a.shards)]
    pending = [task.remote(binary, a.runs, a.seed, k, a.shards, paths[k], a.extra) for k in range(a.shards)]
    for k, line in enumerate(ray.get(pending)):
        print(f"[{k + 1}/{a.shards}] {line}", file=sys.stderr)
    ray.shutdown()
    merged = subprocess.run([binary, "dataset", "merge", *paths, "--out", a.out], capture_output=True, text=True)
    sys.stderr.write(merged.stderr)
    if merged.returncode != 0:
        sys.exit(merged.returncode)
    print(merged.stdout.strip())


if __name__ == "__main__":
    main(sys.argv[1:])
