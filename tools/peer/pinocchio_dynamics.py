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
from pinocchio_common import PeerModel


def main():
    with open(sys.argv[1]) as f:
        inp = json.load(f)
    peer = PeerModel(inp)
    model, data, cols, fids = peer.model, peer.data, peer.cols, peer.fids
    results = []
    for s in inp["samples"]:
        q = peer.q(s["q"])
        v = peer.v(np.array(s["v"]))
        a = peer.v(np.array(s["a"]))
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
