"""Sweeps: the variant order, local against a Dask LocalCluster, and the Python
package against the command line on the same model."""

import csv
import io

import numpy as np
import pandas as pd
import pytest

import gearflex
from gearflex import Model

GRID = {
    "inertias.motor.inertia_kg_m2": [1e-4, 2e-4, -1.0],
    "shafts.output.stiffness_nm_per_rad": [17.4, 500.0],
}


def test_variants_are_the_product_first_path_slowest():
    v = gearflex.variants({"a": [1, 2], "b": ["x", "y", "z"]})
    assert [dict(s) for s in v] == [{"a": a, "b": b} for a in (1, 2) for b in ("x", "y", "z")]
    with pytest.raises(gearflex.GearflexError, match="at least one value"):
        gearflex.variants({"a": []})


def test_local_sweep_keeps_failures_and_obeys_linearity():
    s = gearflex.sweep("builtin:seed001_space_drive", GRID, duration_s=0.02)
    t = s.table
    assert list(t["variant"]) == list(range(6))
    assert t.loc[t["inertias.motor.inertia_kg_m2"] < 0, "error"].str.contains("must be > 0").all()
    ok = t[t["error"].isna()]
    assert len(ok) == 4
    # until the first tooth contact, motor and gear1 are a free pair under the motor's
    # constant torque: their angular momentum is T t in every variant (conservation)
    m = Model.builtin("seed001_space_drive")
    torque = m.get("torques")[0]["torque_nm"]
    j_gear1 = m.get("inertias.gear1.inertia_kg_m2")
    for i in ok["variant"]:
        r = s.result(int(i))
        free = r["force:pair1"] == 0.0
        assert free.sum() > 100
        j_motor = dict(s.variants[i])["inertias.motor.inertia_kg_m2"]
        momentum = j_motor * r["speed:motor"] + j_gear1 * r["speed:gear1"]
        np.testing.assert_allclose(momentum[free], torque * r["time"][free], rtol=1e-6, atol=1e-12)
    w = "max:speed:motor [rad/s]"
    # the whole run of a variant on demand equals its row
    r = s.result(1)
    assert r.summary["max:speed:motor"] == t.loc[1, w]


def test_dask_local_cluster_gives_the_local_table():
    distributed = pytest.importorskip("distributed")
    local = gearflex.sweep("builtin:seed001_space_drive", GRID, duration_s=0.02)
    seen = []
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        with distributed.Client(c) as client:
            remote = gearflex.sweep(
                "builtin:seed001_space_drive",
                GRID,
                client=client,
                duration_s=0.02,
                progress=lambda *a: seen.append(a),
            )
            workers = len(client.scheduler_info()["workers"])
    assert workers == 2
    pd.testing.assert_frame_equal(local.table, remote.table, check_exact=True)
    assert seen[-1][1:] == (6, 6, "variants", True)


def test_the_cli_sweep_and_run_give_the_packages_numbers(tmp_path, cli):
    grid = {"inertias.motor.inertia_kg_m2": [1e-4, 2e-4]}
    s = gearflex.sweep("builtin:seed001_space_drive", grid, duration_s=0.02)
    cli(
        "sweep", "builtin:seed001_space_drive", "--grid", "inertias.motor.inertia_kg_m2=1e-4,2e-4",
        "--duration-s", "0.02", "--out", tmp_path, "--quiet", "--signals",
    )
    table = pd.read_csv(tmp_path / "sweep.csv")
    assert list(table.columns) == list(s.table.columns)
    figures = [c for c in table.columns if c.endswith("]")]
    np.testing.assert_allclose(table[figures].to_numpy(), s.table[figures].to_numpy(), rtol=1e-9, atol=1e-300)
    # a variant's signals, written by the CLI, equal the package's run to the last digit
    run = s.result(1)
    rows = list(csv.reader(io.StringIO((tmp_path / "variant_1.csv").read_text())))
    assert rows[0] == run.names
    got = np.array(rows[1:], dtype=float)
    for j, n in enumerate(run.names):
        np.testing.assert_array_equal(got[:, j], run[n], err_msg=n)
    # and `gearflex run` on the model file writes the same drivetrain run
    root = tmp_path / "run"
    changed = _write(tmp_path, "inertias.motor.inertia_kg_m2", 2e-4)
    cli("run", changed, "--duration-s", "0.02", "--out", root, "--quiet")
    cli_run = pd.read_csv(root / "torsional.csv")
    assert list(cli_run.columns) == run.names
    np.testing.assert_array_equal(cli_run.to_numpy(), np.column_stack([run[n] for n in run.names]))


def _write(tmp_path, path, value):
    m = Model.builtin("seed001_space_drive")
    m.set(path, value)
    f = tmp_path / "changed.toml"
    f.write_text(m.text)
    return f
