"""Thick web against thin web: the seed-004 pair with the driven gear as a
Guyan-reduced solid FE body (Bruzzone & Rosso 2022), the web thickness being which
built-in gear-body mesh the model uses. Both run the 1000 -> 10000 rpm run-up; the
table compares the largest dynamic mesh force, the dynamic factor and its speed, and
the pinion-shaft torque.

With the built-in models' own damping (seed 004's Rayleigh pair) the run-ups lose
contact and are chaotic (docs/runup.md, "Chaos"): each variant's numbers are one
sample, and their ratio can fall on either side of 1. The Rust main job
(`cargo run --release --example web_flexibility`) compares the webs on a round-off
ensemble; this example shows the sweep machinery.

    python web_study.py            # full 5 s run-ups
    python web_study.py --quick    # 0.1 s run-ups
    python web_study.py --dask 2   # on a LocalCluster of 2 workers
"""

import argparse
import time

import gearflex

WEBS = ["builtin:seed004-gear-thick", "builtin:seed004-gear-thin"]
FIGURES = ["max:force:mesh1 [N]", "df_max [-]", "df_max_rpm [rpm]", "max_abs:pinion_torque_Nm [N m]"]


def study(client=None, quick=False):
    """The two-variant sweep over the gear-body mesh; returns the gearflex.Sweep."""
    model = gearflex.Model.builtin("seed004_fe_thick")
    if quick:
        model.set("run.duration_s", 0.1)
    return gearflex.sweep(model, {"fe_bodies.gear_body.mesh": WEBS}, client=client)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="0.1 s run-ups")
    p.add_argument("--dask", type=int, metavar="N", help="run on a LocalCluster of N workers")
    p.add_argument("--scheduler", help="run on the Dask scheduler at this address")
    a = p.parse_args(argv)
    client = gearflex.sweep_client_for(a.dask, a.scheduler)
    t0 = time.time()
    s = study(client=client, quick=a.quick)
    print(s.table[["fe_bodies.gear_body.mesh", *FIGURES]].to_string(index=False))
    thick, thin = s.table.iloc[0], s.table.iloc[1]
    for f in FIGURES:
        print(f"thin / thick {f}: {thin[f] / thick[f]:.4f}")
    print(f"{len(s.table)} variants in {time.time() - t0:.1f} s wall ({'Dask' if client else 'local'})")
    if client is not None:
        client.close()
    return s


if __name__ == "__main__":
    main()
