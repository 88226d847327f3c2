"""Design studies over parameter grids, locally or on Dask distributed.

The variants come from the Rust library (``gearflex::sweep::Grid``): the product of
the grid, the first path varying slowest, numbered from 0 — the same numbering as
``gearflex sweep``. Each variant is one task: the model with the variant's changes,
run with the same options; a variant that fails keeps its row, with the error text.

Without a client the variants run in this process on every core (rayon, the GIL
released). With a ``dask.distributed.Client`` each variant is a Dask task: the model
(its TOML text, a few kB) is scattered once to the workers, tasks return only the
summary figures, and the table is put together here. Point the client at any
scheduler (``Client("tcp://scheduler:8786")``, or a ``dask_jobqueue.SLURMCluster``)
and the same code runs on a cluster; the workers need this package installed.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence, Tuple

from . import _core

Figures = Optional[List[Tuple[str, str, float]]]


def _task(model, sets, options) -> Tuple[Figures, Optional[str]]:
    """One variant on a worker (module level, so workers can import it)."""
    core = model._core if hasattr(model, "_core") else model
    return _core.run_variant(core, [tuple(s) for s in sets], options)


def client_for(workers: Optional[int] = None, scheduler: Optional[str] = None):
    """A Dask client for a study script's flags: ``scheduler`` (an address) connects to
    an existing cluster, ``workers`` starts a LocalCluster of that many single-threaded
    workers; neither gives None (run here)."""
    if not (workers or scheduler):
        return None
    from dask.distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler)
    return Client(LocalCluster(n_workers=workers, threads_per_worker=1))


class Sweep:
    """A finished sweep: ``table`` (pandas DataFrame, one row per variant: ``variant``,
    one column per grid path, one per summary figure headed ``name [unit]``,
    ``error``) and ``result(i)``, the whole run of variant ``i`` (computed on demand,
    here)."""

    def __init__(self, model, grid: Dict[str, Sequence[Any]], variants, rows, options):
        import pandas as pd

        self.model = model
        self.grid = dict(grid)
        self.variants = variants
        self.options = dict(options)
        # figure columns in first-seen order, as gearflex::sweep::figure_columns
        fig_cols: List[Tuple[str, str]] = []
        for _, figs, _ in rows:
            for n, u, _ in figs or []:
                if all(n != c for c, _ in fig_cols):
                    fig_cols.append((n, u))
        records = []
        for (i, figs, error), sets in zip(rows, variants):
            rec: Dict[str, Any] = {"variant": i}
            for p, v in sets:
                rec[p] = v
            values = {n: v for n, _, v in (figs or [])}
            for n, u in fig_cols:
                rec[f"{n} [{u}]"] = values.get(n, float("nan"))
            rec["error"] = error
            records.append(rec)
        columns = ["variant", *self.grid.keys(), *[f"{n} [{u}]" for n, u in fig_cols], "error"]
        self.table = pd.DataFrame.from_records(records, columns=columns)
        self.units = {f"{n} [{u}]": u for n, u in fig_cols}
        self._runs: Dict[int, Any] = {}

    def result(self, i: int):
        """The whole :class:`gearflex.Run` of variant ``i`` (run here, then kept)."""
        if i not in self._runs:
            self._runs[i] = self.model.with_changes(dict(self.variants[i])).run(**self.options)
        return self._runs[i]

    @property
    def failed(self):
        """The rows of variants that failed."""
        return self.table[self.table["error"].notna()]

    def __repr__(self) -> str:
        return f"Sweep({len(self.table)} variants of {self.model.name!r}, {len(self.failed)} failed)"


def sweep(
    model,
    grid: Dict[str, Sequence[Any]],
    client=None,
    jobs: int = 0,
    progress=None,
    **options,
) -> Sweep:
    """Run ``model`` (a :class:`gearflex.Model`, a path or ``builtin:NAME``) for every
    point of ``grid`` = ``{path: [values], ...}``.

    client: None runs the variants here (``jobs`` at a time, 0: one per core, rayon);
        a ``dask.distributed.Client`` runs each variant as a Dask task.
    options: passed to :meth:`gearflex.Model.run` (``duration_s``, ``output_step_s``,
        ``step_s``, ``torques_nm``).
    progress: ``callback(stage, done, total, unit, finished)`` on finished variants.
    """
    from . import Model

    m = model if isinstance(model, Model) else Model.open(model)
    axes = [(p, list(v)) for p, v in grid.items()]
    variants = _core.variants(axes)
    bad = set(options) - {"duration_s", "output_step_s", "step_s", "torques_nm"}
    if bad:
        raise _core.GearflexError(
            f"invalid parameter `{sorted(bad)[0]}`: sweep options are duration_s, output_step_s, step_s, torques_nm"
        )
    if client is None:
        rows = _core.sweep_local(m._core, axes, options, jobs, progress)
    else:
        remote_model = client.scatter(m._core, broadcast=True)
        futures = [
            client.submit(_task, remote_model, sets, options, pure=False, key=f"gearflex-variant-{i}-{id(variants)}")
            for i, sets in enumerate(variants)
        ]
        rows = []
        if progress is not None:
            from dask.distributed import as_completed

            done = 0
            for _ in as_completed(futures):
                done += 1
                progress("sweep", done, len(futures), "variants", done == len(futures))
        for i, (figs, error) in enumerate(client.gather(futures)):
            rows.append((i, figs, error))
    return Sweep(m, grid, variants, rows, options)
