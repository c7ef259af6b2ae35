"""roeopt from Python: fuel-optimal low-thrust ROE manoeuvres and their sweeps.

A thin layer over the same C++ library as the ``roeopt`` executable: the same config
validation, the same JSON keys, the same sweep runner.

    >>> import roeopt
    >>> r = roeopt.solve("configs/case-b-planar-25.4.yaml")
    >>> r.status, r.delta_v_mps            # every field of `roeopt solve --json`
    >>> r.t_s, r.switching_function        # the sampled trajectory, numpy arrays
    >>> ds = roeopt.open_table("results/smoke.h5")   # a sweep table's /grid, xarray

Functions: solve, impulsive, sweep, open_table. Errors in a config or sweep file raise
ConfigError (a ValueError) carrying ``file``, ``line``, ``key`` and ``rule``.
"""
import json as _json
import os as _os
import re as _re
import tempfile as _tempfile
import warnings as _warnings

from . import _core
from ._core import ConfigError

__version__ = _core.__version__
git_commit = _core.git_commit

__all__ = ["solve", "impulsive", "isp_trade", "sweep", "open_table", "export", "free_drift", "Result", "ConfigError",
           "__version__"]

TRAJECTORY_FIELDS = ("t_s", "arg_latitude_rad", "roe_m", "mass_kg", "thrust_on", "alpha_rad", "beta_rad",
                     "switching_function", "hill_m")

ConfigError.__doc__ = """A config or sweep file rejected by roeopt's validation (the CLI's exit 65).

Attributes: file (or the name given to a dict config), line (0 when unknown), key (the
key path, e.g. 'deputy.thrust_N'), rule (what is wrong, e.g. 'must be positive (got -1)')."""


def _config_error(message, file="", line=0, key="", rule=""):
    error = ConfigError(message)
    error.file, error.line, error.key, error.rule = file, line, key, rule or message
    return error


class Result:
    """The result of one solve (or impulsive solve).

    Every key of the CLI's ``--json`` object is an attribute (``status``, ``delta_v_mps``,
    ``lambda0``, ``checks``, ...; JSON null is None). For ``solve``, the trajectory
    sampled as by ``roeopt solve --out`` is there too, as numpy arrays: ``t_s``,
    ``arg_latitude_rad``, ``roe_m`` (N x 6), ``mass_kg``, ``thrust_on``, ``alpha_rad``,
    ``beta_rad``, ``switching_function``, ``hill_m`` (N x 3); all None for an infeasible
    case. One name is in both: ``mass_kg`` is the trajectory's array, and the JSON's
    initial mass is ``to_dict()["mass_kg"]`` (= ``mass_kg[0]``). ``config_yaml`` is the
    resolved config (every default filled in).
    """

    def __init__(self, fields, trajectory=None, config_yaml=None):
        self._fields = fields
        self._trajectory = trajectory
        self.config_yaml = config_yaml

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        # A solve's trajectory arrays first: the JSON's scalar mass_kg (the initial mass,
        # mass_kg[0]) stays in to_dict().
        if name in TRAJECTORY_FIELDS and self._is_solve():
            return None if self._trajectory is None else self._trajectory[name]
        if name in self._fields:
            return self._fields[name]
        raise AttributeError(f"roeopt result has no field {name!r}")

    def _is_solve(self):
        return "impulses" not in self._fields

    def __dir__(self):
        names = list(self._fields) + ["to_dict", "trajectory", "config_yaml"]
        if self._trajectory is not None:
            names += list(TRAJECTORY_FIELDS)
        return sorted(set(names))

    @property
    def trajectory(self):
        """The sampled trajectory as a dict of numpy arrays (None if infeasible or impulsive)."""
        return self._trajectory

    def to_dict(self):
        """The fields as a dict with exactly the keys of the CLI's ``--json`` (a copy)."""
        return _json.loads(_json.dumps(self._fields))

    def __repr__(self):
        shown = ", ".join(f"{k}={self._fields[k]!r}" for k in ("status", "delta_v_mps") if k in self._fields)
        return f"roeopt.Result({shown})"


def _yaml_text(value):
    # JSON is YAML: the config's own parser reads it, with one key per line for messages.
    return _json.dumps(value, indent=1, allow_nan=True)


def _source(config, truth=None):
    """(name, text or None) for _core: a path is read by the library itself."""
    if isinstance(config, (str, _os.PathLike)):
        return _os.fspath(config), None
    if isinstance(config, dict):
        config = dict(config)
        if truth is not None:
            config["truth"] = truth
        return "<dict>", _yaml_text(config)
    raise TypeError(f"config must be a path or a dict, not {type(config).__name__}")


def _overrides(set):
    """`set` as `--set` assignments: a dict {key.path: value} or a list of 'key=value'."""
    if set is None:
        return []
    if isinstance(set, dict):
        return [f"{key}={_json.dumps(value) if not isinstance(value, str) else value}" for key, value in set.items()]
    if isinstance(set, str):
        return [set]
    return list(set)


def solve(config, *, set=None, guess=None, truth=None, trajectory=True, burns=None, opm=None, oem=None):
    """Solve one fuel-optimal transfer, as ``roeopt solve CONFIG --json``.

    config: a config file path, or a dict of the same keys (validated the same way).
    set: overrides, like ``--set``: a dict ``{"deputy.thrust_N": 0.07,
        "maneuver.roe_final_m[1]": -4000}`` or a list of ``"key.path=value"`` strings.
    guess: a warm start, like ``--guess-from``: a previous Result, its ``to_dict()``, a
        dict with ``lambda0`` (4 or 6 numbers) and ``lambda_m0``, or a ``--json`` file path.
    truth: a dict set as the config's ``truth:`` key, flown as by ``--truth`` (``{"model": "j2",
        "refine": True}`` is ``--truth j2 --refine``); a ``truth:`` block in the file is flown too.
    trajectory: False skips sampling the trajectory.
    burns, opm, oem: file paths, like ``--burns``, ``--opm``, ``--oem``: the burn table
        (CSV) and the CCSDS OPM and OEM of a converged plan (the config needs ``epoch``;
        nothing is written for a plan that did not converge).

    Returns a Result. Raises ConfigError for a bad config (key and rule attached). The
    GIL is released while solving: Python threads can solve in parallel.
    """
    name, text = _source(config, truth)
    overrides = _overrides(set)
    if truth is not None and text is None:
        # A file: its own text plus the truth block, parsed under the file's name (so
        # messages keep its lines); where the file has a truth: block, its keys are set.
        with open(name) as f:
            text = f.read()
        if _re.search(r"^truth\s*:", text, flags=_re.M):
            overrides = _truth_assignments(truth) + overrides
        else:
            text = text.rstrip("\n") + "\ntruth: " + _json.dumps(truth) + "\n"
    lambda0 = lambda_m0 = guess_path = None
    if isinstance(guess, Result):
        guess = guess.to_dict()
    if isinstance(guess, (str, _os.PathLike)):
        guess_path = _os.fspath(guess)
    elif isinstance(guess, dict):
        if guess.get("lambda0") is None:
            raise _config_error("guess: key 'lambda0': missing (a previous result's to_dict() has it)", "guess", 0,
                                "lambda0", "missing")
        lambda0 = [float(v) for v in guess["lambda0"]]
        lambda_m0 = float(guess.get("lambda_m0", 1.0))
    elif guess is not None:
        raise TypeError("guess must be a Result, a dict with lambda0 and lambda_m0, or a --json file path")
    paths = [_os.fspath(p) if p is not None else "" for p in (burns, opm, oem)]
    text_json, samples, resolved = _core.solve(name, text, overrides, lambda0, lambda_m0, guess_path, trajectory,
                                               *paths)
    return Result(_json.loads(text_json), samples, resolved)


def free_drift(config, *, set=None):
    """The ROE the deputy drifts to without thrust, Phi(tf, 0) X0, in the config's own
    planner model (Keplerian or J2; model.md sec. 3, 10), a_c-scaled [m], 6 entries.

    config, set: as for solve. A target equal to it needs no thrust (delta-v 0).
    """
    name, text = _source(config)
    return _core.free_drift(name, text, _overrides(set))


def impulsive(config, *, set=None, isp_s=300.0, times_s=None, arg_latitudes_rad=None):
    """The minimum-delta-v impulsive transfer, as ``roeopt impulsive CONFIG --json``.

    config, set: as for solve. isp_s: chemical Isp for the propellant [s].
    times_s / arg_latitudes_rad: a fixed impulse scheme (then the result also holds the
    optimum for comparison), like ``--times`` / ``--arg-latitudes-rad``.

    Returns a Result whose attributes are the JSON keys (``impulses`` is a list of dicts).
    """
    name, text = _source(config)
    json_text = _core.impulsive(name, text, _overrides(set), float(isp_s), list(times_s or []),
                                list(arg_latitudes_rad or []))
    return Result(_json.loads(json_text))


def export(table, point, *, burns=None, opm=None, oem=None, epoch=None, truth=None):
    """One converged sweep point's burn table, CCSDS OPM and OEM, as ``roeopt export TABLE
    --point N``: its config rebuilt from the sweep the table stores.

    burns, opm, oem: file paths (at least one). epoch: the UTC of t = 0 (ISO 8601) where
    the base config has none. truth: "two-body" or "j2" for an OEM of the truth flight.
    Raises ConfigError without an epoch, ValueError for a point that is missing or did
    not converge, RuntimeError when the table cannot be read or a file written.
    """
    paths = [_os.fspath(p) if p is not None else "" for p in (burns, opm, oem)]
    if not any(paths):
        raise ValueError("nothing to export: give burns, opm or oem")
    _core.export_point(_os.fspath(table), int(point), *paths, epoch or "", truth or "")


def isp_trade(config, *, power_W=None, isp=None, set=None):
    """The payload-maximising specific impulse at the config's power, as
    ``roeopt isp-trade CONFIG --json`` (README "Power and specific impulse").

    config, set: as for solve; the config needs ``deputy.power_W`` and
    ``deputy.efficiency``. power_W: the electric power [W], like ``--power`` (replaces
    ``deputy.power_W`` or the thrust). isp: the grid's Isp range ``(lo, hi)`` [s], like
    ``--isp LO:HI`` (None: a tenth of the feasibility edge to 1.05 times it).

    Returns the ``--json`` object as a dict, the same keys (``optimum``,
    ``feasibility_edge_isp_s``, ``curve``, ``closed_form``, ...; its ``status`` is
    "failed" where the CLI exits 4). Raises ConfigError for a bad config or one without
    power (the CLI's exit 65 and message), ValueError for a bad power_W or isp. The GIL
    is released while solving.
    """
    name, text = _source(config)
    isp_range = None if isp is None else [float(v) for v in isp]
    json_text = _core.isp_trade(name, text, _overrides(set), None if power_W is None else float(power_W), isp_range)
    return _json.loads(json_text)


def _truth_assignments(truth):
    """A truth dict ({"model": "j2", "refine": True, ...}) as "truth.KEY=VALUE" assignments."""
    if truth is None:
        return []
    if not isinstance(truth, dict):
        raise TypeError(f"truth must be a dict of the config's truth keys, not {type(truth).__name__}")
    return [f"truth.{key}={_json.dumps(value)}" for key, value in truth.items()]


def sweep(sweep_file_or_dict, *, threads=None, out=None, progress=False, resume=False, retry_failed=False,
          truth=None, force=False):
    """Run a sweep, as ``roeopt sweep FILE``: the same runner, journal, resume and table.

    sweep_file_or_dict: a sweep file path, or a dict of its keys (``base`` may then be a
        path, relative to the current directory, or a config dict).
    threads: OpenMP threads (None: all cores). out: the table path (None: the sweep's
        ``output:``, required for a dict). progress: print progress and the summary
        line on stderr/stdout. resume / retry_failed: as ``--resume`` / ``--retry-failed``.
    truth: a dict of the config's ``truth:`` keys set in the base config of every point,
        as ``--truth MODEL`` (``{"model": MODEL}``) and ``--refine`` (``"refine": True``).
    force: as ``--force``: solve again over an existing table or journal (without it,
        and without resume, an existing one raises RuntimeError, the CLI's exit 2).

    Returns the table's path. Raises ConfigError for a bad sweep file, OSError when the
    table cannot be written, KeyboardInterrupt after Ctrl-C (resumable), RuntimeError
    otherwise; warns (RuntimeWarning) when the table has failed points.
    """
    if threads is not None and int(threads) < 1:
        raise ValueError("threads must be at least 1")
    with _tempfile.TemporaryDirectory(prefix="roeopt-sweep-") as scratch:
        if isinstance(sweep_file_or_dict, dict):
            spec = dict(sweep_file_or_dict)
            base = spec.get("base")
            if isinstance(base, dict):
                base_path = _os.path.join(scratch, "base.yaml")
                with open(base_path, "w") as f:
                    f.write(_yaml_text(base))
                spec["base"] = base_path
            elif isinstance(base, (str, _os.PathLike)):
                spec["base"] = _os.path.abspath(_os.fspath(base))
            if out is None and spec.get("output") is None:
                raise ValueError("a sweep dict needs `output` or out=")
            if spec.get("output") is not None:
                spec["output"] = _os.path.abspath(_os.fspath(spec["output"]))
            path = _os.path.join(scratch, "sweep.yaml")
            with open(path, "w") as f:
                f.write(_yaml_text(spec))
        elif isinstance(sweep_file_or_dict, (str, _os.PathLike)):
            path = _os.fspath(sweep_file_or_dict)
        else:
            raise TypeError("sweep_file_or_dict must be a path or a dict")
        target = _os.fspath(out) if out is not None else _core.sweep_output(path)
        if not target:
            raise ValueError(f"{path}: no `output:` in the sweep file and no out=")
        code, stdout, stderr = _core.run_sweep(path, int(threads or 0), target, bool(resume), bool(retry_failed),
                                               bool(progress), _truth_assignments(truth), bool(force))
    message = (stderr or stdout).strip() or f"roeopt sweep exited with {code}"
    if code == 0:
        return target
    if code == 4:
        _warnings.warn(f"{target}: some points failed (see the table's status and message)", RuntimeWarning,
                       stacklevel=2)
        return target
    if code == 65:
        raise _config_error(message, path)
    if code == 74:
        raise OSError(message)
    if code == 130:
        raise KeyboardInterrupt(message)
    raise RuntimeError(message)


def open_table(path):
    """A sweep table's ``/grid`` view as an ``xarray.Dataset`` (one dimension per sweep
    axis, every numeric result as a variable, status with CF flags).

    Needs xarray and h5netcdf (Debian: python3-xarray python3-h5netcdf). A shard file
    has no /grid: merge the shards first (``roeopt merge``).
    """
    try:
        import xarray
    except ImportError as error:
        raise ImportError("roeopt.open_table needs xarray and h5netcdf: "
                          "apt install python3-xarray python3-h5netcdf (or pip install xarray h5netcdf)") from error
    try:
        import h5netcdf  # noqa: F401
    except ImportError as error:
        raise ImportError("roeopt.open_table needs h5netcdf: apt install python3-h5netcdf "
                          "(or pip install h5netcdf)") from error
    path = _os.fspath(path)
    import h5py
    with h5py.File(path, "r") as f:
        if "grid" not in f:
            kind = "a shard (merge the shards with `roeopt merge`)" if "points" in f else "not a roeopt sweep table"
            raise ValueError(f"{path} has no /grid view: {kind}")
    return xarray.open_dataset(path, engine="h5netcdf", group="grid")
