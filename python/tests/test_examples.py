"""The two Python studies at their quick size: locally and on a Dask LocalCluster of
two worker processes, with identical tables."""

import importlib.util

import pandas as pd
import pytest


def _load(root, name):
    spec = importlib.util.spec_from_file_location(name, root / "python" / "examples" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        with distributed.Client(c) as cl:
            yield cl


@pytest.mark.parametrize("name", ["web_study", "housing_walls"])
def test_study_runs_locally_and_on_a_local_cluster_alike(root, client, name):
    mod = _load(root, name)
    local = mod.study(quick=True)
    remote = mod.study(client=client, quick=True)
    assert local.table["error"].isna().all(), local.failed
    pd.testing.assert_frame_equal(local.table, remote.table, check_exact=True)
    for f in mod.FIGURES:
        assert (local.table[f] > 0).all(), f

