#!/usr/bin/env python3
"""Pinocchio reference values for locoman's dynamics conformance test (model/tests/dynamics_pinocchio.rs).

Usage: pinocchio_dynamics.py INPUT.json OUTPUT.json

INPUT: {"urdf": PATH, "joints": [names in locoman's order], "frames": [names],
        "samples": [{"q": [locoman layout: p(3), quat xyzw(4), one angle per joint],
                     "v": [nv], "a": [nv]}]}
OUTPUT: {"pinocchio_version": str,
         "results": [{"M": [nv*nv row-major], "tau": [nv], "nle": [nv], "g": [nv],
                      "bias": {frame: [6] classical linear then angular acceleration, LWA, a = 0}}]}
Rows and columns are permuted into locoman's velocity order (base 6, then `joints`).
Gravity is Pinocchio's default (0, 0, -9.81). Continuous joints take (cos, sin) in Pinocchio's q.
"""
import json
import sys

import numpy as np
import pinocchio as pin


def main():
    with open(sys.argv[1]) as f:
        inp = json.load(f)
    model = pin.buildModelFromUrdf(inp["urdf"], pin.JointModelFreeFlyer())
    data = model.createData()
    jids = []
    for n in inp["joints"]:
        if not model.existJointName(n):
            raise SystemExit(f"pinocchio has no joint named {n!r}")
        jids.append(model.getJointId(n))
    cols = list(range(6)) + [model.joints[j].idx_v for j in jids]
    if len(cols) != model.nv:
        raise SystemExit(f"nv mismatch: pinocchio {model.nv}, locoman {len(cols)}")
    # Inverse permutation: locoman index -> pinocchio index is `cols`; vectors in locoman order
    # are scattered into pinocchio order with it.
    fids = {}
    for n in inp["frames"]:
        cands = [i for i, fr in enumerate(model.frames) if fr.name == n
                 and fr.type in (pin.FrameType.BODY, pin.FrameType.FIXED_JOINT)]
        if not cands:
            raise SystemExit(f"pinocchio has no body/fixed-joint frame named {n!r}")
        body = [i for i in cands if model.frames[i].type == pin.FrameType.BODY]
        fids[n] = (body or cands)[0]

    def to_pin(x):
        out = np.zeros(model.nv)
        out[cols] = x
        return out

    results = []
    for s in inp["samples"]:
        ql = s["q"]
        q = np.zeros(model.nq)
        q[:7] = ql[:7]
        for k, j in enumerate(jids):
            jm = model.joints[j]
            val = ql[7 + k]
            if jm.nq == 1:
                q[jm.idx_q] = val
            elif jm.nq == 2:
                q[jm.idx_q] = np.cos(val)
                q[jm.idx_q + 1] = np.sin(val)
            else:
                raise SystemExit(f"unexpected joint nq {jm.nq}")
        v = to_pin(np.array(s["v"]))
        a = to_pin(np.array(s["a"]))
        M = pin.crba(model, data, q).copy()
        M = np.triu(M) + np.triu(M, 1).T
        tau = pin.rnea(model, data, q, v, a).copy()
        nle = pin.nonLinearEffects(model, data, q, v).copy()
        g = pin.computeGeneralizedGravity(model, data, q).copy()
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
        pin.updateFramePlacements(model, data)
        bias = {}
        for n, fid in fids.items():
            acc = pin.getFrameClassicalAcceleration(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            bias[n] = list(acc.linear) + list(acc.angular)
        results.append({
            "M": M[np.ix_(cols, cols)].reshape(-1).tolist(),
            "tau": tau[cols].tolist(),
            "nle": nle[cols].tolist(),
            "g": g[cols].tolist(),
            "bias": bias,
        })
    with open(sys.argv[2], "w") as f:
        json.dump({"pinocchio_version": pin.__version__, "results": results}, f)


if __name__ == "__main__":
    main()
