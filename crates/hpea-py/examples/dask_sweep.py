"""A design sweep on Dask: a LocalCluster on this machine, or a real cluster.

    python crates/hpea-py/examples/dask_sweep.py                     # LocalCluster, 2 workers
    python crates/hpea-py/examples/dask_sweep.py --points 1000000    # the README's figure
    python crates/hpea-py/examples/dask_sweep.py --scheduler tcp://host:8786
    python crates/hpea-py/examples/dask_sweep.py --slurm 4           # dask-jobqueue, 4 jobs

The grid is the electric arm on the head, speeds x contact distances (a square grid of about
`--points` points). The sweep is split into `--shards` slices by the rule of
`hpea sweep --shard K/N`, one task each; the merged columns equal `hpea.sweep` of the same
arguments (`--check` compares them, which runs the sweep a second time on this machine).
"""

import argparse
import math
import time

import numpy as np

import hpea
import hpea.distributed


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--points", type=int, default=10_000, help="about this many points")
    ap.add_argument("--shards", type=int, default=16)
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster workers")
    ap.add_argument("--scheduler", help="address of a running Dask scheduler")
    ap.add_argument("--slurm", type=int, metavar="JOBS", help="SLURM jobs through dask-jobqueue")
    ap.add_argument("--check", action="store_true", help="compare with hpea.sweep on this machine")
    args = ap.parse_args()

    side = max(1, math.isqrt(args.points))
    axes = dict(
        actuators=["electric"],
        speeds_m_per_s=np.linspace(0.05, 0.5, side).tolist(),
        contact_distances_m=np.linspace(0.3, 0.9, side).tolist(),
        body_regions=["skull-and-forehead"],
    )

    from dask.distributed import Client, LocalCluster

    if args.scheduler:
        client, cluster = Client(args.scheduler), None
    elif args.slurm:
        from dask_jobqueue import SLURMCluster  # pip install dask-jobqueue

        cluster = SLURMCluster(cores=8, processes=1, memory="8GB", walltime="01:00:00")
        cluster.scale(jobs=args.slurm)
        client = Client(cluster)
    else:
        # One process per worker, one Dask thread each: every task runs its slice on all
        # the worker's cores (rayon) with the GIL released.
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, dashboard_address=None)
        client = Client(cluster)
    try:
        n_workers = len(client.scheduler_info()["workers"])
        t0 = time.perf_counter()
        cols = hpea.distributed.sweep(client, shards=args.shards, threads=None if args.scheduler or args.slurm else 1, **axes)
        dt = time.perf_counter() - t0
        n = len(cols["index"])
        verdicts, counts = np.unique(cols["verdict"], return_counts=True)
        print(f"{n} points in {dt:.1f} s on {n_workers} workers ({args.shards} shards): "
              + ", ".join(f"{c} {v}" for v, c in zip(verdicts, counts)))
        passing = cols["speed_m_per_s"][cols["verdict"] == "PASS"]
        if passing.size:
            print(f"fastest passing point: {passing.max():.4f} m/s")
        if args.check:
            t0 = time.perf_counter()
            local = hpea.sweep(**axes)
            dt_local = time.perf_counter() - t0
            same = all(np.array_equal(cols[k], local[k], equal_nan=cols[k].dtype == np.float64) for k in cols)
            print(f"hpea.sweep on this machine: {dt_local:.1f} s; equal: {same}")
            if not same:
                raise SystemExit("the distributed sweep differs from hpea.sweep")
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


if __name__ == "__main__":
    main()
