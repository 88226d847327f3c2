"""Housing design study: the seed-004 gear pair in a Guyan-reduced box housing on ball
bearings, the housing wall thickness varied (seed 002's design variable, 10-50 mm).

Each variant re-meshes and re-reduces the housing and runs the 1000 -> 10000 rpm
run-up; the table gives the largest mesh force, dynamic factor and bearing forces per
wall. Run it here on every core, on a local Dask cluster, or on any Dask scheduler:

    python housing_walls.py                  # 5 walls, full 5 s run-ups, this machine
    python housing_walls.py --quick          # 2 walls, 0.1 s run-ups (a smoke test)
    python housing_walls.py --dask 2         # the same on a LocalCluster of 2 workers
    python housing_walls.py --scheduler tcp://host:8786
"""

import argparse
import sys
import time

import gearflex

WALLS_M = [0.010, 0.020, 0.030, 0.040, 0.050]
QUICK_WALLS_M = [0.010, 0.030]
FIGURES = [
    "max:force:mesh1 [N]",
    "df_max [-]",
    "max_abs:B1_1_radial_force_N [N]",
    "max_abs:B2_1_radial_force_N [N]",
]


def study(client=None, quick=False):
    """The sweep over wall thickness; returns the gearflex.Sweep."""
    model = gearflex.Model.builtin("seed004_housing")
    options = {}
    if quick:
        # a 0.1 s run-up through the same speed range: quick, not converged
        model.set("run.duration_s", 0.1)
    walls = QUICK_WALLS_M if quick else WALLS_M
    return gearflex.sweep(model, {"fe_bodies.housing.housing.wall_m": walls}, client=client, **options)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="2 walls, 0.1 s run-ups")
    p.add_argument("--dask", type=int, metavar="N", help="run on a LocalCluster of N workers")
    p.add_argument("--scheduler", help="run on the Dask scheduler at this address")
    p.add_argument("--out", help="write the table to this CSV file")
    a = p.parse_args(argv)
    client = gearflex.sweep_client_for(a.dask, a.scheduler)
    t0 = time.time()
    s = study(client=client, quick=a.quick)
    wall = time.time() - t0
    cols = ["fe_bodies.housing.housing.wall_m", *FIGURES]
    print(s.table[cols].to_string(index=False))
    if len(s.failed):
        print(s.failed[["variant", "error"]].to_string(index=False), file=sys.stderr)
    print(f"{len(s.table)} variants in {wall:.1f} s wall ({'Dask' if client else 'local'})")
    if a.out:
        s.table.to_csv(a.out, index=False)
    if client is not None:
        client.close()
    return s


if __name__ == "__main__":
    main()
