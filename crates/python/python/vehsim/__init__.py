"""vehsim: multibody vehicle dynamics from Python.

The four formulations of "Comparative study of dynamic analysis techniques
in vehicle simulation" (Cartesian, superelement, velocity transformation,
recursive) on the paper's vehicle or your own model files; runs as numpy
columns; parameter sweeps on every core (``sweep``) or on a Dask cluster
(``vehsim.dask.sweep``). The work is done in Rust with the GIL released;
every error is a :class:`VehsimError` carrying vehsim's one-line message.

>>> import vehsim
>>> model = vehsim.Model.paper_vehicle()
>>> model.get("springs.front_spring.stiffness")
276400.0
>>> run = model.simulate(method="recursive", t_end=1.0)
>>> run["y_B"].shape
(1001,)
"""

from __future__ import annotations

import os
from typing import Any, Iterator, Mapping

import numpy as np

from . import _vehsim
from ._vehsim import VehsimError

__all__ = [
    "METHODS",
    "Model",
    "Sweep",
    "Table",
    "Trajectory",
    "VehsimError",
    "sweep",
]

__version__: str = _vehsim.__version__

#: The formulations, in the order of the paper's Table 1.
METHODS: tuple[str, ...] = ("cartesian", "velocity-transform", "superelement", "recursive")


def _pandas() -> Any:
    try:
        import pandas
    except ImportError as e:  # pragma: no cover - exercised without pandas
        raise ImportError("to_pandas() needs pandas: pip install pandas") from e
    return pandas


class Trajectory(Mapping[str, np.ndarray]):
    """A run: its columns by name (``t``, the positions, ``*_dot``,
    ``*_ddot`` and any diagnostics), each a 1-D float64 array."""

    def __init__(self, method: str, model: str, names: list[str], data: np.ndarray) -> None:
        self.method = method
        self.model = model
        self.names = list(names)
        #: The rows, one per time step (shape ``(rows, len(names))``).
        self.data = data
        self._index = {n: k for k, n in enumerate(self.names)}

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.data[:, self._index[name]]
        except KeyError:
            raise KeyError(f"no column '{name}' (columns: {', '.join(self.names)})") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self.names)

    def __len__(self) -> int:
        return len(self.names)

    def to_pandas(self) -> Any:
        """The run as a pandas DataFrame (one column per name)."""
        return _pandas().DataFrame(self.data, columns=self.names)

    def __repr__(self) -> str:
        return f"Trajectory({self.method}, {self.model}, {self.data.shape[0]} rows x {len(self.names)} columns)"


class Model:
    """A validated vehicle model. Parameters are read and set by their path
    in the model file: ``springs.front_spring.stiffness``, ``run.speed``,
    ``road.height``, ``joints.front_strut.point.1``."""

    def __init__(self, inner: _vehsim.Model) -> None:
        self._inner = inner

    @classmethod
    def from_file(cls, path: str | os.PathLike[str]) -> Model:
        """The model in a model file (TOML)."""
        return cls(_vehsim.Model.from_file(os.fspath(path)))

    @classmethod
    def from_toml(cls, text: str, dir: str | os.PathLike[str] | None = None) -> Model:
        """The model in a model file's text; road tables relative to ``dir``."""
        return cls(_vehsim.Model.from_toml(text, None if dir is None else os.fspath(dir)))

    @classmethod
    def paper_vehicle(cls) -> Model:
        """The paper's planar vehicle over its bump (the default model)."""
        return cls(_vehsim.Model.paper_vehicle())

    @property
    def name(self) -> str:
        return self._inner.name

    @property
    def coordinates(self) -> list[str]:
        """The generalized coordinates' names."""
        return self._inner.coordinates

    @property
    def dof(self) -> int:
        return self._inner.dof

    def get(self, path: str) -> float:
        """The number at ``path`` in the model file."""
        return self._inner.get(path)

    def set(self, path: str, value: float) -> None:
        """Sets the number at ``path``; the model is checked again and left
        unchanged (a :class:`VehsimError`) when the value is not valid."""
        self._inner.set(path, float(value))

    def to_toml(self) -> str:
        """The model file's text, with the values set."""
        return self._inner.to_toml()

    def equilibrium(self) -> dict[str, Any]:
        """The static equilibrium (a run starts from it unless the model file
        gives an ``[initial]`` state): ``q`` (array, one per coordinate),
        ``coordinates``, ``tire_forces``, ``residual``, ``iterations``,
        ``unknowns`` (each coordinate solved for and the generalized force
        left on it: with closed loops the independent coordinates, the
        forces on the constraint manifold)."""
        return self._inner.equilibrium()

    def simulate(
        self,
        method: str = "recursive",
        dt: float | None = None,
        t_end: float | None = None,
        force: bool = False,
    ) -> Trajectory:
        """Runs the model with one formulation from its static equilibrium,
        or from the model file's ``[initial]`` state (step ``dt`` and end
        time ``t_end``, default the model's)."""
        names, data = self._inner.simulate(method, dt, t_end, force)
        return Trajectory(method, self.name, names, data)

    def compare(self, repeat: int = 3, dt: float | None = None, t_end: float | None = None) -> dict[str, Any]:
        """The paper's comparison on this model: each method's median time
        of ``repeat`` runs, its ratio to the recursive formula and its
        largest deviation from it (and ``reference_deviation`` from the model
        file's published reference, when it gives one); ``agree`` when all
        are within tolerance."""
        return self._inner.compare(repeat, dt, t_end)

    @property
    def corners(self) -> list[str]:
        """The corners of the model, one per tire (``fl`` for ``tire_fl``)."""
        return self._inner.corners

    def kinematics(self, corner: str, travel: list[float]) -> dict[str, Any]:
        """Kinematics and compliance of ``corner`` with the chassis held,
        at each wheel travel of ``travel`` (m, + in bump): arrays
        ``travel``, ``camber``, ``toe``, ``caster``,
        ``kingpin_inclination``, ``track_change``, ``wheelbase_change``,
        ``roll_centre_height`` (rad and m; NaN where a corner without arms
        has no kingpin or roll centre) and ``motion_ratios`` (travels ×
        ``elements``), with ``corner``, ``side`` and ``elements``."""
        return self._inner.kinematics(corner, [float(t) for t in travel])

    def __repr__(self) -> str:
        return repr(self._inner)


class Table(Mapping[str, Any]):
    """A sweep's table: one row per case and method. Columns ``case``
    (int64), ``method``, the parameters and metrics (float64, NaN where a
    value is missing), ``status`` (``ok`` / ``failed``), ``error``."""

    def __init__(self, columns: dict[str, Any], names: list[str]) -> None:
        self._columns = columns
        self.names = list(names)

    @classmethod
    def concat(cls, parts: list[Table]) -> Table:
        """The rows of ``parts`` in one table, sorted by case (each case's
        methods kept in order)."""
        if not parts:
            raise ValueError("no tables to join")
        names = parts[0].names
        case = np.concatenate([p["case"] for p in parts])
        order = np.argsort(case, kind="stable")
        columns: dict[str, Any] = {}
        for n in names:
            values = [p[n] for p in parts]
            if isinstance(values[0], np.ndarray):
                columns[n] = np.concatenate(values)[order]
            else:
                joined = [v for part in values for v in part]
                columns[n] = [joined[k] for k in order]
        return cls(columns, names)

    def __getitem__(self, name: str) -> Any:
        try:
            return self._columns[name]
        except KeyError:
            raise KeyError(f"no column '{name}' (columns: {', '.join(self.names)})") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self.names)

    def __len__(self) -> int:
        return len(self.names)

    @property
    def rows(self) -> int:
        return len(self._columns["case"])

    def equals(self, other: Table) -> bool:
        """Whether two tables hold the same rows, numbers to the bit (NaN
        equal to NaN)."""
        if self.names != other.names or self.rows != other.rows:
            return False
        for n in self.names:
            a, b = self[n], other[n]
            if isinstance(a, np.ndarray):
                if a.dtype.kind == "f":
                    if not np.array_equal(a, b, equal_nan=True):
                        return False
                elif not np.array_equal(a, b):
                    return False
            elif list(a) != list(b):
                return False
        return True

    def to_pandas(self) -> Any:
        """The table as a pandas DataFrame."""
        return _pandas().DataFrame({n: self[n] for n in self.names})

    def __repr__(self) -> str:
        return f"Table({self.rows} rows x {len(self.names)} columns)"


class Sweep:
    """A checked sweep: a sweep file's text and the folder its model path is
    relative to. Picklable (it travels as its text), so it can be sent to
    the workers of a cluster."""

    def __init__(self, text: str, dir: str | os.PathLike[str] | None = None, *, check: bool = True) -> None:
        self.text = text
        self.dir = os.fspath(dir) if dir is not None else "."
        self._inner = _vehsim.Sweep(text, self.dir, check)

    @classmethod
    def from_file(cls, path: str | os.PathLike[str]) -> Sweep:
        """The sweep in a sweep file (TOML)."""
        path = os.fspath(path)
        try:
            with open(path, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            raise VehsimError(f"cannot read {path}: {e.strerror}") from None
        return cls(text, os.path.dirname(path) or ".")

    def __getstate__(self) -> dict[str, str]:
        return {"text": self.text, "dir": self.dir}

    def __setstate__(self, state: dict[str, str]) -> None:
        self.text, self.dir = state["text"], state["dir"]
        # Checked where it was made: a worker only runs its part.
        self._inner = _vehsim.Sweep(self.text, self.dir, False)

    @property
    def name(self) -> str:
        return self._inner.name

    @property
    def cases(self) -> int:
        return self._inner.cases

    @property
    def methods(self) -> list[str]:
        return self._inner.methods

    @property
    def columns(self) -> list[str]:
        return self._inner.columns

    @property
    def fingerprint(self) -> str:
        """What the sweep is made of, as text: the sweep file, the base
        model's text and the checksum of every file the model reads (its
        road tables), as read when this sweep was made."""
        return self._inner.fingerprint

    def run(
        self,
        jobs: int | None = None,
        out: str | os.PathLike[str] | None = None,
        resume: bool = False,
    ) -> Table:
        """Runs every case on ``jobs`` threads (every core by default); with
        ``out``, also writes ``results.csv`` and ``results.parquet`` there
        (``resume`` finishes an interrupted sweep in that folder)."""
        columns = self._inner.run(jobs, None if out is None else os.fspath(out), resume)
        return Table(columns, self.columns)

    def run_cases(self, cases: list[int]) -> Table:
        """Runs only the cases numbered ``cases`` (a part of the sweep)."""
        return Table(self._inner.run_cases([int(c) for c in cases]), self.columns)

    def __repr__(self) -> str:
        return repr(self._inner)


def sweep(
    spec: Sweep | str | os.PathLike[str],
    jobs: int | None = None,
    out: str | os.PathLike[str] | None = None,
    resume: bool = False,
) -> Table:
    """Runs a sweep (a :class:`Sweep` or a sweep file's path) on this
    machine's cores and returns its table (see :meth:`Sweep.run`)."""
    s = spec if isinstance(spec, Sweep) else Sweep.from_file(spec)
    return s.run(jobs=jobs, out=out, resume=resume)
