"""The same sweep on a Dask cluster: ``vehsim.dask.sweep(spec, client)``.

The cases are split into parts (a few cases each: a Dask task costs about
3 ms, a run a few), each part runs on a worker as one task, and the parts'
rows are joined into the table :func:`vehsim.sweep` gives on one machine,
equal case by case. A task is pure (its rows depend only on the sweep and
its cases), so when a worker dies Dask runs its tasks again elsewhere and
no case is lost or repeated. Only the client changes between a laptop
(``LocalCluster``) and a real cluster (``Client("scheduler:8786")``)::

    from dask.distributed import Client, LocalCluster
    import vehsim, vehsim.dask

    if __name__ == "__main__":
        with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
            table = vehsim.dask.sweep("examples/sweeps/spring-speed.toml", client)

The workers need the ``vehsim`` package installed (and the model files the
sweep names, at the same paths, with the same contents: a worker that reads
other files than the client checked refuses the part rather than run
another model). Install Dask with the package's extra:
``pip install "./crates/python[dask]"`` (or ``pip install "dask[distributed]"``).
"""

from __future__ import annotations

import math
import os
import uuid
from functools import lru_cache
from typing import Any

from . import Sweep, Table, _vehsim

__all__ = ["gather", "parts", "submit", "sweep"]


@lru_cache(maxsize=8)
def _worker_sweep(text: str, dir: str, fingerprint: str) -> _vehsim.Sweep:
    # Parsed once per worker process and per content of everything the
    # sweep reads (the client's fingerprint is part of the key: an edited
    # model or road table is a new sweep); every case was checked on the
    # client.
    sweep = _vehsim.Sweep(text, dir, False)
    if sweep.fingerprint != fingerprint:
        raise _vehsim.VehsimError(
            f"sweep '{sweep.name}': this worker reads other files than the client checked "
            f"(the model or a road table under {dir!r} differs, or changed during the sweep): "
            "give the workers the client's files and run the sweep again"
        )
    return sweep


def _run_part(text: str, dir: str, fingerprint: str, cases: list[int], columns: list[str]) -> Table:
    return Table(_worker_sweep(text, dir, fingerprint).run_cases(cases), columns)


def parts(cases: int, chunk: int) -> list[list[int]]:
    """The case numbers ``0..cases`` in parts of ``chunk``."""
    if chunk < 1:
        raise ValueError(f"chunk must be at least 1, got {chunk}")
    return [list(range(a, min(a + chunk, cases))) for a in range(0, cases, chunk)]


def _default_chunk(cases: int, client: Any) -> int:
    try:
        workers = max(1, len(client.scheduler_info().get("workers", {})))
    except Exception:  # pragma: no cover - a client without scheduler info
        workers = 1
    # About eight parts per worker: even load, little overhead.
    return max(1, math.ceil(cases / (8 * workers)))


def _sweep(spec: Sweep | str | os.PathLike[str]) -> Sweep:
    return spec if isinstance(spec, Sweep) else Sweep.from_file(spec)


def submit(spec: Sweep | str | os.PathLike[str], client: Any, chunk: int | None = None) -> list[Any]:
    """Submits the sweep's parts to ``client``: one future per part, in case
    order (for progress bars; :func:`gather` joins them)."""
    s = _sweep(spec)
    chunk = chunk or _default_chunk(s.cases, client)
    pieces = parts(s.cases, chunk)
    columns = s.columns
    run = uuid.uuid4().hex
    keys = [f"vehsim-sweep-{run}-{k}" for k in range(len(pieces))]
    return [
        client.submit(
            _run_part, s.text, s.dir, s.fingerprint, piece, columns, key=key, pure=False, retries=2
        )
        for piece, key in zip(pieces, keys)
    ]


def gather(futures: list[Any]) -> Table:
    """The table of submitted parts, by case."""
    if not futures:
        raise ValueError("no parts to gather")
    client = futures[0].client
    return Table.concat(client.gather(futures))


def sweep(spec: Sweep | str | os.PathLike[str], client: Any, chunk: int | None = None) -> Table:
    """Runs the sweep on the workers of a ``dask.distributed`` client and
    returns its table: the one :func:`vehsim.sweep` gives, case by case.
    ``chunk`` cases per task (default: about eight tasks per worker)."""
    return gather(submit(spec, client, chunk))
