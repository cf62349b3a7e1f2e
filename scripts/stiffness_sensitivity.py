#!/usr/bin/python3
"""stiffness_sensitivity.py SINEW MODEL_YAML OUT_JSON: which parameter of the linear muscle model sets
the slope of joint stiffness against joint torque (results/impedance, the human comparison).

Runs `SINEW impedance-force-holding` at least effort on the model and on variants of it, each
changing one thing: the short-range factor gamma (--gamma), the optimal fibre lengths of a group of
muscles (stiffness per force gamma / l_opt), the shoulder or the elbow moment arms of every muscle
crossing that joint (the path points on either side of the joint scaled about its centre, which
scales the distance of that straight segment from the joint, hence the moment arm, exactly), or
the bi-articular muscles' maximum forces. Writes the fits of every variant, with the moment arms
it really has, to OUT_JSON. Geometry variants hold the passive springs slack (rest length + 1 m):
the base model's passive force is zero at the pose, so only the named parameter changes there.
"""
import copy
import json
import os
import subprocess
import sys
import tempfile

import yaml

GAMMA = 23.4
ELBOW = (0.0, -0.280, 0.0)  # the elbow's centre in the upper arm (arm2_6m)


def crosses(muscle):
    segs = [p["segment"] for p in muscle["path"]]
    return ("thorax" in segs and "upper_arm" in segs, "forearm" in segs and "upper_arm" in segs)


def group(muscle):
    s, e = crosses(muscle)
    return "biarticular" if s and e else "shoulder" if s else "elbow"


def scale_about(p, centre, s):
    return [c + s * (x - c) for x, c in zip(p, centre)]


def scale_moment_arms(model, joint, s):
    """Scales the shoulder ('shoulder') or elbow ('elbow') moment arms of every muscle by s."""
    for m in model["muscles"]:
        path = m["path"]
        for k in range(len(path) - 1):
            a, b = path[k], path[k + 1]
            pair = (a["segment"], b["segment"])
            if joint == "shoulder" and pair == ("thorax", "upper_arm"):
                a["position"] = scale_about(a["position"], (0, 0, 0), s)
                b["position"] = scale_about(b["position"], (0, 0, 0), s)
            if joint == "elbow" and pair == ("upper_arm", "forearm"):
                a["position"] = scale_about(a["position"], ELBOW, s)
                b["position"] = scale_about(b["position"], (0, 0, 0), s)
        m["passive_rest_length"] = m["passive_rest_length"] + 1.0


def scale_field(model, field, groups, s):
    for m in model["muscles"]:
        if group(m) in groups:
            m[field] = m[field] * s


def variants(base):
    """(name, parameter, factor, model dict, gamma) per variant."""
    out = [("base model", "none", 1.0, base, GAMMA)]
    for f in (0.5, 2.0):
        out.append((f"gamma x{f:g}", "gamma", f, base, GAMMA * f))
    for groups, label in ((("shoulder", "elbow", "biarticular"), "all muscles"),
                          (("shoulder",), "shoulder muscles"), (("elbow",), "elbow muscles"),
                          (("biarticular",), "bi-articular muscles")):
        for f in (0.5, 2.0):
            m = copy.deepcopy(base)
            scale_field(m, "optimal_fiber_length", groups, f)
            out.append((f"l_opt x{f:g}, {label}", f"l_opt ({label})", f, m, GAMMA))
    for joint in ("shoulder", "elbow"):
        for f in (0.75, 1.25):
            m = copy.deepcopy(base)
            scale_moment_arms(m, joint, f)
            out.append((f"{joint} moment arms x{f:g}", f"{joint} moment arms", f, m, GAMMA))
    for f in (0.25, 2.0):
        m = copy.deepcopy(base)
        scale_field(m, "max_isometric_force", ("biarticular",), f)
        out.append((f"bi-articular F_max x{f:g}", "bi-articular F_max", f, m, GAMMA))
    return out


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    sinew, model_path, out_json = sys.argv[1:]
    with open(model_path) as f:
        base = yaml.safe_load(f)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n, (name, parameter, factor, model, gamma) in enumerate(variants(base)):
            path = os.path.join(tmp, f"variant_{n}.yaml")
            with open(path, "w") as f:
                yaml.safe_dump(model, f, sort_keys=False)
            out = os.path.join(tmp, f"out_{n}")
            subprocess.run([sinew, "impedance-force-holding", path, "--activation", "0",
                            "--gamma", str(gamma), "--out", out], check=True,
                           stdout=subprocess.DEVNULL)
            with open(os.path.join(out, "force_holding.json")) as f:
                d = json.load(f)
            passive = max(abs(m["passive_force_N"]) for m in d["muscles"])
            if passive != 0.0:
                sys.exit(f"stiffness_sensitivity: variant '{name}' has a passive force of "
                         f"{passive} N at the pose; the study assumes none")
            rows.append({"name": name, "parameter": parameter, "factor": factor,
                         "gamma": gamma, "muscles": d["muscles"],
                         "max_torque_Nm": d["max_torque_Nm"],
                         "fits": d["levels"][0]["fits"]})
    with open(out_json, "w") as f:
        json.dump({"model": base["name"], "pose_deg": d["pose_deg"], "variants": rows}, f,
                  indent=1)


if __name__ == "__main__":
    main()
