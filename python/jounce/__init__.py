"""jounce: vehicle ride (vertical) dynamics you can trust, from Python.

Cars are the TOML configs of the command line (a file, a string, a nested dict, or a
preset), checked by the same parser with the same messages: a bad key raises
:class:`ConfigError` naming it. Runs come back as numpy arrays (read-only views of one
array that numpy owns), and as a pandas DataFrame where pandas is installed.

Units are SI everywhere (m, rad, s, N, kg). Sign conventions (docs/conventions.md):
z up, pitch nose-up, roll left side up; every channel but ``t`` is a deviation from
static equilibrium (the car at its design position); an element's force is positive
when it pushes its anchors apart, its rate positive when extending; a tire's ``.load``
is its total normal force (>= 0).

The GIL is released while Rust computes, and Ctrl-C stops a long run (a study saves
the batch it is on) and raises ``KeyboardInterrupt``.
"""

from __future__ import annotations

import os
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _jounce
from ._jounce import Car, ConfigError, JounceError, SolverError, StudyError

__all__ = [
    "Car",
    "ConfigError",
    "JounceError",
    "Run",
    "SolverError",
    "Study",
    "StudyError",
    "car",
    "frf",
    "iso8608",
    "iso8608_psd",
    "psd",
    "read_road",
    "read_crg",
    "modes",
    "outputs",
    "read_results",
    "ride",
    "simulate",
    "validate",
]

__version__ = "0.1.0"

CarLike = Union[Car, str, "os.PathLike[str]", Mapping[str, Any]]


def car(source: CarLike) -> Car:
    """A car from a TOML file path, TOML text, a nested dict (as the TOML would hold
    it), a preset name (:meth:`Car.presets`: ``"reference"``, ``"stiff"``), or a
    :class:`Car` (returned as is). A string is a file if one of that name exists or it
    ends in ``.toml``, a preset if it names one, and TOML text otherwise; the explicit
    constructors (:meth:`Car.from_file`, :meth:`Car.from_toml`, :meth:`Car.preset`,
    :meth:`Car.from_dict`) say which. Raises :class:`ConfigError` with ``key``,
    ``value`` and ``reason``."""
    if isinstance(source, Car):
        return source
    if isinstance(source, Mapping):
        return Car.from_dict(dict(source))
    if isinstance(source, os.PathLike):
        return Car.from_file(os.fspath(source))
    if isinstance(source, str):
        if "\n" not in source and (os.path.isfile(source) or source.endswith(".toml")):
            return Car.from_file(source)
        if source in Car.presets():
            return Car.preset(source)
        return Car.from_toml(source)
    raise TypeError(f"a car is a path, TOML text, a dict or a preset name, not {type(source).__name__}")


_as_car = car


class Run:
    """The rows of a run: one read-only array ``data`` (rows x channels, ``t`` first)
    and a read-only column view per channel (``run["body.z"]``).

    Attributes: ``names`` (channel names), ``units`` (name -> SI unit), ``stats``
    (the solver's statistics: steps, rhs_evals, ..., wall_time_s, compiled)."""

    def __init__(self, names: Sequence[str], units: Sequence[str], data: np.ndarray, stats: Dict[str, Any]):
        data.flags.writeable = False
        self.names: Tuple[str, ...] = tuple(names)
        self.units: Dict[str, str] = dict(zip(names, units))
        self.data: np.ndarray = data
        self.stats: Dict[str, Any] = stats
        self._index = {n: i for i, n in enumerate(self.names)}

    def __getitem__(self, name: str) -> np.ndarray:
        """The column of channel ``name``: a read-only view of :attr:`data`."""
        try:
            return self.data[:, self._index[name]]
        except KeyError:
            raise KeyError(f"no channel {name!r} (the run has {len(self.names)}: see .names)") from None

    def __contains__(self, name: object) -> bool:
        return name in self._index

    def __len__(self) -> int:
        return self.data.shape[0]

    def keys(self) -> Tuple[str, ...]:
        return self.names

    @property
    def t(self) -> np.ndarray:
        """Output times [s]."""
        return self["t"]

    def to_dict(self) -> Dict[str, np.ndarray]:
        """Channel name -> read-only column view."""
        return {n: self[n] for n in self.names}

    def to_pandas(self):
        """A pandas DataFrame (a copy), indexed by ``t``; needs pandas."""
        import pandas as pd

        frame = pd.DataFrame(np.array(self.data), columns=list(self.names))
        return frame.set_index("t")

    def __repr__(self) -> str:
        return f"Run({len(self)} rows x {len(self.names)} channels, {self.stats.get('steps')} steps)"


def _case(given: Dict[str, Any], *leave: str) -> Dict[str, Any]:
    """A call's keywords as a case (``jounce_case::CaseSpec``, what a study file's
    ``[case]`` holds): those not given (None) are left to the case's defaults, and a
    tuple of channel names becomes a list."""
    return {
        k: (list(v) if isinstance(v, tuple) else v)
        for k, v in given.items()
        if v is not None and k not in leave and k != "car"
    }


def simulate(
    car: CarLike,
    model: str = "bicycle",
    solver: str = "rk4",
    t_end: float = 5.0,
    dt: float = 1e-3,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    corner: Optional[str] = None,
    allow_large: bool = False,
    allow_unstable: bool = False,
    record: Optional[Union[str, Sequence[str]]] = None,
    load_case: Optional[str] = None,
) -> Run:
    """Runs a car from static equilibrium at t = 0 to ``t_end`` [s].

    ``model``: ``"quarter"`` (with ``corner="front"|"rear"``), ``"bicycle"`` (the
    paper's half car: each axle lumps its two corners) or ``"full"``. ``solver``:
    ``"rk4"`` or ``"trapezoid"`` at step ``dt`` [s], or an adaptive one (``"tsit45"``,
    ``"bdf"``, ``"esdirk34"``, ``"trbdf2"``) at ``rtol``/``atol`` (default 1e-6 and
    1e-8), output every ``dt``. ``record``: the channels kept (``"all"``, the default;
    ``"none"``; or names, ``["body.z", "body.pitch"]``), ``t`` first. ``load_case``: a
    ``[[load_case]]`` of the car carried. The rows are those ``jounce simulate`` writes,
    bit for bit: channels SI, deviations from static (see the module's doc and
    ``Car.channels()``). The run is guarded as ``jounce simulate``'s is: beyond the
    cost limits (``allow_large``), on a road too short for ``t_end``, or with RK4 beyond
    its stability bound at static equilibrium (``allow_unstable``), it raises
    :class:`SolverError` naming the estimate or the stable step before it starts. The
    keywords are the fields of a study file's ``[case]``, checked by the same code."""
    case = _case(locals(), "allow_large", "allow_unstable")
    names, units, data, stats = _jounce.simulate(_as_car(car), case, allow_large, allow_unstable)
    return Run(names, units, data, stats)


def modes(car: CarLike, model: str = "bicycle", corner: Optional[str] = None) -> List[Dict[str, Any]]:
    """The modes of the car linearised about static equilibrium (``jounce modes``): per
    mode ``f_n_hz`` (undamped natural frequency [Hz]), ``f_d_hz`` (damped), ``zeta``
    (damping ratio) and ``shape`` (coordinate -> (magnitude, phase [deg]), largest 1)."""
    out = []
    for f_n, f_d, zeta, shape in _jounce.modes(_as_car(car), model, corner):
        out.append({"f_n_hz": f_n, "f_d_hz": f_d, "zeta": zeta, "shape": {n: (m, p) for n, m, p in shape}})
    return out


def frf(
    car: CarLike,
    model: str = "bicycle",
    f_min: float = 0.5,
    f_max: float = 30.0,
    n: int = 200,
    corner: Optional[str] = None,
    input: str = "in-phase",
    outputs: Sequence[str] = (),
    seats: Iterable[Tuple[str, float, float]] = (),
    allow_undamped: bool = False,
) -> Dict[str, Any]:
    """Frequency responses per metre of road (``jounce frf``), the car linearised about
    static equilibrium, at ``n`` log-spaced frequencies from ``f_min`` to ``f_max`` [Hz]:
    ``{"f_hz": ..., "units": {name: unit}, name: complex response, ...}`` for ``outputs``
    (channel names; none: the body's coordinates, each wheel, each strut's travel and tire's
    load) and each seat ``(name, x, y)``'s vertical acceleration (``"seat NAME
    acceleration"``), driven by ``input``: ``"left"``, ``"right"``, ``"in-phase"`` (both
    tracks; the one track of the bicycle and quarter car) or ``"anti-phase"`` (left up,
    right down: roll). ``abs()`` is the magnitude, ``np.angle(h, deg=True)`` the phase. A
    car whose dampers have no damping at rest (quadratic) is refused with
    :class:`SolverError` unless ``allow_undamped``."""
    names, units, freqs, mags, phases = _jounce.frf(
        _as_car(car), model, f_min, f_max, n, corner, input, list(outputs), list(seats), allow_undamped
    )
    out: Dict[str, Any] = {"f_hz": freqs, "units": dict(zip(names, units))}
    out.update({name: mags[:, i] * np.exp(1j * np.deg2rad(phases[:, i])) for i, name in enumerate(names)})
    return out


def validate(car: CarLike, model: str = "bicycle", corner: Optional[str] = None) -> List[Dict[str, Any]]:
    """The validation checks (``jounce validate``: force balance, damping law, energy,
    equivalences, convergence, statics) as a list of dicts: ``id``, ``claim``,
    ``measured``, ``reference``, ``tolerance``, ``tolerance_reason``, ``unit``,
    ``comparison``, ``passed``, ``status``, ``note`` (the JSON report's fields, built
    in Rust)."""
    return _jounce.validate(_as_car(car), model, corner)


def ride(
    car: CarLike,
    seats: Optional[Iterable[Tuple[str, float, float]]] = None,
    model: str = "bicycle",
    solver: str = "rk4",
    t_end: float = 20.0,
    dt: float = 1e-3,
    skip: float = 1.0,
    allow_large: bool = False,
    allow_unstable: bool = False,
    load_case: Optional[str] = None,
    corner: Optional[str] = None,
) -> Dict[str, Any]:
    """Ride metrics of a run (``jounce ride --json``, keyed the same way), the first
    ``skip`` seconds left out: ``from``, ``duration``, ``dt`` [s], and per kind —
    ``seats``, ``rotations`` (``pitch``, ``roll``), ``tires`` and ``struts`` (by corner:
    ``front``, ``rear_left``, ...) — a dict of item name -> its metrics by their names in
    :func:`outputs` (``wk_rms``, ``vdv``, ``tire_dynamic``, ``strut_compression``, ...;
    ``None`` where one does not apply, as a point of the body's ``seat_value``), the
    names a study's outputs use (``wk_rms.driver``). Seats are the car's own ``[[seat]]``
    on their cushions, then ``(name, x forward of the empty body's CG [m], y left [m])``
    of ``seats`` (none at all: the CG, as ``jounce ride``); a seat also has ``x``, ``y``
    and ``on_cushion``. The run is guarded as :func:`simulate`'s is."""
    case = _case(locals(), "seats", "allow_large", "allow_unstable")
    return _jounce.ride(_as_car(car), list(seats or ()), case, allow_large, allow_unstable)


def outputs() -> List[Dict[str, str]]:
    """The metric table: every ride metric's ``name``, what it is ``of`` (``seats``,
    ``rotations``, ``tires``, ``struts``), its ``unit`` and ``description`` — the keys of
    :func:`ride`'s dicts and the ``NAME`` of a study's ``NAME.WHAT`` outputs."""
    return _jounce.outputs()


def iso8608(road_class: str, length: float, seed: int = 1) -> Tuple[np.ndarray, np.ndarray]:
    """An ISO 8608 random road of class ``"A"``..``"H"``, ``length`` [m], seeded:
    ``(stations [m], heights [m])``, the profile ``type = "iso8608"`` gives a car."""
    return _jounce.iso8608(road_class, length, seed)


def iso8608_psd(road_class: str, n) -> np.ndarray:
    """ISO 8608's displacement PSD Gd(n) [m^3] of road class ``"A"``..``"H"`` (waviness
    2) at spatial frequencies ``n`` [cycles/m]; 0 outside the generated band
    0.011-2.83 cycles/m."""
    return _jounce.iso8608_psd(road_class, [float(v) for v in np.atleast_1d(n)])


def psd(x, dx: float, segment: int = 1024) -> Tuple[np.ndarray, np.ndarray]:
    """Welch's one-sided PSD of ``x`` sampled every ``dx`` (Hann windows of ``segment``
    samples, half overlapping): ``(frequencies [1/unit of dx], PSD [x^2 * unit of dx])``.
    For road heights [m] on stations [m]: m^3 against cycles/m, comparable with
    :func:`iso8608_psd`."""
    return _jounce.psd([float(v) for v in np.asarray(x, dtype=float)], dx, segment)


def read_road(path: Union[str, "os.PathLike[str]"], column: Optional[str] = None) -> Tuple[np.ndarray, np.ndarray]:
    """A road file (CSV with a header of ``name [unit]`` fields, the unit ``m`` or ``mm``:
    the station first, strictly increasing, then one height column per track, e.g.
    ``station [m],left [m],right [m]``; ``#`` comments; what ``jounce road`` writes and
    ``type = "file"`` reads): ``(stations [m], heights [m])`` of ``column`` (by its name;
    it may be left out where the file has one height column)."""
    return _jounce.read_road(os.fspath(path), column)


def read_crg(path: Union[str, "os.PathLike[str]"], v: Optional[float] = None):
    """An ASAM OpenCRG road surface (text LRFI/LDFI or binary KRBI/KDBI; what ``type =
    "crg"`` reads, docs/interop.md): ``(u [m], v [m], z [m])`` with ``z[i, j]`` the
    elevation at ``(u[i], v[j])`` as the OpenCRG manual defines it; or, given ``v``
    [m, left of the reference line positive], the wheel track there as a run reads it:
    ``(stations [m] from the first cross section, heights [m])``. A bad file raises
    :class:`ConfigError` naming the file, the line and the reason."""
    u, vs, z = _jounce.read_crg(os.fspath(path), None if v is None else float(v))
    return (u, vs) if z is None else (u, vs, z)


def read_results(path: Union[str, "os.PathLike[str]"], as_frame: bool = False):
    """A study's results table (``jounce study run`` writes it, with its identity file
    beside it), read by the Rust reader with the checks a resume makes (its columns the
    identity's, designs increasing, every number a number): column -> numpy array
    (``design`` as integers, factors and outputs as floats, NaN where a design failed;
    ``error`` as strings, None where it ran), or a pandas DataFrame with ``as_frame``.
    Raises :class:`StudyError` naming the file, the line and the reason."""
    factors, outputs, designs, fvals, ovals, errors = _jounce.read_results(os.fspath(path))
    out: Dict[str, Any] = {"design": designs}
    for j, name in enumerate(factors):
        out[name] = fvals[:, j]
    for j, name in enumerate(outputs):
        out[name] = ovals[:, j]
    out["error"] = np.array(errors, dtype=object)
    if as_frame:
        import pandas as pd

        return pd.DataFrame(out)
    return out


#: A search design's outcome: ``(outputs, None, None)`` or ``(None, kind, message)``.
Outcome = Tuple[Optional[List[float]], Optional[str], Optional[str]]


class Study:
    """A study file (``jounce study``), checked: its factors, designs and outputs.

    ``run`` runs it here (on every core, resuming from its results file, one shard of it
    with ``shard=(k, n)``); ``run_designs`` and ``write_results`` are the pieces a
    cluster runs it with (:mod:`jounce.dask`)."""

    def __init__(self, path: Union[str, "os.PathLike[str]"]):
        self.path = os.fspath(path)
        self._s = _jounce.Study(self.path)

    def __len__(self) -> int:
        return len(self._s)

    @property
    def factors(self) -> List[str]:
        """The factors' config keys, in column order."""
        return self._s.factors()

    @property
    def outputs(self) -> List[str]:
        """The outputs, in column order."""
        return self._s.outputs()

    @property
    def points(self) -> np.ndarray:
        """The design points, designs x factors."""
        return self._s.points()

    def default_results(self) -> str:
        """Where ``jounce study run`` writes the results: the study's name with .csv."""
        return os.path.splitext(self.path)[0] + ".csv"

    def run(
        self,
        results: Optional[Union[str, "os.PathLike[str]"]] = None,
        threads: int = 0,
        shard: Optional[Tuple[int, int]] = None,
        batch: int = 16,
        allow_large: bool = False,
    ) -> Dict[str, int]:
        """Runs the designs ``results`` (CSV; Parquet beside it) does not hold yet, in
        batches saved as they finish, on ``threads`` threads (0: every core); ``shard=(k, n)``
        runs every n-th design from the k-th. The table is the bytes ``jounce study run``
        writes. The cost guards (total steps, trace memory) refuse a study beyond them
        unless ``allow_large``. Returns ``total``, ``skipped``, ``ran``, ``failed``."""
        path = os.fspath(results) if results is not None else self.default_results()
        total, skipped, ran, failed = self._s.run(path, threads, shard, batch, allow_large)
        return {"total": total, "skipped": skipped, "ran": ran, "failed": failed}

    def optimize(
        self,
        results: Optional[Union[str, "os.PathLike[str]"]] = None,
        threads: int = 0,
        allow_large: bool = False,
        evaluator: Optional[Callable[[List[List[float]], bool], List[Outcome]]] = None,
    ) -> List[Dict[str, Any]]:
        """Runs the search of a study file with ``[optimizer]`` (NSGA-II or CMA-ES over its
        factors' ranges) into ``results`` (CSV; Parquet beside it), generation by
        generation, each saved as it ends; a rerun resumes. Every evaluation is a row of
        the table, the bytes ``jounce study optimize`` writes, for any thread count.

        ``evaluator(designs, check)``, if given, evaluates each generation's designs (lists
        of factor values; ``check``: in the final check's scenarios) instead of this
        process's threads, returning per design what :meth:`evaluate` returns — a cluster's
        map (:func:`jounce.dask.optimize_study`); the bytes are the same. An exception it
        raises stops the search, the generations before it saved, and is raised here.

        Returns one dict per generation: ``generation``, ``evaluations``, ``resumed``,
        ``failed``, ``infeasible``, ``front`` (designs on the feasible front),
        ``hypervolume`` (NSGA-II), ``best`` (the best feasible objective so far: CMA-ES)."""
        path = os.fspath(results) if results is not None else self.default_results()
        return self._s.optimize(path, threads, allow_large, evaluator)

    def evaluate(self, designs: Sequence[Sequence[float]], check: bool = False, allow_large: bool = False) -> List[Outcome]:
        """Evaluates designs of a search (factor values, in :attr:`factors`' order) in this
        process (GIL released), in the study's scenarios or, with ``check``, its final
        check's: per design ``(outputs, None, None)``, or ``(None, kind, message)`` with
        ``kind`` one of ``infeasible`` (the values are not a car this case runs),
        ``numerical`` (the run failed) and ``defect`` (please report; a search stops)."""
        return self._s.evaluate([[float(v) for v in d] for d in designs], check, allow_large)

    def run_designs(
        self, designs: Sequence[int], allow_large: bool = False
    ) -> List[Tuple[int, Optional[List[float]], Optional[str]]]:
        """Runs the given designs in this process (GIL released): per design
        ``(index, outputs or None, error or None)``. A design beyond the cost guard
        (docs/errors.md) is a failed row with the estimate unless ``allow_large``."""
        return self._s.run_designs([int(d) for d in designs], allow_large)

    def write_results(self, rows: Sequence[Tuple[int, Optional[List[float]], Optional[str]]], results) -> None:
        """Writes rows (every design once, any order) as the study's results table, CSV
        and Parquet, the bytes ``jounce study run`` writes."""
        self._s.write_results(list(rows), os.fspath(results))

    def results(self, results=None, as_frame: bool = False):
        """The results table (see :func:`read_results`)."""
        return read_results(results if results is not None else self.default_results(), as_frame)

    def __repr__(self) -> str:
        return f"Study({self.path!r}: {len(self)} designs, factors {self.factors}, outputs {self.outputs})"
