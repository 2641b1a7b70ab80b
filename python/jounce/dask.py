"""A study spread over a Dask cluster (``dask.distributed``): the designs cut into
batches, one task per batch, each task running its batch in Rust on a worker; the rows
gathered and written as the study's table — byte for byte what ``jounce study run``
writes on one machine. A search (``[optimizer]``) is spread the same way, a generation
at a time (:func:`optimize_study`): the optimiser asks here, the cluster evaluates.

The workers must read the study file (and its base config and road files) at the same
path: a shared filesystem on a cluster, the local disk on a ``LocalCluster``. The same
function runs on any Dask cluster: a ``LocalCluster``, ``dask_jobqueue.SLURMCluster``
on a Slurm machine, or a Kubernetes one (docs/python.md).
"""

from __future__ import annotations

import os
from typing import Any, Dict, List, Optional, Tuple, Union

from . import Outcome, Study

Row = Tuple[int, Optional[List[float]], Optional[str]]


def _run_batch(study_path: str, designs: List[int]) -> List[Row]:
    """A task: one batch of designs, run by the worker's Rust (GIL released)."""
    return Study(study_path).run_designs(designs)


def batches(n: int, size: int) -> List[List[int]]:
    """Designs 0..n in consecutive batches of ``size``."""
    if size < 1:
        raise ValueError(f"batch = {size}: a batch needs at least one design")
    return [list(range(i, min(i + size, n))) for i in range(0, n, size)]


def run_study(
    study: Union[str, "os.PathLike[str]"],
    client,
    results: Optional[Union[str, "os.PathLike[str]"]] = None,
    batch: int = 16,
) -> str:
    """Runs every design of ``study`` on the cluster behind ``client`` (a
    ``distributed.Client``), ``batch`` designs a task, and writes the results table
    (CSV, Parquet beside it; default: the study's name with .csv). Returns its path.

    A design that fails is a row with its reason, as on one machine; a task that fails
    (a worker lost) is retried by Dask."""
    path = os.path.abspath(os.fspath(study))
    s = Study(path)  # checked here first: a bad study fails before any task is sent
    out = os.fspath(results) if results is not None else s.default_results()
    work = batches(len(s), batch)
    futures = client.map(_run_batch, [path] * len(work), work, pure=False)
    rows: List[Row] = [row for part in client.gather(futures) for row in part]
    s.write_results(rows, out)
    return out


def _evaluate_batch(study_path: str, designs: List[List[float]], check: bool) -> List[Outcome]:
    """A task: one batch of a search's designs, evaluated by the worker's Rust."""
    return Study(study_path).evaluate(designs, check)


def optimize_study(
    study: Union[str, "os.PathLike[str]"],
    client,
    results: Optional[Union[str, "os.PathLike[str]"]] = None,
    batch: int = 4,
) -> List[Dict[str, Any]]:
    """Runs the search of ``study`` (a study file with ``[optimizer]``) with each
    generation's designs evaluated on the cluster behind ``client``, ``batch`` designs a
    task; the optimiser runs here, and the results table, its journal (a rerun resumes)
    and the convergence and check tables are written here — byte for byte what ``jounce
    study optimize`` writes on one machine. Returns one dict per generation
    (:meth:`jounce.Study.optimize`). A task that fails (a worker lost) is retried by
    Dask; one that cannot be run stops the search with the generations before it saved."""
    path = os.path.abspath(os.fspath(study))
    s = Study(path)  # checked here first: a bad study fails before any task is sent
    out = os.fspath(results) if results is not None else s.default_results()
    batches(1, batch)  # a batch below one design is refused before the search starts

    def evaluator(designs: List[List[float]], check: bool) -> List[Outcome]:
        work = [[designs[i] for i in b] for b in batches(len(designs), batch)]
        futures = client.map(_evaluate_batch, [path] * len(work), work, [check] * len(work), pure=False)
        return [o for part in client.gather(futures) for o in part]

    return s.optimize(out, evaluator=evaluator)
