"""sinew from Python: models, trials and the solvers of the ``sinew`` command, as numpy arrays.

    import sinew
    model = sinew.Model("arm2_6m")                   # built-in name, or a .yaml / .osim path
    arms = model.moment_arms(model.default_q)        # (muscles, coordinates), m
    trial = sinew.Trial.from_arrays(model, time, q)  # or sinew.Trial("path/to/trial.yaml")
    so = sinew.solve(model, trial, cost=2, lowpass=6)
    so.forces.values                                 # (frames, muscles), N; so.forces.labels
    so.summary["max_torque_residual_Nm"]

Each solver call (``solve``, ``impedance``, ``reconstruct``, ``compare_emg``) runs the command of
the same name in this process, through the command's own option parser: keywords are the
command's options (``reserve_strength=2`` is ``--reserve-strength 2``), with its defaults and its
messages, and the result holds exactly the numbers the command writes (its .sto tables, read back
at full precision, and its summary.json). ``help(sinew.solve)`` lists the options. Bad input
raises ``sinew.InputError`` (a ValueError) with the command's message; a frame that could not be
solved is not an exception but ``result.exit_code == 3`` (``result.ok`` is False), as the
command's exit code. The GIL is released while a command runs.

Batches of trials on a Dask cluster: ``python3 -m sinew.batch SPEC.yaml`` (see sinew.batch).
"""

import json
import os
import re
import sys
import tempfile
import warnings
import weakref

import numpy as np


def _load_extension():
    """Imports _sinew: next to this package when installed, else from the build folder
    ($SINEW_BUILD_DIR, default build/ beside this package), as scripts/setup builds it."""
    try:
        from . import _sinew as ext  # installed next to the package
        return ext
    except ImportError:
        pass
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    build = os.environ.get("SINEW_BUILD_DIR", os.path.join(root, "build"))
    folder = os.path.join(build, "python")
    if folder not in sys.path:
        sys.path.insert(0, folder)
    try:
        import _sinew as ext
    except ImportError as e:
        raise ImportError(
            f"sinew: the compiled extension _sinew is not in {folder} ({e}); build it with "
            "scripts/setup, or cmake --build build --target _sinew, or set SINEW_BUILD_DIR"
        ) from e
    return ext


_ext = _load_extension()

InputError = _ext.InputError
InputError.__doc__ = "Bad input (file, option, name or array shape); the message says what and where."


class SinewWarning(UserWarning):
    """A warning the command printed (e.g. actuators it does not use)."""


class Model:
    """A musculoskeletal model, loaded once.

    Model(name_or_path): a built-in name (arm2, arm2_6m, arm2_6m_horizontal, wholebody) or a
    path to a sinew .yaml model or an OpenSim .osim file. InputError when it cannot be read.

    Attributes: name, source (what it was loaded from), coordinates, muscles, segments (lists of
    names, in model order), rotational (per coordinate: True for rad, False for m), default_q.
    Poses q are (nq,) for one or (n, nq) for n poses, in rad (rotational) or m (translational).
    """

    def __init__(self, name_or_path):
        self._core = _ext.Model(str(name_or_path))
        self.source = self._core.source
        self.name = self._core.name
        self.coordinates = list(self._core.coordinates)
        self.muscles = list(self._core.muscles)
        self.segments = list(self._core.segments)
        self.rotational = list(self._core.rotational)

    @property
    def default_q(self):
        """Default pose, (nq,) rad or m."""
        return np.array(self._core.default_q)

    @property
    def nq(self):
        return len(self.coordinates)

    @property
    def nm(self):
        return len(self.muscles)

    def lengths(self, q):
        """Muscle-tendon path lengths, m: (nm,) for q (nq,), (n, nm) for q (n, nq)."""
        return self._core.geometry(q)[0]

    def moment_arms(self, q):
        """Moment arms r = -dl/dq, m (or dimensionless for a translational coordinate):
        (nm, nq) for q (nq,), (n, nm, nq) for q (n, nq). Along a coupling the dependent
        coordinate's column is 0 and the independent one carries the constrained path's arm."""
        return self._core.geometry(q)[1]

    def inverse_dynamics(self, q, qd, qdd, loads=()):
        """Generalised forces tau (N·m or N) producing accelerations qdd at (q, qd).

        q, qd, qdd: (nq,) each, or (n, nq) each (rad, rad/s, rad/s², or m...). loads: external
        loads, each a tuple (segment name, force N, point m, free torque N·m), arrays (3,) or
        (n, 3) in ground axes. Returns (nq,) or (n, nq), gravity, damping and springs included.
        """
        return self._core.inverse_dynamics(q, qd, qdd, [tuple(l) for l in loads])

    def __repr__(self):
        return (f"sinew.Model({self.source!r}: {self.nq} coordinates, {self.nm} muscles, "
                f"{len(self.segments)} segments)")


class Table:
    """A time series the command wrote (a .sto file): time (n,) s, values (n, k), labels (k).

    table["name"] is one column (n,); table.to_dict() gives {label: column}.
    """

    def __init__(self, name, time, values, labels, in_degrees=False):
        self.name, self.time, self.values, self.labels = name, time, values, list(labels)
        self.in_degrees = in_degrees

    def __getitem__(self, label):
        try:
            return self.values[:, self.labels.index(label)]
        except ValueError:
            raise KeyError(f"{self.name}: no column {label!r} (has {', '.join(self.labels)})") from None

    def to_dict(self):
        return {label: self.values[:, k] for k, label in enumerate(self.labels)}

    @property
    def shape(self):
        return self.values.shape

    def __repr__(self):
        return f"sinew.Table({self.name!r}, {len(self.time)} rows x {len(self.labels)} columns)"


def read_sto(path):
    """Reads a .sto/.mot written by sinew (header up to endheader, then a time column)."""
    with open(path) as f:
        name = f.readline().strip()
        header = {}
        for line in f:
            line = line.strip()
            if line == "endheader":
                break
            if "=" in line:
                key, value = line.split("=", 1)
                header[key.strip()] = value.strip()
        labels = f.readline().rstrip("\n").split("\t")
        # float() parses the shortest round-trip digits back to the written doubles exactly
        rows = [[float(x) for x in line.split("\t")] for line in f if line.strip()]
    data = np.array(rows, dtype=float).reshape(len(rows), len(labels))
    return Table(name, data[:, 0].copy(), data[:, 1:].copy(), labels[1:],
                 header.get("inDegrees", "no") == "yes")


class Result:
    """What a command wrote: its tables (one per .sto, also as attributes: result.forces),
    summary (summary.json as a dict), exit_code (0, or 3 when some frame failed), ok, out (the
    output folder; a temporary one, removed with this object, unless out= was given), log (what
    the command printed) and warnings."""

    def __init__(self, command, out, exit_code, log, warnings_, temporary):
        self.command, self.out, self.exit_code, self.log = command, out, exit_code, log
        self.warnings = warnings_
        self.tables = {}
        for file in sorted(os.listdir(out)):
            if file.endswith(".sto"):
                self.tables[file[:-4]] = read_sto(os.path.join(out, file))
        summary = os.path.join(out, "summary.json")
        self.summary = _read_json(summary) if os.path.exists(summary) else {}
        if temporary:
            self._cleanup = weakref.finalize(self, temporary.cleanup)

    @property
    def ok(self):
        return self.exit_code == 0

    def __getattr__(self, name):
        tables = self.__dict__.get("tables", {})
        if name in tables:
            return tables[name]
        raise AttributeError(f"{self.command} result has no {name!r} (tables: {', '.join(tables)})")

    def __repr__(self):
        return (f"sinew.Result({self.command}, exit_code={self.exit_code}, tables="
                f"{', '.join(f'{k} {v.values.shape}' for k, v in self.tables.items())}, out={self.out!r})")


def _read_json(path):
    with open(path) as f:
        return json.load(f)


def _write_sto(path, name, time, labels, values):
    with open(path, "w") as f:
        f.write(f"{name}\nversion=1\nnRows={len(time)}\nnColumns={len(labels) + 1}\n"
                "inDegrees=no\nendheader\n")
        f.write("\t".join(["time"] + list(labels)) + "\n")
        for t, row in zip(time, values):
            # repr: the shortest digits that read back as the same double
            f.write("\t".join(repr(float(x)) for x in (t, *row)) + "\n")


def _matrix(value, rows, cols, what):
    a = np.asarray(value, dtype=float)
    if a.ndim == 1 and cols == 1:
        a = a[:, None]
    if a.shape != (rows, cols):
        raise InputError(f"{what} has shape {a.shape}, expected ({rows}, {cols})")
    return a


class Trial:
    """A trial: a manifest on disk that the commands read (capture/TRIAL_FORMAT.md).

    Trial(path): a trial manifest (trial.yaml), its folder, a bare .mot/.sto/.trc, or the
    built-in ``demo`` (for wholebody); checked when a command reads it.
    Trial.from_arrays(model, time, q, ...): a trial from numpy arrays, written to a folder
    (folder=..., else a temporary one removed with this object).
    """

    def __init__(self, path):
        path = str(path)
        if path != "demo" and not os.path.exists(path):
            raise InputError(f"{path}: no such trial (a trial.yaml, its folder, a .mot/.sto/.trc or demo)")
        self.path = path

    @classmethod
    def from_arrays(cls, model, time, q, loads=(), emg=None, emg_channels=None, emg_time=None,
                    name="trial", folder=None):
        """A trial from arrays, in SI units and model order.

        model: the Model (its coordinate names label q). time: (n,) s, increasing, n >= 4.
        q: (n, nq) rad or m. loads: external loads, each a dict with segment, force (n, 3) N,
        point (n, 3) m, optional torque (n, 3) N·m, all in ground axes, and optional name.
        emg: (ne, channels) envelopes at emg_time (default time), emg_channels: {channel:
        [muscle, ...]} in column order. Shapes are checked (InputError).
        """
        time = np.asarray(time, dtype=float)
        if time.ndim != 1:
            raise InputError(f"time has shape {time.shape}, expected (n,)")
        n = len(time)
        q = _matrix(q, n, model.nq, "q")
        if folder is None:
            temporary = tempfile.TemporaryDirectory(prefix="sinew-trial-")
            folder = temporary.name
        else:
            temporary = None
            os.makedirs(folder, exist_ok=True)
        manifest = ["format: sinew-trial-1", f"name: {json.dumps(name)}",
                    f"model: {json.dumps(model.name)}", "coordinates: coordinates.sto"]
        _write_sto(os.path.join(folder, "coordinates.sto"), "coordinates", time, model.coordinates, q)
        if loads:
            columns, labels = [], []
            manifest.append("external_loads:")
            for k, load in enumerate(loads):
                prefix = load.get("name", f"load{k + 1}")
                if "segment" not in load or "force" not in load or "point" not in load:
                    raise InputError(f"load {prefix}: needs segment, force and point")
                manifest += [f"  - name: {json.dumps(prefix)}", "    file: external_loads.sto",
                             f"    segment: {json.dumps(load['segment'])}"]
                parts = ["force", "point"] + (["torque"] if "torque" in load else [])
                for part in parts:
                    columns.append(_matrix(load[part], n, 3, f"load {prefix} {part}"))
                    names = [f"{prefix}_{part}_{axis}" for axis in "xyz"]
                    labels += names
                    manifest.append(f"    {part}: [{', '.join(names)}]")
            _write_sto(os.path.join(folder, "external_loads.sto"), "external_loads", time, labels,
                       np.hstack(columns))
        if emg is not None:
            if not emg_channels:
                raise InputError("emg needs emg_channels: {channel: [muscle, ...]} in column order")
            emg_time = time if emg_time is None else np.asarray(emg_time, dtype=float)
            channels = list(emg_channels)
            values = _matrix(emg, len(emg_time), len(channels), "emg")
            _write_sto(os.path.join(folder, "emg.sto"), "emg", emg_time, channels, values)
            manifest += ["emg:", "  file: emg.sto", "  channels:"]
            for c in channels:
                muscles = emg_channels[c]
                muscles = [muscles] if isinstance(muscles, str) else list(muscles)
                manifest.append(f"    {json.dumps(c)}: [{', '.join(json.dumps(m) for m in muscles)}]")
        with open(os.path.join(folder, "trial.yaml"), "w") as f:
            f.write("\n".join(manifest) + "\n")
        trial = cls(os.path.join(folder, "trial.yaml"))
        trial._temporary = temporary  # the folder lives as long as the trial
        return trial

    def __repr__(self):
        return f"sinew.Trial({self.path!r})"


def _option_arguments(options):
    """Keywords as the command's options: reserve_strength=2 -> --reserve-strength 2; True is a
    flag, False or None leaves it out; a tuple joins with commas (time=(0.5, 1.0) -> --time
    0.5,1.0); a list repeats the option (target=["a=1", "b=2"])."""
    args = []
    for key, value in options.items():
        flag = "--" + key.replace("_", "-")
        if value is None or value is False:
            continue
        if value is True:
            args.append(flag)
        elif isinstance(value, list):
            for v in value:
                args += [flag, _text(v)]
        elif isinstance(value, tuple):
            args += [flag, ",".join(_text(v) for v in value)]
        else:
            args += [flag, _text(value)]
    return args


def _text(value):
    # repr of a float is its shortest round-trip form, so the command parses the same double
    return repr(float(value)) if isinstance(value, (float, np.floating)) else str(value)


def _path(value, what):
    if isinstance(value, Model):
        return value.source
    if isinstance(value, Trial):
        return value.path
    if isinstance(value, Result):
        return value.out
    if isinstance(value, (str, os.PathLike)):
        return str(value)
    raise InputError(f"{what}: expected a sinew.{what.capitalize()} or a path, got {type(value).__name__}")


def _run(command, positionals, out, options, progress_flag=True):
    """Runs `sinew COMMAND POSITIONALS --out OUT OPTIONS` and reads what it wrote."""
    temporary = None
    if out is None:
        temporary = tempfile.TemporaryDirectory(prefix=f"sinew-{command}-")
        out = temporary.name
    args = [command, *positionals, "--out", str(out), *_option_arguments(options)]
    if progress_flag and "no_progress" not in options:
        args.append("--no-progress")
    try:
        code, log, err = _ext.run_command(args)
    except InputError as e:
        if temporary:
            temporary.cleanup()
        raise InputError(_python_message(str(e), options)) from None
    found = [line.strip() for line in err.splitlines() if "warning" in line]
    for w in found:
        warnings.warn(w, SinewWarning, stacklevel=3)
    return Result(command, str(out), code, log, found, temporary)


def _python_message(message, options):
    # CLI11 names the option as the command spells it; say which keyword that was
    unknown = re.findall(r"--([A-Za-z0-9-]+)", message)
    keys = [k for k in options if k.replace("_", "-") in unknown]
    return message + (f" (keyword {', '.join(keys)})" if keys and "not expected" in message else "")


def solve(model, trial, out=None, **options):
    """Static optimisation of every frame (`sinew solve MODEL TRIAL`).

    Returns a Result: activations (frames, muscles), forces (frames, muscles) N, reserves
    (frames, reserve actuators) N·m or N, torques (frames, coordinates) inverse dynamics N·m or N,
    each a Table with time and labels; summary (summary.json). out: folder to keep the files in.
    """
    return _run("solve", [_path(model, "model"), _path(trial, "trial")], out, options)


def impedance(model, trial, out=None, **options):
    """Co-contraction that sets joint stiffness (`sinew impedance MODEL TRIAL`).

    Returns a Result: activations, forces (frames, muscles), stiffness (frames, targets and
    ranges) N·m/rad, summary. target=["elbow=20"] repeats --target; see the options below.
    """
    return _run("impedance", [_path(model, "model"), _path(trial, "trial")], out, options)


def reconstruct(model, trial, solution, out=None, **options):
    """Forward-dynamics replay of a solution (`sinew reconstruct MODEL TRIAL SOLUTION_DIR`).

    solution: a solve Result or its output folder. Returns a Result: reconstructed and captured
    (time, q then u per coordinate, rad and rad/s or m and m/s), summary (errors, time on track).
    """
    return _run("reconstruct", [_path(model, "model"), _path(trial, "trial"),
                                _path(solution, "result")], out, options, progress_flag=False)


def compare_emg(model, trial, solution, out=None, **options):
    """The trial's EMG against a solution's activations (`sinew emg MODEL TRIAL SOLUTION_DIR`).

    Returns a Result: overlay (time, envelope and activation per channel), summary (per channel
    r, RMS difference, lag, onset agreement).
    """
    return _run("emg", [_path(model, "model"), _path(trial, "trial"), _path(solution, "result")],
                out, options, progress_flag=False)


def optimal_control(model, trial, out=None, **options):
    """Muscle-redundancy optimal control over the whole trial by direct collocation
    (`sinew optimal-control MODEL TRIAL`): activation dynamics and compliant tendons.

    Returns a Result: activations, excitations, forces (tendon forces, N),
    normalized_tendon_forces, fiber_lengths (m), fiber_velocities (m/s) (points, muscles),
    reserves, torques (points, coordinates), static_activations (the static-optimisation initial
    guess), each a Table with time and labels; summary (status, iterations, objective parts,
    residuals, solve_seconds, ...).
    """
    return _run("optimal-control", [_path(model, "model"), _path(trial, "trial")], out, options)


# each function's help ends with its command's options, spelt as keywords; a new command is one
# function calling _run and one entry here
_COMMANDS = {solve: "solve", impedance: "impedance", reconstruct: "reconstruct", compare_emg: "emg",
             optimal_control: "optimal-control"}


def _keyword_help(command):
    text = _ext.command_help(command)
    lines = []
    for line in text.splitlines():
        m = re.match(r"^(\s+)--([a-z0-9-]+)(.*)$", line)
        if m and m.group(2) not in ("out", "help", "no-progress"):
            rest = m.group(3)
            value = ""
            if rest.startswith("     "):  # a flag has no TYPE
                value, rest = "True", rest[4:]
            lines.append(f"    {m.group(1)}{m.group(2).replace('-', '_')}={value}{rest}")
        elif m is None and lines and line.startswith(" " * 10):
            lines.append("    " + line)  # an option's wrapped description
    return "\n".join(lines)


for _function, _command in _COMMANDS.items():
    _function.__doc__ += (f"\n    Options (keyword=TYPE default and meaning, as `sinew {_command} --help`):\n"
                          + _keyword_help(_command) + "\n")

__all__ = ["Model", "Trial", "Table", "Result", "InputError", "SinewWarning", "read_sto", "solve",
           "impedance", "reconstruct", "compare_emg", "optimal_control"]
