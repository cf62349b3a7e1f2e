"""sinew.batch on LocalClusters of 2 worker processes: every task once, a failing trial recorded
with its message, the sweep's force scales reaching the solve, a rerun skipping what is done, and
a worker killed (SIGKILL) in the middle of a task: the batch still finishes every task exactly once
and no half-written folder is left."""
import csv
import json
import os
import signal
import threading
import time

import pytest
import yaml

import sinew
from sinew import batch
from conftest import arm_motion

distributed = pytest.importorskip("distributed")


def write_trials(model, folder, count, frames):
    t, q = arm_motion(frames, duration=frames / 100.0)
    for k in range(count):
        sinew.Trial.from_arrays(model, t, q + 0.05 * k, name=f"t{k}", folder=os.path.join(folder, f"t{k}"))


def write_spec(path, **spec):
    with open(path, "w") as f:
        yaml.safe_dump(spec, f)
    return str(path)


def read_csv(path):
    return list(csv.DictReader(open(path)))


def test_batch_sweep_failure_and_rerun(model, tmp_path):
    write_trials(model, tmp_path / "trials", 2, 41)
    os.makedirs(tmp_path / "trials" / "broken")
    (tmp_path / "trials" / "broken" / "trial.yaml").write_text(
        "format: sinew-trial-1\nname: broken\ncoordinates: missing.sto\n")
    spec = write_spec(tmp_path / "spec.yaml", model="arm2_6m", trials="trials/*/trial.yaml",
                      options={"lowpass": 0},
                      sweep={"force_scale": {"distribution": "uniform", "low": 0.5, "high": 1.5},
                             "muscles": ["elbow_flexor"], "samples": 2, "seed": 7})
    rows, _, ran, out = batch.run(spec, workers=2, progress=False)
    assert ran == 6 and [r["task"] for r in rows] == [
        "broken-s0000", "broken-s0001", "t0-s0000", "t0-s0001", "t1-s0000", "t1-s0001"]
    table = read_csv(os.path.join(out, "results.csv"))
    assert [r["task"] for r in table] == [r["task"] for r in rows]
    broken = [r for r in table if r["trial"].endswith("broken/trial.yaml")]
    assert all(r["status"] == "error" and "missing.sto" in r["message"] for r in broken)
    good = [r for r in table if r["status"] == "ok"]
    assert len(good) == 4 and all(r["frames"] == "41" for r in good)
    # sample k has the same scale for every trial, and the solve used it
    assert good[0]["scale_elbow_flexor"] == good[2]["scale_elbow_flexor"]
    assert good[0]["scale_elbow_flexor"] != good[1]["scale_elbow_flexor"]
    assert 0.5 <= float(good[0]["scale_elbow_flexor"]) <= 1.5
    cal = json.load(open(os.path.join(out, "t0-s0000", "force_scales.json")))
    assert cal["force_scales"]["elbow_flexor"]["value"] == float(good[0]["scale_elbow_flexor"])
    assert json.load(open(os.path.join(out, "t0-s0000", "summary.json")))["calibration"].endswith(
        "force_scales.json")
    assert good[0]["peak_force_N_elbow_flexor"] != good[1]["peak_force_N_elbow_flexor"]
    assert not os.path.exists(os.path.join(out, batch.PARTIAL))

    # a rerun runs nothing and leaves the folders as they were
    stamps = {d: os.stat(os.path.join(out, d, "task.json")).st_mtime_ns for d in os.listdir(out)
              if os.path.isdir(os.path.join(out, d))}
    rows2, _, ran2, _ = batch.run(spec, workers=2, progress=False)
    assert ran2 == 0 and rows2 == rows
    assert stamps == {d: os.stat(os.path.join(out, d, "task.json")).st_mtime_ns for d in stamps}
    # --retry-failed reruns only the errors
    _, _, ran3, _ = batch.run(spec, workers=2, progress=False, retry_failed=True)
    assert ran3 == 2


def test_spec_errors(tmp_path):
    with pytest.raises(batch.SpecError, match="no 'trials'"):
        batch.load_spec(write_spec(tmp_path / "a.yaml", model="arm2_6m"))
    with pytest.raises(batch.SpecError, match="matches nothing"):
        batch.load_spec(write_spec(tmp_path / "b.yaml", model="arm2_6m", trials="none/*.yaml"))
    with pytest.raises(batch.SpecError, match="sweep muscle 'nope'"):
        batch.load_spec(write_spec(tmp_path / "c.yaml", model="arm2_6m", trials="c.yaml",
                                   sweep={"force_scale": {"distribution": "normal"}, "muscles": ["nope"]}))
    assert batch.main([str(tmp_path / "a.yaml")]) == 1


def test_killed_worker(model, tmp_path):
    # tasks of about a second each (Ipopt on 400 frames), 2 workers; the first task seen running
    # has its worker process killed
    write_trials(model, tmp_path / "trials", 6, 400)
    spec = write_spec(tmp_path / "spec.yaml", model="arm2_6m", trials="trials/*/trial.yaml",
                      options={"solver": "ipopt"})
    out = str(tmp_path / "spec_out")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address=None)
    killed = []

    def kill_one():
        partial = os.path.join(out, batch.PARTIAL)
        deadline = time.time() + 120
        while time.time() < deadline:
            running = os.listdir(partial) if os.path.isdir(partial) else []
            if running:
                time.sleep(0.2)  # inside the solve
                pid = int(running[0].split(".")[1])
                os.kill(pid, signal.SIGKILL)
                killed.append(running[0])
                return
            time.sleep(0.02)

    killer = threading.Thread(target=kill_one)
    killer.start()
    try:
        rows, _, ran, _ = batch.run(spec, workers=2, scheduler=cluster.scheduler_address,
                                    progress=False)
    finally:
        killer.join()
        cluster.close()
    assert len(killed) == 1
    # the killed task was run again by another process
    task, pid = killed[0].split(".")[:2]
    assert next(r for r in rows if r["task"] == task)["worker"].split(":")[1] != pid
    tasks = [f"t{k}" for k in range(6)]
    assert [r["task"] for r in rows] == tasks and all(r["status"] == "ok" for r in rows)
    assert ran == 6
    # each task folder complete, none half-written, nothing else left
    assert sorted(os.listdir(out)) == sorted(tasks + ["results.csv"])
    for t in tasks:
        files = set(os.listdir(os.path.join(out, t)))
        assert {"activations.sto", "forces.sto", "reserves.sto", "torques.sto", "summary.json",
                "task.json"} <= files
        head = open(os.path.join(out, t, "forces.sto")).read(200)
        assert "nRows=400" in head  # finished, not status=running
    assert len(read_csv(os.path.join(out, "results.csv"))) == 6
