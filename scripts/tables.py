#!/usr/bin/python3
"""tables.py KIND DIR: a README.md (to stdout) with the numbers a sinew command wrote into DIR.

KIND:
  arm2   DIR from `sinew experiment arm2` (scripts/reproduce-arm2).
  bench  DIR holding Google Benchmark JSON files (scripts/bench): a table of medians per program.
  emg_walking  DIR from scripts/reproduce-emg-walking: r and lag per EMG channel, two solves.
  optimal_control  DIR from scripts/reproduce-optimal-control: EMG r / lag / onset per channel for
               static optimisation and optimal control, tendon forces, solve times.
"""
import json
import os
import sys

LABELS = {"accelerometer": "accelerometer (fused)",
          "differentiated_filtered": "filtered differentiation",
          "differentiated_raw": "raw differentiation"}


def pair(v, fmt="{:.3f}"):
    return " / ".join(fmt.format(x) for x in v)


def arm2(out):
    s = json.load(open(os.path.join(out, "summary.json")))
    cap, proc = s["capture"], s["processing"]
    acc = s["sensor_placement"][0]
    print("# arm2: the paper's section 5 reproduced\n")
    print("Regenerate with `scripts/reproduce-arm2` (runs `sinew experiment arm2 --out results/arm2 "
          f"--seed {s['seed']}`). Figures: `fig6_fast_torques.png`, `fig7_slow_torques.png`, "
          "`fig8_fast_reconstruction.png`, `fig9_slow_reconstruction.png`; tables per motion in "
          "`fast/` and `slow/` (`truth.sto`, `torques.sto`, `reconstruction.sto`, the captured "
          "`markers.trc` and `accelerometers.sto`).\n")
    print("Set-up: the model `arm2` (paper Table 1). Markers at shoulder, elbow and wrist, "
          f"{cap['marker_rate_hz']:g} Hz with {cap['marker_noise_m'] * 1000:g} mm noise per axis; "
          f"one 2-axis accelerometer `{acc['name']}` on the {acc['segment']} at "
          f"{acc['position_m'][0]:g}, {acc['position_m'][1]:g} m (t2, −s2 of eq. 1), "
          f"{cap['accelerometer_rate_hz']:g} Hz with {acc['noise_m_s2']:g} m/s² noise, no bias. "
          "Joint angles from the markers by inverse kinematics. Accelerometer path: q̈ fused from the "
          "sensor at every sample (eq. 4 as weighted least squares), q and q̇ from a Rauch-Tung-"
          "Striebel smoother of the raw marker angles driven by those accelerations (nothing is "
          "differentiated). Filtered path: angles low-passed zero-lag at "
          f"{proc['angle_lowpass_hz']:g} Hz (Butterworth, order {proc['angle_lowpass_order_per_pass']} "
          "per pass), then central differences. Raw path: central differences of the unfiltered "
          "angles. Torques are compared with the truth at the camera times; each torque history then "
          "drives an open-loop CVODES reconstruction from that method's own estimate of the initial "
          "state.\n")
    print("Motions: minimum-jerk shoulder 0→80°, elbow 20→110°; fast: the move takes 0.5 s, slow: 2 s.\n")
    for motion in ("fast", "slow"):
        m = s["motions"][motion]
        print(f"## {motion} motion ({m['duration_s']:g} s)\n")
        print("| method | torque RMS error [N·m] shoulder / elbow | power above "
              f"{proc['high_frequency_above_hz']:g} Hz [N²·m²] | reconstruction RMS error [deg] |")
        print("|---|---|---|---|")
        for key, label in LABELS.items():
            print(f"| {label} | {pair(m['torque_rms_error_Nm'][key])} | "
                  f"{pair(m['high_frequency_power_N2m2'][key], '{:.3g}')} | "
                  f"{pair(m['reconstruction_rms_error_deg'][key])} |")
        print(f"| true torque | — | {pair(m['high_frequency_power_N2m2']['truth'], '{:.3g}')} | — |\n")
    f = s["motions"]["fast"]
    err = f["torque_rms_error_Nm"]
    hf = f["high_frequency_power_N2m2"]
    rec = f["reconstruction_rms_error_deg"]
    print("## What the numbers say (fast motion)\n")
    print("- Torque error, accelerometer against raw differentiation: "
          f"{pair([r / a for r, a in zip(err['differentiated_raw'], err['accelerometer'])], '{:.0f}')}× "
          "smaller at shoulder / elbow; against filtered differentiation: "
          f"{pair([r / a for r, a in zip(err['differentiated_filtered'], err['accelerometer'])], '{:.1f}')}× "
          "smaller (the low-pass filter flattens the acceleration peaks of the fast move, paper fig. 6).")
    print(f"- Power above {proc['high_frequency_above_hz']:g} Hz: accelerometer "
          f"{pair(hf['accelerometer'], '{:.3g}')}, true {pair(hf['truth'], '{:.3g}')}, raw "
          f"{pair(hf['differentiated_raw'], '{:.3g}')} N²·m²: the raw torque is the paper's "
          "'high frequency noise'.")
    print("- Open-loop reconstruction RMS error [deg]: accelerometer "
          f"{pair(rec['accelerometer'])}, filtered {pair(rec['differentiated_filtered'])}, raw "
          f"{pair(rec['differentiated_raw'])}. Integration averages zero-mean torque noise away, so "
          "the reconstruction separates the methods far less than the torques do (figs. 8-9).")


def bench(out):
    """Medians of every Google Benchmark JSON in DIR (written by scripts/bench)."""
    import glob
    files = sorted(glob.glob(os.path.join(out, "*.json")))
    print("# Benchmarks\n")
    print("Regenerate with `scripts/bench` (runs every `build/bin/*_bench` pinned to one core, "
          "except `pipeline_bench` whose thread rows need both, with "
          "`--benchmark_repetitions=5 --benchmark_report_aggregates_only=true`, writes "
          "`<name>.json` here and this table with `scripts/tables.py bench results/bench`). "
          "Times are medians over the repetitions; wall time is what the issue targets, CPU time "
          "shows how much of it the program itself used (they differ when the machine is busy).\n")
    targets = {"WholebodyMuscleKinematics": "≤ 100 µs", "WholebodyMuscleKinematicsPositionStage": "≤ 100 µs",
               "WholebodyInverseDynamics": "≤ 60 µs", "BM_PipelineFrame": "≥ 2000 frames/s",
               "BM_ThreadSpeedup/iterations:3": "speedup ≥ 1.7",
               "BM_ImpedanceTrial/fast": "frame_ms_median ≤ 5 ms",
               "BM_DemoReplay/contact:0/feedback:0/iterations:1": "cpu_per_trial_second < 1",
               "BM_ReadWalking2": "≤ 20 ms",
               "BM_WalkingTrial/0/1/real_time": "solve_cpu_seconds ≤ 1.5 s",
               "BM_WalkingTrial/0/0/real_time": "solve_cpu_seconds ≤ 1.5 s",
               "BM_WalkingTrial/1/1/real_time": "solve_cpu_seconds ≤ 1.5 s",
               "BM_WholebodyDemo/iterations:1/real_time": "solve_cpu_seconds ≤ 60 s",
               "BM_Wrap/0": "≤ 2 µs", "BM_Wrap/1": "≤ 2 µs", "BM_Wrap/2": "≤ 2 µs",
               "BM_OpenSimSetup/0/iterations:3/real_time": "frame_ms_median ≤ 0.2 ms",
               "BM_OpenSimSetup/1/iterations:3/real_time": "frame_ms_median ≤ 0.3 ms",
               "BM_OpenSimSetup/2/iterations:3/real_time": "frame_ms_median ≤ 0.3 ms",
               "BM_TrialKinematics/fusion:1": "us_per_frame ≤ 50 µs",
               "BM_DemoReplayCommandTolerances/iterations:1": "cpu_per_trial_second ≤ 0.5",
               "sinew_solve_wholebody_demo/threads:1": "frames_per_s_cpu ≥ 5000",
               "speedup_2_over_1_threads": "wall_speedup ≥ 1.8",
               "BM_WholebodyOutputs": "us_per_frame ≤ 10"}
    for path in files:
        data = json.load(open(path))
        ctx = data.get("context", {})
        name = os.path.splitext(os.path.basename(path))[0]
        print(f"## {name}\n")
        load = ctx.get("load_avg")
        print(f"{ctx.get('date', '?')}, {ctx.get('host_name', '?')}: {ctx.get('num_cpus', '?')} CPUs at "
              f"{ctx.get('mhz_per_cpu', '?')} MHz, Google Benchmark library build {ctx.get('library_build_type', '?')}"
              + (f", load average {' / '.join(f'{x:.2f}' for x in load)}" if load else "") + ".\n")
        print("| benchmark | median wall time | median CPU time | target | counters |")
        print("|---|---|---|---|---|")
        rows = data.get("benchmarks", [])
        medians = [b for b in rows if b.get("aggregate_name") == "median"]
        for b in medians or rows:  # without repetitions there are no aggregates
            unit = {"ns": "ns", "us": "µs", "ms": "ms", "s": "s"}.get(b.get("time_unit", "ns"), "?")
            base = b.get("run_name", b["name"])
            counters = ", ".join(f"{k} {v:g}" for k, v in b.items()
                                 if k not in {"name", "run_name", "run_type", "repetitions",
                                              "threads", "aggregate_name", "aggregate_unit",
                                              "iterations", "real_time", "cpu_time", "time_unit",
                                              "family_index", "per_family_instance_index",
                                              "repetition_index", "error_occurred",
                                              "error_message", "label"}
                                 and isinstance(v, (int, float)))
            print(f"| {base} | {b['real_time']:.4g} {unit} | {b['cpu_time']:.4g} {unit} | "
                  f"{targets.get(base, '')} | {counters} |")
        print()
        if name == "impedance_bench":
            impedance_ratios(medians or rows)
        if name == "live_bench":
            live_note(medians or rows, load, ctx.get("num_cpus"))
        if name in ("process_bench", "trial_kinematics_bench", "reconstruction_bench"):
            print("Where the time goes, what limits the replay's step and why the issue-15 targets are "
                  "missed: [speed_profile.md](speed_profile.md) (measured by hand, with the load).\n")
        if name == "static_optimization_bench":
            print("The reserve-free check's share of the solve against its shortfall tolerance "
                  "(`BM_WholebodyCheckShare`, measured by hand): "
                  "[speed_profile.md](speed_profile.md).\n")
        if name == "sto_writer_bench":
            sto_writer_note(medians or rows)
        if name == "optimal_control_bench":
            print("Where the time goes, and why the targets are missed: "
                  "[optimal_control_profile.md](optimal_control_profile.md) (measured by hand).\n")
    so = os.path.join(out, "static_optimization_bench.json")
    if os.path.exists(so):
        scaling(so)


def sto_writer_note(rows):
    """Why the output-writing target is missed: the shortest round-trip formatting alone."""
    by = {r["name"].replace("_median", ""): r for r in rows}
    out, fmt = by.get("BM_WholebodyOutputs"), by.get("BM_WholebodyRowFormatting")
    if not out or not fmt:
        return
    values = out.get("values_per_frame", 0)
    std, ours = (by.get(f"BM_WholebodyValueFormatting/formatter:{k}") for k in (0, 1))
    compared = (f" (text::writeShortest, the characters of std::to_chars: "
                f"{ours['us_per_frame']:.0f} against std::to_chars' {std['us_per_frame']:.0f} µs "
                f"per frame for the values alone)" if std and ours else "")
    print(f"The ≤ 10 µs per frame target is missed: {values:.0f} values per frame (300 muscles' "
          f"activations and forces, a reserve and a torque per coordinate) cost "
          f"{out['us_per_frame']:.0f} µs of CPU, of which {fmt['us_per_frame']:.0f} µs is the "
          f"shortest round-trip formatting{compared} "
          f"({1e3 * fmt['us_per_frame'] / max(values, 1):.0f} ns per value on this loaded VM); "
          f"the rest is the copy into the file. 10 µs would need about 12 ns per value; "
          f"Dragonbox (libfmt 9), timed by hand on this machine at about 21 ns per value, would "
          f"still miss it. See [speed_profile.md](speed_profile.md).\n")


def live_note(rows, load, cpus):
    """Real-time factors of live_bench by wall and by CPU time, and the share of a core the run
    got (CPU / wall time): the issue's target is >= 1 on one core, which a core shared with other
    work cannot show in wall time."""
    lines = []
    for b in rows:
        if "cpu_real_time_factor" not in b:
            continue
        lines.append(f"{b.get('run_name', b['name']).replace('BM_Live/', '').replace('/iterations:3', '')}: "
                     f"{b['real_time_factor']:.2f} wall, {b['cpu_real_time_factor']:.2f} CPU "
                     f"({100 * b['cpu_time'] / b['real_time']:.0f} % of a core)")
    if lines:
        busy = f" at load average {load[0]:.1f} on {cpus} CPUs" if load else ""
        print(f"Real-time factors (simulated s per wall s, per CPU s of the thread; target ≥ 1 on one "
              f"core), with the share of the pinned core the run got{busy}: " + "; ".join(lines) + ".\n")


def impedance_ratios(rows):
    """Ipopt over fast per frame for each impedance_bench family with both rows: the wall-clock
    frame median and the CPU time per frame (less sensitive to a busy machine)."""
    by = {b.get("run_name", b["name"]): b for b in rows}
    lines = []
    for family in ("BM_ImpedanceTrial", "BM_ImpedanceRange"):
        fast, ipopt = by.get(family + "/fast"), by.get(family + "/ipopt/iterations:1")
        if not fast or not ipopt:
            continue
        def cpu(b):
            return b["cpu_time"] / b["frames"]  # cpu_time is per iteration
        lines.append(f"{family}: {ipopt['frame_ms_median'] / fast['frame_ms_median']:.0f}x "
                     f"({ipopt['frame_ms_median']:.4g} / {fast['frame_ms_median']:.4g} ms frame median), "
                     f"CPU per frame {cpu(ipopt) / cpu(fast):.0f}x")
    if lines:
        print("Ipopt / fast per frame: " + "; ".join(lines) + ".\n")


def scaling_rows(data):
    """(muscles, dofs, fast solve ms, fast frame ms, ipopt solve ms) per synthetic model, from the
    medians of static_optimization_bench (arm2_6m, 6 muscles, is left out)."""
    rows = {}
    for b in data.get("benchmarks", []):
        if b.get("aggregate_name", "median") != "median" or b.get("muscles", 0) < 100:
            continue
        run = b.get("run_name", b["name"])
        if not run.endswith("/1/real_time") and "/1/iterations:1/" not in run:
            continue
        r = rows.setdefault(int(b["muscles"]), {"dofs": int(b["dofs"])})
        if run.startswith("BM_StaticOptimizationFast/"):
            r["fast"], r["frame"] = b["solve_ms"], b["frame_ms"]
        elif run.startswith("BM_StaticOptimizationIpopt/"):
            r["ipopt"] = b["solve_ms"]
    return [(m, r["dofs"], r.get("fast"), r.get("frame"), r.get("ipopt")) for m, r in sorted(rows.items())]


def dof_rows(data):
    """(dofs, muscles, fast solve ms, fast frame ms, CPU ms per frame) of BM_StaticOptimizationDofs
    (static_optimization_bench: the fast path at a fixed muscle count on 20 to 320 coordinates)."""
    rows = []
    for b in data.get("benchmarks", []):
        if b.get("aggregate_name", "median") != "median":
            continue
        if b.get("run_name", b["name"]).startswith("BM_StaticOptimizationDofs/"):
            cpu = b["cpu_time"] / b["frames"] if b.get("frames") else None
            rows.append((int(b["dofs"]), int(b["muscles"]), b["solve_ms"], b["frame_ms"], cpu))
    return sorted(rows)


def muscle_cpu(data):
    """CPU ms per frame of the fast path at each muscle count (one thread), where the JSON has the
    frames counter."""
    out = {}
    for b in data.get("benchmarks", []):
        run = b.get("run_name", b["name"])
        if (b.get("aggregate_name", "median") == "median" and b.get("frames") and b.get("muscles", 0) >= 100
                and run.startswith("BM_StaticOptimizationFast/") and run.endswith("/1/real_time")):
            out[int(b["muscles"])] = b["cpu_time"] / b["frames"]
    return out


def scaling(path):
    """The muscle-count scaling table of static_optimization_bench, with log-log slopes."""
    import math
    rows = scaling_rows(json.load(open(path)))
    if not rows:
        return
    print("## Scaling with the muscle count (static_optimization_bench, fixed coordinates)\n")
    print("![scaling](scaling.png) (`scripts/plot.py scaling results/bench`)\n")
    print("Synthetic models at a fixed number of coordinates, so only the muscle count changes; "
          "medians per frame over a 2 s motion, one core. Slope: d log t / d log M from the row "
          "above (1 is linear).\n")
    print("| muscles | coordinates | fast solve [ms] | slope | per muscle [µs] | fast frame [ms] | "
          "Ipopt solve [ms] | slope | Ipopt / fast |")
    print("|---|---|---|---|---|---|---|---|---|")
    prev = None
    for m, dofs, fast, frame, ipopt in rows:
        def slope(i, v):
            if prev is None or v is None or prev[i] is None or v <= 0 or prev[i] <= 0:
                return "—"
            return f"{math.log(v / prev[i]) / math.log(m / prev[0]):.2f}"

        def fmt(v):
            return "—" if v is None else f"{v:.4g}"
        ratio = f"{ipopt / fast:.0f}" if fast and ipopt else "—"
        print(f"| {m} | {dofs} | {fmt(fast)} | {slope(2, fast)} | "
              f"{fmt(None if fast is None else 1e3 * fast / m)} | {fmt(frame)} | {fmt(ipopt)} | "
              f"{slope(4, ipopt)} | {ratio} |")
        prev = (m, dofs, fast, frame, ipopt)
    print()
    data = json.load(open(path))
    cpu = muscle_cpu(data)
    if cpu:
        ms = sorted(cpu)
        print("CPU time per frame of the fast path (whole frame, cpu_time / frames; less sensitive to a "
              "shared machine than the wall-clock medians): " + ", ".join(
                  f"{m} muscles {cpu[m]:.3g} ms" for m in ms) + "; log-log slope "
              f"{math.log(cpu[ms[-1]] / cpu[ms[0]]) / math.log(ms[-1] / ms[0]):.2f} over {ms[0]}→{ms[-1]}.\n")
    drows = dof_rows(data)
    if drows:
        print(f"### Against the coordinate count ({drows[0][1]} muscles, BM_StaticOptimizationDofs)\n")
        print("| coordinates | fast solve [ms] | fast frame [ms] | CPU per frame [ms] | slope (CPU) |")
        print("|---|---|---|---|---|")
        prev = None
        for dofs, m, solve, frame, c in drows:
            slope = "—" if prev is None or not c or not prev[1] else \
                f"{math.log(c / prev[1]) / math.log(dofs / prev[0]):.2f}"
            print(f"| {dofs} | {solve:.4g} | {frame:.4g} | {'—' if c is None else f'{c:.4g}'} | {slope} |")
            prev = (dofs, c)
        print()


def emg_walking(out):
    """Per channel r and lag of least-effort and EMG-informed solving (scripts/reproduce-emg-walking)."""
    runs = [(d, json.load(open(os.path.join(out, d, "summary.json"))))
            for d in ("compare_effort", "compare_emg_informed", "compare_calibrated")]
    solves = {d: json.load(open(os.path.join(out, s, "summary.json")))
              for d, s in (("compare_effort", "solve_effort"),
                           ("compare_emg_informed", "solve_emg_informed"),
                           ("compare_calibrated", "calibrated"))}
    cal = json.load(open(os.path.join(out, "calibrated", "calibration.json")))

    def column(solve, name, muscle):
        with open(os.path.join(out, solve, name + ".sto")) as f:
            lines = f.read().splitlines()
        i = next(k for k, line in enumerate(lines) if line.strip() == "endheader")
        j = lines[i + 1].split("\t").index(muscle)
        return [float(line.split("\t")[j]) for line in lines[i + 2:] if line.strip()]

    print("# EMG versus prediction: the real walking trial\n")
    print("Regenerate with `scripts/reproduce-emg-walking`. Model: opensim-core's "
          "`subject_walk_armless_18musc.osim` as it is, its two patellofemoral "
          "CoordinateCouplerConstraints imported as couplings (`knee_angle_*_beta` = `knee_angle_*`, "
          "model/coupling.h). Trial: `trial.yaml` (IK "
          "coordinates, GRF on calcn_r/l, the 8 processed EMG envelopes mapped to the left leg as "
          "Moco's exampleEMGTracking maps them), 0.83-2.0 s, 100 Hz frames. Solver: fast path, "
          "p = 2, linear muscles, reserves on every coordinate (strength 1).\n")
    print("| channel | muscle | r (least effort) | lag ms | on/off agr. | r (EMG-informed) | lag ms | on/off agr. "
          "| r (calibrated) | lag ms | on/off agr. |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    a, b, c = (r[1]["channels"] for r in runs)
    for name in a:
        cells = " | ".join(f"{v[name]['r']:.2f} | {v[name]['lag_ms']:.0f} | {v[name]['onset_agreement']:.2f}"
                           for v in (a, b, c))
        print(f"| {name} | {', '.join(a[name]['muscles'])} | {cells} |")
    print()
    for d, s in solves.items():
        print(f"- `{d}`: EMG weight {s.get('emg_weight', 0)}, max torque residual "
              f"{s['max_torque_residual_Nm']:.2g} N·m over {s['frames']} frames.")
    ratio = solves["compare_effort"]["reserve_peak_ratio"]
    print()
    print("Peak reserve over peak torque per coordinate (least effort, `solve_effort/summary.json` "
          "reserve_peak_ratio; the pelvis and lumbar rows have no muscle, so 1):\n")
    print("| coordinate | reserve / torque |")
    print("|---|---|")
    for name, v in sorted(ratio.items(), key=lambda kv: -kv[1]):
        print(f"| {name} | {v:.2f} |")
    print()
    print("Figures: `compare_*/emg_<channel>.png` (processed EMG against the predicted activation).\n")
    emg_walking_calibration(cal, b, c)

    def passive(m):  # the largest force of a muscle at its least activation (min_control)
        f, act = column("solve_effort", "forces", m), column("solve_effort", "activations", m)
        return max(x for x, y in zip(f, act) if y < min(act) + 1e-6)
    print("## What the numbers say\n")
    print("The knee is now modelled as OpenSim does: without the couplings "
          "`knee_angle_*_beta` were free coordinates (and took the trial's beta column, which holds the "
          "knee angle in radians under an `inDegrees=yes` header, so the patella sat near 1°); their "
          "reserves reached 307 and 533 times the peak torque. With beta following the knee, the "
          "quadriceps act on `knee_angle_*` through the patella (moment arms r_knee + r_beta) and the "
          f"knee reserves fall to {ratio['knee_angle_l']:.2f} (left) and {ratio['knee_angle_r']:.2f} "
          "(right) of the peak knee moment. sinew warns about the beta column and uses the coupling.\n")
    r0 = [x["r"] for x in a.values()]
    gain = sorted(((b[n]["r"] - a[n]["r"], n) for n in a), reverse=True)
    agree = ", ".join(f"{n} {a[n]['r']:.2f}" for n in sorted(a, key=lambda n: -a[n]["r"]) if a[n]["r"] >= 0.3)
    disagree = ", ".join(f"{n} {a[n]['r']:.2f}" for n in sorted(a, key=lambda n: a[n]["r"]) if a[n]["r"] < 0.1)

    def floor_share(m):  # share of frames at the least activation (min_control)
        act = column("solve_effort", "activations", m)
        return sum(y < min(act) + 1e-6 for y in act) / len(act)
    print(f"With least effort r is between {min(r0):.2f} and {max(r0):.2f}. It follows the EMG on "
          f"{agree}; it does not on {disagree}. EMG tracking (weight 10) moves it most on "
          f"{gain[0][1]} ({a[gain[0][1]]['r']:.2f} to {b[gain[0][1]]['r']:.2f}) and "
          f"{gain[1][1]} ({a[gain[1][1]]['r']:.2f} to {b[gain[1][1]]['r']:.2f}), the torques still "
          "matched. The main remaining cause is passive force with a rigid tendon: the linear muscle's "
          "spring (F = a·F_max + k·max(0, l − l_rest), k = F_max/l_opt, engaging at 15 % fibre strain, "
          "model/FORMAT.md) sees the whole path stretch as fibre stretch, where the real Achilles and "
          "quadriceps tendons take much of it. So muscles carry large forces at their least activation "
          "(the model's min_control, 0.01; largest force there: soleus_l "
          f"{passive('soleus_l'):.0f} N, gasmed_l {passive('gasmed_l'):.0f} N, recfem_r "
          f"{passive('recfem_r'):.0f} N). The passive soleus already meets most of the stance "
          f"plantarflexion need, so soleus sits at its lower bound in {100 * floor_share('soleus_l'):.0f} % "
          "of the frames (r near 0) while tibialis anterior works against the passive plantarflexors. "
          "The hip rotations are the rows where the reserve exceeds the torque "
          f"({ratio.get('hip_rotation_l', float('nan')):.1f} and "
          f"{ratio.get('hip_rotation_r', float('nan')):.1f}): the 18 muscles act on them only as a side "
          "effect, which the reserve cancels. Until sinew has a compliant tendon, these numbers test "
          "the sharing among the actively working muscles more than that of the "
          "passively loaded ones (soleus, vasti).\n")
    print("The pelvis CustomJoint (six coordinates to ground) is imported as six ordinary coordinates, "
          "not as a floating root: its rows carry reserves named `reserve_pelvis_*` where OpenSim "
          "reports residuals. No muscle crosses them (every path point is distal of the pelvis), so "
          "this changes names and the reserve weight, not the muscle sharing.\n")


def emg_walking_calibration(cal, informed, calibrated):
    """The calibration section of the emg_walking README (calibrated/calibration.json), with the
    per-channel comparisons of the uncalibrated and calibrated EMG-informed solves."""
    before, after, st = cal["objective"]["before"], cal["objective"]["after"], cal["settings"]
    print("## Calibration\n")
    print(f"`sinew calibrate` (`calibrated/calibration.json`; the calibrated solve beside it): "
          f"{cal['algorithm']}, {cal['status']} after {cal['evaluations']} evaluations in "
          f"{cal['seconds']:.1f} s, per-frame EMG weight {st['emg_weight']:g}, reserve weight "
          f"{st['reserve_weight']:g}, prior weight {st['prior_weight']:g}. Objective J = J_emg + "
          f"w_r J_res + w_p J_prior: {before['total']:.3f} → {after['total']:.3f} (J_emg, the "
          f"relative squared mismatch of activation and calibrated EMG, {before['emg']:.3f} → "
          f"{after['emg']:.3f}; J_res, the reserves' share of the squared torque, "
          f"{before['reserve']:.3f} → {after['reserve']:.3f}).\n")
    print("| parameter | start | fitted | bounds |")
    print("|---|---|---|---|")
    rows = [(f"gain {k}", v) for k, v in cal["gains"].items()]
    rows += [(k, v) for k, v in cal["activation_dynamics"].items()]
    rows += [(f"force scale {k}", v) for k, v in cal["force_scales"].items()]
    for name, v in rows:
        at = " (at bound)" if min(abs(v["value"] - v["lower"]), abs(v["value"] - v["upper"])) < 1e-3 * v["upper"] else ""
        print(f"| {name} | {v['start']:.3g} | {v['value']:.3g}{at} | {v['lower']:g}-{v['upper']:g} |")
    print()
    better = [k for k in informed if calibrated[k]["r"] > informed[k]["r"] + 0.05]
    at_bound = [name for name, v in rows
                if min(abs(v["value"] - v["lower"]), abs(v["value"] - v["upper"])) < 1e-3 * v["upper"]]
    mean = lambda d: sum(v["r"] for v in d.values()) / len(d)
    print(f"What changed: r rises by more than 0.05 on {len(better)} of {len(informed)} channels "
          f"({', '.join(better)}); mean r {mean(informed):.2f} → {mean(calibrated):.2f} against the "
          "uncalibrated EMG-informed solve with the same EMG weight. This is an in-sample fit (the "
          "parameters are fitted to the same frames they are judged on), so it says how far gains, "
          "time constants and strengths can reconcile the recorded EMG with these torques, not that "
          "the calibrated model predicts another trial. "
          + (f"Parameters at a bound ({', '.join(at_bound)}) mark where the EMG and the torques "
             "disagree more than the bounds allow; read them with the model's limits in the next "
             "section, not as measured strengths. "
             if at_bound else "")
          + "The fit itself is tested on synthetic trials with known gains, strengths and time "
          "constants (tests/problems/calibration_test.cpp).\n")


def impedance(out):
    """results/impedance README: hand stiffness ellipses vs Mussa-Ivaldi et al. 1985, wholebody."""
    import glob
    import math
    import json
    with open(os.path.join(out, "ellipses.json")) as f:
        e = json.load(f)
    print("# Impedance: co-contraction, joint and hand stiffness\n")
    print("Regenerate with `scripts/reproduce-impedance` (runs `sinew impedance-ellipses "
          "arm2_6m_horizontal` at co-contraction levels 0.1, 0.05 and 0.02, `sinew "
          "impedance-force-holding arm2_6m_horizontal` with `scripts/stiffness_sensitivity.py`, and "
          "`sinew impedance wholebody demo` with doubled knee and ankle stiffness; this README by "
          "`scripts/tables.py impedance results/impedance`).\n")
    print(f"## Hand stiffness ellipses ({e['model']}, co-contraction level {e['activation']}, "
          f"short-range gamma {e['short_range_gamma']})\n")
    print("![ellipses](ellipses.png)\n")
    print("At each pose the arm is held by the activations closest (least squares) to the level in "
          "every muscle that give no net joint torque, so the hand exerts no force (F_h = 0), as "
          "when a subject holds a manipulandum still; K_x = J^-T K_q J^-1 at the forearm's end "
          "(0.25 m from the elbow). Angles in the arm's plane; 'major vs line' is the major axis "
          "minus the shoulder-hand direction, folded into [-90, 90] deg.\n")
    print("| shoulder, elbow [deg] | hand [m] | mean activation | K_q ss, se, ee [N·m/rad] | "
          "major [N/m] | minor [N/m] | ratio | major vs line [deg] |")
    print("|---|---|---|---|---|---|---|---|")
    for p in e["poses"]:
        K = p["Kq_Nm_per_rad"]
        print(f"| {p['shoulder_deg']:.0f}, {p['elbow_deg']:.0f} | ({p['hand_m'][0]:.3f}, "
              f"{p['hand_m'][1]:.3f}) | {sum(p['activations']) / len(p['activations']):.3f} | "
              f"{K[0][0]:.0f}, {K[0][1]:.0f}, {K[1][1]:.0f} | {p['major_N_per_m']:.0f} | "
              f"{p['minor_N_per_m']:.0f} | {p['ratio']:.2f} | {p['major_minus_line_deg']:.1f} |")
    print()
    levels = [e]
    for path in sorted(glob.glob(os.path.join(out, "level_*", "ellipses.json"))):
        with open(path) as f:
            levels.append(json.load(f))
    levels.sort(key=lambda x: -x["activation"])
    print("### Against the measured human ellipses\n")
    print("| property | " + " | ".join(f"sinew, level {x['activation']}" for x in levels) +
          " | Mussa-Ivaldi, Hogan & Bizzi 1985 (J Neurosci 5(10):2732-2743) |")
    print("|---|" + "---|" * len(levels) + "---|")
    def span(key, fmt, absolute=False):
        cells = []
        for x in levels:
            v = [abs(p[key]) if absolute else p[key] for p in x["poses"]]
            cells.append(f"{min(v):{fmt}} - {max(v):{fmt}}")
        return " | ".join(cells)
    print(f"| major axis [N/m] | {span('major_N_per_m', '.0f')} | hundreds of N/m (their figures; "
          "not re-digitised for this table) |")
    print(f"| minor axis [N/m] | {span('minor_N_per_m', '.0f')} | (as above) |")
    print(f"| shape (major/minor) | {span('ratio', '.1f')} | elongated; shape similar across "
          "subjects and kept over days, while the size varied |")
    print(f"| major axis vs shoulder-hand line [deg] | {span('major_minus_line_deg', '.0f', True)} "
          "| major axis roughly along the shoulder-hand line over most of the workspace, turning "
          "with the hand position |")
    # the same hand geometry with a joint stiffness of similar shoulder and elbow terms
    human_kq = [[15.0, 6.0], [6.0, 16.0]]
    majors_h, diffs_h = [], []
    for p in e["poses"]:
        (a, b), (c, d) = p["J_m"]
        det = a * d - b * c
        ji = [[d / det, -b / det], [-c / det, a / det]]  # J^-1
        kx = [[sum(ji[k][i] * human_kq[k][l] * ji[l][j] for k in range(2) for l in range(2))
               for j in range(2)] for i in range(2)]
        k11, k12, k22 = kx[0][0], 0.5 * (kx[0][1] + kx[1][0]), kx[1][1]
        mean, half = 0.5 * (k11 + k22), math.hypot(0.5 * (k11 - k22), k12)
        axis = 0.5 * math.atan2(2 * k12, k11 - k22)
        (sx, sy), (hx, hy) = p["shoulder_m"], p["hand_m"]
        diff = math.degrees(axis - math.atan2(hy - sy, hx - sx))
        diffs_h.append(abs((diff + 90) % 180 - 90))
        majors_h.append(mean + half)
    print(f"| same geometry, K_q = [[15, 6], [6, 16]] N·m/rad (Shadmehr & Mussa-Ivaldi 1994, J "
          f"Neurosci 14:3208, their human arm model) | major {min(majors_h):.0f} - "
          f"{max(majors_h):.0f} N/m, {min(diffs_h):.0f} - {max(diffs_h):.0f} deg off the line |" +
          " |" * (len(levels) - 1) + " |")
    print()
    print("Why sinew's ellipses differ (the model is not tuned to the data):\n")
    print("- **Tendon.** k_i = γ F_active,i / l_opt,i is the short-range stiffness of the fibres "
          "(Cui et al. 2008, γ = 23.4); with sinew's rigid tendon nothing in series softens it. "
          "For arm2_6m γ / l_opt is 202-273 m^-1 of force, against 75 m^-1 for whole muscles in "
          "the six-muscle arm of Selen, Franklin & Wolpert 2009 (J Neurosci 29:12606, Table 1, "
          "c_m): about 3 times stiffer at the same force.")
    print("- **Co-contraction level.** Subjects holding a supported arm still activate their "
          "muscles little (no activation level from the 1985 study is used here); the size "
          "scales about linearly with the level (compare the columns), so which level is "
          "'moderate' sets the size. The levels are reported, not fitted.")
    print("- **Geometry.** The paper's forearm is 0.25 m to the hand point; Selen et al. 2009 use "
          "0.34 m for forearm plus hand. The elbow's share of K_x scales as 1/L^2.")
    print("- **Shape and orientation.** Near-uniform activation makes the shoulder about three "
          "times as stiff as the elbow (K_q column: larger F_max/l_opt and moment arms at the "
          "shoulder). The most compliant hand direction is then the one the elbow alone moves it "
          "in, so the major axis lies near the forearm (within about 6 deg of it at 120 deg elbow "
          "flexion, 70 deg off the shoulder-hand line) and the ellipses are elongated. The human "
          "data come from whatever activation pattern the subjects chose, which sinew does not "
          "know; with shoulder and elbow terms of similar size (last row of the table) the same "
          "geometry puts the major axis on the shoulder-hand line.")
    print("- **What is measured.** The 1985 stiffness is the steady force after a hand "
          "displacement of several millimetres, reflexes included; the short-range stiffness is "
          "the intrinsic response to small stretches.\n")
    force_holding(os.path.join(out, "force_holding"))
    s_path = os.path.join(out, "wholebody_double", "summary.json")
    if os.path.exists(s_path):
        with open(s_path) as f:
            s = json.load(f)
        print("## Whole body: doubled knee and ankle stiffness through the demo squat\n")
        print("`sinew impedance wholebody demo --target knee_flexion_r=2x --target "
              "ankle_dorsiflexion_r=2x` (and the left side), fast path: "
              "`wholebody_double/stiffness.sto` holds target, achieved and least-effort K_jj per "
              "frame.\n")
        print("| frames | target met fraction | max torque residual [N·m] | max internal force [N] "
              "| median time per frame [ms] |")
        print("|---|---|---|---|---|")
        print(f"| {s['frames']} | {s['target_met_fraction']:.3f} | {s['max_torque_residual_Nm']:.2e} | "
              f"{s['max_internal_force_N']:.0f} | {s['time_per_frame_ms_median']:.2f} |")
        print()


def force_holding(out):
    """results/impedance README section: joint stiffness against joint torque while the hand holds
    forces (sinew impedance-force-holding) beside Gomi & Osu 1998 and Franklin & Milner 2003, and
    the parameter sensitivity (scripts/stiffness_sensitivity.py)."""
    import math
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from plot import HUMAN_STIFFNESS
    path = os.path.join(out, "force_holding.json")
    if not os.path.exists(path):
        return
    with open(path) as f:
        d = json.load(f)
    levels = d["levels"]
    base = levels[0]
    assert base["level"] == 0, "the first level is least effort"
    (go_name, go), (fm_name, fm) = HUMAN_STIFFNESS
    conds = base["conditions"]
    ts = [abs(c["torque_Nm"][0]) for c in conds]
    te = [abs(c["torque_Nm"][1]) for c in conds]
    up, down = d["max_torque_Nm"]["positive"], d["max_torque_Nm"]["negative"]
    print("## Joint stiffness against joint torque while the hand holds a force\n")
    print(f"`sinew impedance-force-holding {d['model']}` (output in `force_holding/`): shoulder, "
          f"elbow = {d['pose_deg'][0]:g}, {d['pose_deg'][1]:g} deg (the reference pose, every fibre "
          f"at its optimal length, no passive force), gravity along the joint axes as on a "
          f"planar manipulandum. The hand (forearm end, 0.25 m from the elbow) holds no force and "
          f"then {d['directions']} directions x {len(d['fractions'])} magnitudes, "
          f"{', '.join(f'{100 * x:g}' for x in d['fractions'])} % of the largest force in that "
          f"direction within the MVC-like torques (every muscle pulling a joint one way fully "
          f"active: shoulder {up[0]:.1f} / {down[0]:.1f}, elbow {up[1]:.1f} / {down[1]:.1f} N·m), "
          f"so the limiting joint is at that % of its MVC-like torque: |τ_s| up to {max(ts):.1f}, "
          f"|τ_e| up to {max(te):.1f} N·m ({len(conds)} conditions per level). The muscles hold "
          f"τ = Jᵀ F_h with the activations closest to the level (0: least effort Σ a²); K_q is "
          f"the muscles' joint stiffness at γ = {d['short_range_gamma']}. sinew's regressions are "
          f"least-squares fits of the studies' own forms over those conditions.\n")
    print("![force holding](force_holding/force_holding.png)\n")
    print(f"Human relations read second-hand (other projects' copies of the papers' tables; the "
          f"papers themselves were not seen; `../shared/data/human_stiffness/README.md`): "
          f"{go_name}, means of 4 subjects, force holding without co-contraction; {fm_name}, "
          f"force holding up to 30 % MVC. Their hand positions and link lengths are not known "
          f"here, so the posture is not theirs.\n")

    def sinew_fit_rows(form, coefficients):
        """A table row per co-contraction level: the first `coefficients` (None: all) of each
        stiffness entry's fit in `form` ("own" or "both") and its R²."""
        for lev in levels:
            f = lev["fits"]
            name = "least effort" if lev["level"] == 0 else f"co-contraction {lev['level']:g}"
            print(f"| sinew, {name} | " + " | ".join(
                f"{', '.join(f'{x:.2f}' for x in f[k][form]['coeff'][:coefficients])} | "
                f"{f[k][form]['r_squared']:.2f}" for k in ("ss", "ee", "se")) + " |")

    print("Own-torque form, R_jj = a + b |τ_j| (Gomi & Osu's; R_se against |τ_e|):\n")
    print("| source | R_ss: a, b | R² | R_ee: a, b | R² | R_se: a, b | R² |")
    print("|---|---|---|---|---|---|---|")
    print(f"| Gomi & Osu 1998 | {go['ss'][0]:.2f}, {go['ss'][1]:.2f} | | "
          f"{go['ee'][0]:.2f}, {go['ee'][2]:.2f} | | not available | |")
    sinew_fit_rows("own", 2)
    print()
    print("Both-torques form, R = a + b |τ_s| + c |τ_e| (Franklin & Milner's):\n")
    print("| source | R_ss: a, b, c | R² | R_ee: a, b, c | R² | R_se: a, b, c | R² |")
    print("|---|---|---|---|---|---|---|")
    print(f"| Franklin & Milner 2003 | {', '.join(f'{x:.2f}' for x in fm['ss'])} | | "
          f"{', '.join(f'{x:.2f}' for x in fm['ee'])} | | not available | |")
    sinew_fit_rows("both", None)
    print()

    # the differences, as numbers
    bf = base["fits"]
    b_ss, b_ee = bf["ss"]["own"]["coeff"][1], bf["ee"]["own"]["coeff"][1]
    fb_ss, fc_ee = bf["ss"]["both"]["coeff"][1], bf["ee"]["both"]["coeff"][2]
    k0 = [(lev["level"], lev["conditions"][0]["Kq_Nm_per_rad"]) for lev in levels]

    def level_for(target, e):
        """The co-contraction level whose unloaded K_ee (e = 1) or K_ss (0) is target, by linear
        interpolation between the levels run."""
        pts = [(lv, K[e][e]) for lv, K in k0]
        for (l0, v0), (l1, v1) in zip(pts, pts[1:]):
            if v0 <= target <= v1:
                return l0 + (l1 - l0) * (target - v0) / (v1 - v0)
        return float("nan")

    worse = sum(1 for lev in levels[1:] for c, c0 in zip(lev["conditions"], conds)
                for e in range(2) if c["Kq_Nm_per_rad"][e][e] < c0["Kq_Nm_per_rad"][e][e])
    total = 2 * len(conds) * (len(levels) - 1)
    print("What the numbers say:\n")
    print(f"- **Slopes.** Least effort, own-torque form: shoulder {b_ss:.2f} against Gomi & Osu's "
          f"{go['ss'][1]:.2f} ({b_ss / go['ss'][1]:.2f} times), elbow {b_ee:.2f} against "
          f"{go['ee'][2]:.2f} ({b_ee / go['ee'][2]:.2f} times). Both-torques form: shoulder "
          f"{fb_ss:.2f} against Franklin & Milner's {fm['ss'][1]:.2f} "
          f"({fb_ss / fm['ss'][1]:.2f} times), elbow {fc_ee:.2f} against {fm['ee'][2]:.2f} "
          f"({fc_ee / fm['ee'][2]:.2f} times); cross-joint slopes (R_ss on |τ_e|, R_ee on |τ_s|) "
          f"{bf['ss']['both']['coeff'][2]:.2f} and {bf['ee']['both']['coeff'][1]:.2f} against "
          f"{fm['ss'][2]:.2f} and {fm['ee'][1]:.2f}. The shoulder-to-elbow slope ratio is "
          f"{b_ss / b_ee:.2f} in sinew, {go['ss'][1] / go['ee'][2]:.2f} for Gomi & Osu and "
          f"{fm['ss'][1] / fm['ee'][2]:.2f} for Franklin & Milner: no factor common to all "
          f"muscles (γ) makes sinew match either study at both joints.")
    print(f"- **Intercepts.** At least effort sinew's K_q is exactly proportional to the force "
          f"along each direction (the unloaded arm has no activation and K_q = 0), so the "
          f"intercepts of its fits ({bf['ss']['own']['coeff'][0]:.1f} and "
          f"{bf['ee']['own']['coeff'][0]:.1f} N·m/rad) and R² below 1 come from the direction "
          f"dependence: an elbow torque recruits the bi-articular muscles, whose shoulder moment "
          f"arms the single-joint shoulder muscles then cancel, so R_ss rises with |τ_e| at "
          f"|τ_s| near 0. The humans' intercepts ({go['ss'][0]:.1f} / {go['ee'][0]:.1f} and "
          f"{fm['ss'][0]:.1f} / {fm['ee'][0]:.1f} N·m/rad) are what the unloaded sinew arm has at "
          f"a co-contraction level of {level_for(go['ss'][0], 0):.4f} / "
          f"{level_for(go['ee'][0], 1):.4f} and {level_for(fm['ss'][0], 0):.4f} / "
          f"{level_for(fm['ee'][0], 1):.4f} (shoulder / elbow; linear between the levels run, "
          f"unloaded K_ss, K_ee = " + ", ".join(
              f"{K[0][0]:.1f}, {K[1][1]:.1f} at {lv:g}" for lv, K in k0) + ").")
    print(f"- **Co-contraction** raises the unloaded stiffness and flattens the slopes (the "
          f"activations closest to a level share the torque differently from least effort): in "
          f"{worse} of {total} loaded joint-condition pairs the co-contracted K_jj is below the "
          f"least-effort one.\n")

    spath = os.path.join(out, "sensitivity.json")
    if not os.path.exists(spath):
        return
    with open(spath) as f:
        sens = json.load(f)
    v0 = sens["variants"][0]

    def slopes(v):
        f = v["fits"]
        return (f["ss"]["own"]["coeff"][1], f["ee"]["own"]["coeff"][1],
                f["ss"]["both"]["coeff"][1], f["ee"]["both"]["coeff"][2])

    s0 = slopes(v0)
    targets = (go["ss"][1], go["ee"][2], fm["ss"][1], fm["ee"][2])
    print("### Which parameter sets the slope: sensitivity at least effort\n")
    print("`scripts/stiffness_sensitivity.py` reruns the least-effort sweep on variants of the "
          "model, one change each (geometry variants scale the path points on both sides of the "
          "joint about its centre, which scales that joint's moment arm of every muscle crossing "
          "it exactly; the measured moment arms are in the table). Slopes in N·m/rad per N·m; "
          "'x base' is the ratio to the base model.\n")
    print("| variant | r_s, r_e of the mono-articular flexors [cm] | R_ss slope (own) | x base | "
          "R_ee slope (own) | x base | R_ss intercept (own) | R_ss b (both) | R_ee c (both) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for v in sens["variants"]:
        s_ = slopes(v)
        r = v["muscles"]
        print(f"| {v['name']} | {100 * r[0]['moment_arms_m'][0]:.2f}, "
              f"{100 * r[2]['moment_arms_m'][1]:.2f} | {s_[0]:.2f} | {s_[0] / s0[0]:.2f} | "
              f"{s_[1]:.2f} | {s_[1] / s0[1]:.2f} | {v['fits']['ss']['own']['coeff'][0]:.1f} | "
              f"{s_[2]:.2f} | {s_[3]:.2f} |")
    print()
    # elasticity d ln(slope) / d ln(parameter) per parameter, and the factor that would match
    params = []
    for v in sens["variants"][1:]:
        if v["parameter"] not in params:
            params.append(v["parameter"])
    print("Elasticity e = d ln(slope) / d ln(parameter) (mean over the two factors run) and the "
          "factor on the parameter that would bring each slope to the human value, "
          "(target / base)^(1/e), a log-linear extrapolation from factors 0.5-2 (0.75-1.25 for "
          "moment arms), where |e| >= 0.25 (else '-'):\n")
    print("| parameter | e, R_ss | e, R_ee | factor for Gomi & Osu R_ss "
          f"({targets[0]}) | for Gomi & Osu R_ee ({targets[1]}) | for Franklin & Milner R_ss b "
          f"({targets[2]}) | for Franklin & Milner R_ee c ({targets[3]}) |")
    print("|---|---|---|---|---|---|---|")
    needed = {}
    for p in params:
        vs = [v for v in sens["variants"] if v["parameter"] == p]
        el = [sum(math.log(slopes(v)[k] / s0[k]) / math.log(v["factor"]) for v in vs) / len(vs)
              for k in range(4)]
        fac = []
        for k in range(4):
            fac.append(math.exp(math.log(targets[k] / s0[k]) / el[k]) if abs(el[k]) >= 0.25
                       else None)
        needed[p] = (el, fac)
        print(f"| {p} | {el[0]:+.2f} | {el[1]:+.2f} | " + " | ".join(
            f"{x:.2f}" if x is not None else "-" for x in fac) + " |")
    print()
    el_g, fac_g = needed["gamma"]
    el_s, fac_s = needed["l_opt (shoulder muscles)"]
    el_m, fac_m = needed["shoulder moment arms"]
    lopt = [m["optimal_fiber_length_m"] for m in v0["muscles"]]
    print("So, against each study:\n")
    print(f"- **Gomi & Osu 1998.** The elbow already matches ({s0[1]:.2f} vs {targets[1]:.2f}, "
          f"{100 * (s0[1] / targets[1] - 1):+.0f} %); the shoulder slope is {s0[0] / targets[0]:.2f} "
          f"times theirs. γ (e = {el_g[0]:+.2f} / {el_g[1]:+.2f}) cannot fix one without the "
          f"other: γ x {fac_g[0]:.2f} matches the shoulder and leaves the elbow at "
          f"{s0[1] * fac_g[0] ** el_g[1]:.2f}. What explains the difference is at the shoulder: "
          f"the single-joint shoulder muscles' stiffness per force γ / l_opt (their l_opt x "
          f"{fac_s[0]:.2f}, {100 * lopt[0]:.1f} -> {100 * lopt[0] * fac_s[0]:.0f} cm, e = "
          f"{el_s[0]:+.2f} on R_ss, {el_s[1]:+.2f} on R_ee), or the shoulder moment arms (x "
          f"{fac_m[0]:.2f}, {100 * v0['muscles'][0]['moment_arms_m'][0]:.1f} -> "
          f"{100 * v0['muscles'][0]['moment_arms_m'][0] * fac_m[0]:.1f} cm, e = {el_m[0]:+.2f} "
          f"on R_ss, {el_m[1]:+.2f} on R_ee).")
    # Franklin & Milner: γ to match the elbow, then the shoulder muscles' l_opt for the rest
    g_fm = fac_g[3]
    ss_at = s0[2] * g_fm ** el_g[2]
    lopt_fm = math.exp(math.log(targets[2] / ss_at) / el_s[0])
    bi = next(v for v in sens["variants"] if v["parameter"] == "bi-articular F_max"
              and v["factor"] < 1)
    print(f"- **Franklin & Milner 2003.** Both own-joint slopes are high, by "
          f"{s0[2] / targets[2]:.2f} (shoulder) and {s0[3] / targets[3]:.2f} (elbow). A common "
          f"γ x {fac_g[2]:.2f} (γ = {v0['gamma'] * fac_g[2]:.1f} instead of {v0['gamma']:g}, or "
          f"every l_opt x {1 / fac_g[2]:.2f}) gives R_ss b = {targets[2]:.2f} but R_ee c = "
          f"{s0[3] * fac_g[2] ** el_g[3]:.2f} (theirs {targets[3]:.2f}); γ x {g_fm:.2f} matches "
          f"the elbow and leaves the shoulder at {ss_at:.2f}, which the shoulder muscles' l_opt x "
          f"{lopt_fm:.2f} brings to {targets[2]:.2f}.")
    print(f"- **Both studies** therefore put sinew's excess at the shoulder relative to the elbow: "
          f"the shoulder-to-elbow slope ratio must fall by {s0[0] / s0[1] / (targets[0] / targets[1]):.2f} "
          f"(Gomi & Osu) or {s0[2] / s0[3] / (targets[2] / targets[3]):.2f} (Franklin & Milner), "
          f"and of the parameters varied only the shoulder muscles' γ / l_opt (e = {el_s[0]:+.2f}) "
          f"and the shoulder moment arms (e = {el_m[0]:+.2f}) change R_ss without changing R_ee "
          f"(|e| <= {max(abs(el_s[1]), abs(el_m[1])):.2f} on R_ee); γ, common to all muscles, sets "
          f"the overall level (e = {el_g[0]:+.2f} / {el_g[1]:+.2f}). The model's shoulder flexor "
          f"and extensor have l_opt {100 * lopt[0]:.1f} and {100 * lopt[1]:.1f} cm (the anterior "
          f"deltoid's, and one rounded value for the lumped posterior deltoid, latissimus dorsi "
          f"and teres major, arm2_6m.yaml) and the mono-articular moment arms of Selen et al. "
          f"2009 (5.36 cm); which of the two is off in the real arm these data cannot tell.")
    print(f"- The bi-articular muscles' share sets the R_ss intercept: their F_max x "
          f"{bi['factor']:g} takes it from {v0['fits']['ss']['own']['coeff'][0]:.1f} to "
          f"{bi['fits']['ss']['own']['coeff'][0]:.1f} N·m/rad (and the R_ss slope to "
          f"{slopes(bi)[0]:.2f}). The series tendon, rigid in sinew, is not varied here (it would "
          f"lower every k_i in series, most where the tendon is long).\n")


def optimal_control(out):
    """Static optimisation against optimal control on the walking trial (reproduce-optimal-control)."""
    runs = [("solve_linear", "SO, linear muscle"), ("solve_degroote", "SO, DeGroote rigid"),
            ("solve_degroote_emg", "SO, DeGroote rigid, EMG 10"),
            ("oc_rigid", "OC, rigid tendons"), ("oc_compliant", "OC, compliant tendons"),
            ("oc_hermite_simpson", "OC, compliant, Hermite-Simpson"),
            ("oc_compliant_emg", "OC, compliant, EMG 10")]
    runs = [(d, label) for d, label in runs if os.path.exists(os.path.join(out, d, "summary.json"))]
    summary = {d: json.load(open(os.path.join(out, d, "summary.json"))) for d, _ in runs}
    emg = {d: json.load(open(os.path.join(out, "compare_" + d, "summary.json")))["channels"]
           for d, _ in runs}

    def column(run, name, muscle):
        with open(os.path.join(out, run, name + ".sto")) as f:
            lines = f.read().splitlines()
        i = next(k for k, line in enumerate(lines) if line.strip() == "endheader")
        j = lines[i + 1].split("\t").index(muscle)
        return [float(line.split("\t")[j]) for line in lines[i + 2:] if line.strip()]

    print("# Optimal control against static optimisation: the real walking trial\n")
    print("Regenerate with `scripts/reproduce-optimal-control`. Model: opensim-core's "
          "`subject_walk_armless_18musc.osim`; trial: `results/emg_walking/trial.yaml` (0.83-2.0 s, "
          "IK coordinates at 100 Hz low-passed at 6 Hz, GRF, 8 EMG envelopes on the left leg). "
          "SO = `sinew solve` frame by frame (fast path, reserves on every coordinate, strength 1); "
          "OC = `sinew optimal-control` (DeGrooteFregly2016 muscles, activation dynamics 15/60 ms, "
          "tendons as the .osim states them, 0.01 s mesh, the same reserves at weight 1, w_d = 0.01, "
          "initial guess from SO with the same curves).\n")
    print("## EMG correlation per channel (r / lag ms / on-off agreement)\n")
    print("| channel | muscle | " + " | ".join(label for _, label in runs) + " |")
    print("|---|---|" + "---|" * len(runs))
    first = emg[runs[0][0]]
    for ch in first:
        cells = " | ".join(f"{emg[d][ch]['r']:.2f} / {emg[d][ch]['lag_ms']:.0f} / "
                           f"{emg[d][ch]['onset_agreement']:.2f}" for d, _ in runs)
        print(f"| {ch} | {', '.join(first[ch]['muscles'])} | {cells} |")
    print("| mean r | | " + " | ".join(
        f"{sum(v['r'] for v in emg[d].values()) / len(emg[d]):.2f}" for d, _ in runs) + " |")
    print()
    print("## Solves\n")
    print("| run | status | iterations | solve s | max torque residual N·m | max equilibrium residual "
          "| peak soleus_l N | peak gasmed_l N |")
    print("|---|---|---|---|---|---|---|---|")
    for d, label in runs:
        s = summary[d]
        if d.startswith("oc_"):
            status, it, eq = s["status"], s["iterations"], f"{s['max_equilibrium_residual']:.1e}"
        else:
            status, it, eq = "per frame", s["iterations_median"], "-"
        print(f"| {label} | {status} | {it} | {s['solve_seconds']:.3f} | "
              f"{s['max_torque_residual_Nm']:.1e} | {eq} | {max(column(d, 'forces', 'soleus_l')):.0f} | "
              f"{max(column(d, 'forces', 'gasmed_l')):.0f} |")
    print()
    wb = os.path.join(out, "wholebody", "summary.json")
    if os.path.exists(wb):
        w = json.load(open(wb))
        rss = os.path.join(out, "wholebody", "peak_rss_kb")
        peak = (f", peak resident memory {int(open(rss).read()) / 1024:.0f} MB"
                if os.path.exists(rss) else "")
        cpu = w.get("solve_cpu_seconds", w["solve_seconds"])
        print(f"Wholebody demo ({w['muscles']} muscles, {w['compliant_tendons']} compliant, "
              f"{w['mesh_intervals']} mesh intervals, {w['collocation_points']} points): "
              f"{w['status']} after {w['iterations']} iterations, {cpu:.1f} s of Ipopt CPU "
              f"({cpu / max(1, w['iterations']):.1f} s per iteration, MUMPS's one-off ordering "
              f"included; {w['solve_seconds']:.1f} s wall), setup {w['setup_seconds']:.1f} s"
              f"{peak}, max torque residual {w['max_torque_residual_Nm']:.1e} N·m, max "
              f"equilibrium residual {w['max_equilibrium_residual']:.1e}.")
        if w["status"] == "IterationLimit":
            print(f"The run was stopped at its iteration limit "
                  f"(`SINEW_WHOLEBODY_ITERATIONS`, scripts/reproduce-optimal-control) to measure "
                  f"the cost per iteration: its iterate is no solution, so its tables are not "
                  f"kept.", end="")
            if "oc_compliant" in summary:
                n = summary["oc_compliant"]["iterations"]
                print(f" The walking trial took {n} iterations; as many at this cost would take "
                      f"about {n * cpu / max(1, w['iterations']) / 60:.0f} CPU minutes "
                      f"(results/bench/optimal_control_profile.md).", end="")
            print()
        print()
    mo = os.path.join(out, "oc_opensim", "summary.json")
    if os.path.exists(mo):
        m = json.load(open(mo))
        # the reserves the formulation kept (reserves.sto's columns) and the coordinates left
        # unmatched, both from the run's own output
        with open(os.path.join(out, "oc_opensim", "reserves.sto")) as f:
            lines = f.read().splitlines()
        header = lines[next(k for k, line in enumerate(lines) if line.strip() == "endheader") + 1]
        reserves = header.split("\t")[1:]
        kept = ", ".join(reserves) if reserves else "none"
        unmatched = m["unmatched"]
        if unmatched:
            missing = ", ".join(f"{u['coordinate']} ({u['worst_residual']:.1f})" for u in unmatched)
            verdict = (f"its {m['muscles']} muscles and these reserves cannot make the torques of "
                       f"{len(unmatched)} coordinates, which stay unmatched (worst residual, N·m or "
                       f"N for a translation): {missing}")
        else:
            verdict = f"its {m['muscles']} muscles and these reserves match every coordinate"
        print(f"`--formulation opensim` (MocoInverse's problem: the model's actuators as the only "
              f"reserves, {m['scheme']}, tolerance {m['tolerance']:g}): {m['status']} after "
              f"{m['iterations']} iterations, {m.get('solve_cpu_seconds', m['solve_seconds']):.1f} s "
              f"of Ipopt CPU. Its reserves: {kept}; {verdict}. "
              f"MocoInverse's walking example adds reserves to the model (ModOpAddReserves) first; "
              f"here that is `sinew optimal-control` without `--formulation opensim`.\n")
    print("`solve s` is Ipopt's wall-clock time on the machine that ran the script (for optimal "
          "control the whole-trial NLP, for SO the sum over frames); per-core numbers belong in "
          "results/bench (bench/optimal_control_bench.cpp).\n")
    print("Figures: `oc_*/activations.png` (optimal control against the static-optimisation guess "
          "per muscle), `compare_*/emg_<channel>.png`.")


def main():
    if len(sys.argv) != 3 or sys.argv[1] not in ("arm2", "bench", "emg_walking", "impedance",
                                                  "optimal_control"):
        sys.exit(__doc__)
    {"arm2": arm2, "bench": bench, "emg_walking": emg_walking,
     "impedance": impedance, "optimal_control": optimal_control}[sys.argv[1]](sys.argv[2])


if __name__ == "__main__":
    main()
