"""Batches of trials on a Dask cluster: ``python3 -m sinew.batch SPEC.yaml [options]``.

SPEC.yaml (paths relative to the spec's folder):

    model: arm2_6m                   # built-in name or model file
    trials: trials/*/trial.yaml      # a glob, or a list of paths (globs allowed in the list)
    out: batch_out                   # optional, default <spec name>_out beside the spec
    options: {lowpass: 6, time: [0.1, 0.9]}   # optional: sinew.solve keywords (the command's)
    sweep:                           # optional: a Monte Carlo over muscle force scales
      force_scale: {distribution: lognormal, sigma: 0.1}   # or uniform {low, high},
                                                         # normal {mean, sd}
      muscles: [TRIlong, BIClong]    # optional, default every muscle
      samples: 16                    # --samples overrides
      seed: 1                        # --seed overrides

One task per trial and sample (sample k scales the same for every trial, drawn from
numpy's default_rng([seed, k])). Each task solves into OUT/.partial/<task>.<pid>.<uuid> and
renames that folder to OUT/<task> when it is complete, so OUT/<task> is always whole; a rerun
skips the tasks whose folder exists (--retry-failed reruns those that failed). A trial that fails
(bad input, ...) is recorded with its message (status "error") and the batch goes on. The rows
(one per task: status, frames, residuals, timing, scales, peak forces) are gathered into
OUT/results.csv. Runs on a LocalCluster (--workers N, one thread each, on 127.0.0.1), or on a
cluster started with ``dask scheduler`` / ``dask worker tcp://HOST:PORT`` with --scheduler
tcp://HOST:PORT (its workers need sinew importable: PYTHONPATH=/path/to/sinew). Exit code 0
when every task solved, 3 when some failed, 1 on a bad spec.
"""

import argparse
import csv
import glob
import json
import os
import shutil
import socket
import sys
import time
import uuid

import numpy as np
import yaml

PARTIAL = ".partial"
ROW_FIELDS = ["task", "trial", "sample", "status", "message", "frames", "failed_frames",
              "max_torque_residual_Nm", "root_max_force_N", "root_max_moment_Nm",
              "iterations_median", "solve_seconds", "frames_per_second", "task_seconds", "worker"]


class SpecError(ValueError):
    """A bad batch spec (the message names the key)."""


def load_spec(path, samples=None, seed=None, out=None):
    """The tasks of a spec: (model, out folder, task list). SpecError names what is wrong."""
    try:
        with open(path) as f:
            spec = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        raise SpecError(f"{path}: {e}") from None
    if not isinstance(spec, dict):
        raise SpecError(f"{path}: expected a mapping with model and trials")
    unknown = set(spec) - {"model", "trials", "out", "options", "sweep"}
    if unknown:
        raise SpecError(f"{path}: unknown keys {sorted(unknown)} (model, trials, out, options, sweep)")
    for key in ("model", "trials"):
        if key not in spec:
            raise SpecError(f"{path}: no '{key}'")
    base = os.path.dirname(os.path.abspath(path))
    model = str(spec["model"])
    model_file = os.path.join(base, model)
    if os.path.exists(model_file):
        model = model_file
    patterns = spec["trials"] if isinstance(spec["trials"], list) else [spec["trials"]]
    trials = []
    for p in patterns:
        full = os.path.join(base, str(p))
        matched = sorted(glob.glob(full)) if glob.has_magic(full) else [full]
        if not matched:
            raise SpecError(f"{path}: trials pattern '{p}' matches nothing")
        trials += matched
    options = spec.get("options") or {}
    if not isinstance(options, dict):
        raise SpecError(f"{path}: options must be a mapping of sinew.solve keywords")
    options = {k: tuple(v) if isinstance(v, list) and k == "time" else v for k, v in options.items()}
    out = out or os.path.join(base, spec.get("out") or os.path.splitext(os.path.basename(path))[0] + "_out")

    sweep = spec.get("sweep") or {}
    scales = [None]
    if sweep:
        scales = _sample_scales(path, sweep, model, samples, seed)
    names = _trial_names(trials)
    tasks = []
    for trial, name in zip(trials, names):
        for k, s in enumerate(scales):
            task = name if s is None else f"{name}-s{k:04d}"
            tasks.append({"task": task, "trial": trial, "sample": k if s is not None else "",
                          "model": model, "options": options, "force_scales": s, "out": out})
    return model, out, tasks


def _sample_scales(path, sweep, model, samples, seed):
    import sinew

    unknown = set(sweep) - {"force_scale", "muscles", "samples", "seed"}
    if unknown:
        raise SpecError(f"{path}: unknown sweep keys {sorted(unknown)} (force_scale, muscles, samples, seed)")
    dist = sweep.get("force_scale")
    if not isinstance(dist, dict) or "distribution" not in dist:
        raise SpecError(f"{path}: sweep needs force_scale: {{distribution: ...}}")
    all_muscles = sinew.Model(model).muscles
    muscles = sweep.get("muscles", all_muscles)
    for m in muscles:
        if m not in all_muscles:
            raise SpecError(f"{path}: sweep muscle '{m}' is not in model {model} ({', '.join(all_muscles)})")
    n = int(samples if samples is not None else sweep.get("samples", 1))
    seed = int(seed if seed is not None else sweep.get("seed", 0))
    kind = dist["distribution"]
    draws = {
        "lognormal": lambda rng: rng.lognormal(0.0, float(dist.get("sigma", 0.1)), len(muscles)),
        "uniform": lambda rng: rng.uniform(float(dist.get("low", 0.8)), float(dist.get("high", 1.2)),
                                           len(muscles)),
        "normal": lambda rng: rng.normal(float(dist.get("mean", 1.0)), float(dist.get("sd", 0.1)),
                                         len(muscles)),
    }
    if kind not in draws:
        raise SpecError(f"{path}: force_scale distribution '{kind}' (lognormal, uniform or normal)")
    scales = []
    for k in range(n):
        values = draws[kind](np.random.default_rng([seed, k]))
        if np.any(values <= 0):
            raise SpecError(f"{path}: sample {k} draws a force scale <= 0 (narrow the distribution)")
        scales.append({m: float(v) for m, v in zip(muscles, values)})
    return scales


def _trial_names(trials):
    """Folder-safe task names: the trial folder's name for a trial.yaml, else the file's stem;
    repeated names get their position appended."""
    names = []
    for t in trials:
        base = os.path.basename(os.path.dirname(t)) if os.path.basename(t) == "trial.yaml" \
            else os.path.splitext(os.path.basename(t))[0]
        names.append("".join(c if c.isalnum() or c in "-_." else "_" for c in base) or "trial")
    counts = {n: names.count(n) for n in names}
    return [f"{n}-{k}" if counts[n] > 1 else n for k, n in enumerate(names)]


def _read_json(path):
    with open(path) as f:
        return json.load(f)


def run_task(task, retry_failed=False):
    """Runs one task unless its folder is done; returns its row (dict) and whether it ran."""
    final = os.path.join(task["out"], task["task"])
    row_file = os.path.join(final, "task.json")
    if os.path.exists(row_file):
        row = _read_json(row_file)
        if not (retry_failed and row["status"] == "error"):
            return row, False
        shutil.rmtree(final)
    import sinew

    aside = os.path.join(task["out"], PARTIAL, f"{task['task']}.{os.getpid()}.{uuid.uuid4().hex}")
    os.makedirs(aside)
    start = time.perf_counter()
    row = {"task": task["task"], "trial": task["trial"], "sample": task["sample"]}
    options = dict(task["options"])
    try:
        if task["force_scales"]:
            calibration = os.path.join(aside, "force_scales.json")
            with open(calibration, "w") as f:  # a `sinew calibrate` file holding only force scales
                json.dump({"gains": {}, "activation_dynamics": {"tau_act": {"value": 0.015},
                                                                "tau_deact": {"value": 0.06}},
                           "force_scales": {m: {"value": v} for m, v in task["force_scales"].items()}},
                          f, indent=2)
            options["calibration"] = calibration
        result = sinew.solve(task["model"], task["trial"], out=aside, **options)
        s = result.summary
        row.update(status="ok" if result.ok else "failed_frames", message="",
                   frames=s["frames"], failed_frames=len(s["failed_frames"]),
                   max_torque_residual_Nm=s["max_torque_residual_Nm"],
                   root_max_force_N=s["root_residuals"]["max_force_N"],
                   root_max_moment_Nm=s["root_residuals"]["max_moment_Nm"],
                   iterations_median=s["iterations_median"], solve_seconds=s["solve_seconds"],
                   frames_per_second=s["frames_per_second"])
        forces = result.forces
        for k, m in enumerate(forces.labels):
            row[f"peak_force_N_{m}"] = float(np.max(np.abs(forces.values[:, k])))
    except Exception as e:  # a failing trial is recorded, the batch goes on
        row.update(status="error", message=f"{type(e).__name__}: {e}")
    for m, v in (task["force_scales"] or {}).items():
        row[f"scale_{m}"] = v
    row["task_seconds"] = time.perf_counter() - start
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    with open(os.path.join(aside, "task.json"), "w") as f:
        json.dump(row, f, indent=2)
    try:
        os.rename(aside, final)  # atomic; fails when another run of this task finished first
    except OSError:
        shutil.rmtree(aside, ignore_errors=True)
        return _read_json(row_file), False
    return row, True


def _progress(done, total, failed, start, stream):
    width = 30
    fill = width * done // max(total, 1)
    rate = done / max(time.perf_counter() - start, 1e-9)
    stream.write(f"\rbatch [{'#' * fill}{' ' * (width - fill)}] {done}/{total} tasks, "
                 f"{rate:.2f}/s, {failed} failed")
    stream.flush()


def run(spec, out=None, samples=None, seed=None, workers=2, scheduler=None, retry_failed=False,
        progress=True):
    """Runs a batch; returns (rows in task order, seconds, tasks that ran, OUT). Writes
    OUT/results.csv."""
    from distributed import Client, LocalCluster, as_completed

    _, out, tasks = load_spec(spec, samples, seed, out)
    os.makedirs(os.path.join(out, PARTIAL), exist_ok=True)
    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None)
        client = Client(cluster)
    start = time.perf_counter()
    rows, ran = {}, 0
    try:
        futures = client.map(run_task, tasks, retry_failed=retry_failed,
                             key=[f"sinew-{t['task']}-{uuid.uuid4().hex[:8]}" for t in tasks])
        index = {f.key: t["task"] for f, t in zip(futures, tasks)}
        failed = 0
        for future in as_completed(futures):
            row, did_run = future.result()
            rows[index[future.key]] = row
            ran += did_run
            failed += row["status"] != "ok"
            if progress:
                _progress(len(rows), len(tasks), failed, start, sys.stderr)
        if progress:
            sys.stderr.write("\n")
    finally:
        client.close()
        if cluster:
            cluster.close()
    seconds = time.perf_counter() - start
    # a killed worker's half-written folders: never renamed, so never seen as done
    shutil.rmtree(os.path.join(out, PARTIAL), ignore_errors=True)
    ordered = [rows[t["task"]] for t in tasks]
    write_csv(os.path.join(out, "results.csv"), ordered)
    return ordered, seconds, ran, out


def write_csv(path, rows):
    extra = sorted({k for r in rows for k in r} - set(ROW_FIELDS))
    with open(path + ".tmp", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=ROW_FIELDS + extra, restval="")
        w.writeheader()
        w.writerows(rows)
    os.replace(path + ".tmp", path)


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m sinew.batch", description=__doc__.split("\n")[0],
                                epilog="The spec format is in `python3 -c 'import sinew.batch; "
                                       "help(sinew.batch)'`.")
    p.add_argument("spec", help="batch spec .yaml (model, trials, optional out, options, sweep)")
    p.add_argument("--out", help="output folder (default: the spec's out)")
    p.add_argument("--samples", type=int, help="sweep samples (default: the spec's)")
    p.add_argument("--seed", type=int, help="sweep seed (default: the spec's, else 0)")
    p.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes (default 2)")
    p.add_argument("--scheduler", help="tcp://HOST:PORT of a running `dask scheduler` instead")
    p.add_argument("--retry-failed", action="store_true", help="rerun tasks recorded as errors")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    a = p.parse_args(argv)
    try:
        rows, seconds, ran, out = run(a.spec, a.out, a.samples, a.seed, a.workers, a.scheduler,
                                 a.retry_failed, not a.no_progress)
    except SpecError as e:
        print(f"sinew.batch: error: {e}", file=sys.stderr)
        return 1
    bad = [r for r in rows if r["status"] != "ok"]
    print(f"{len(rows)} tasks ({ran} run, {len(rows) - ran} already done) in {seconds:.1f} s; "
          f"{len(bad)} not ok; table in {os.path.join(out, 'results.csv')}")
    for r in bad:
        print(f"  {r['task']}: {r['status']} {r.get('message', '')}")
    return 0 if not bad else 3


if __name__ == "__main__":
    sys.exit(main())
