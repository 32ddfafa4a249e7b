#!/usr/bin/env python3
"""Pinocchio reference values for locoman's kinematics conformance test.

Usage: pinocchio_reference.py INPUT.json OUTPUT.json

INPUT: {"urdf": PATH, "joints": [names in locoman's order], "frames": [names],
        "configs": [[q in locoman's layout: p(3), quat xyzw(4), one angle per joint]]}
OUTPUT: {"mass": m, "pinocchio_version": str,
         "results": [{"frames": {name: {"position": [3], "rotation": [9 row-major],
                                        "jacobian": [6*nv row-major]}},
                      "com": [3], "ag": [6*nv row-major]}]}
Jacobian and A_G columns are permuted into locoman's velocity order (base 6, then `joints`).
Continuous joints take (cos, sin) in Pinocchio's q.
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
    for ql in inp["configs"]:
        q = peer.q(ql)
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        pin.computeJointJacobians(model, data, q)
        frames = {}
        for n, fid in fids.items():
            M = data.oMf[fid]
            J = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:, cols]
            frames[n] = {
                "position": M.translation.tolist(),
                "rotation": M.rotation.reshape(-1).tolist(),
                "jacobian": J.reshape(-1).tolist(),
            }
        com = pin.centerOfMass(model, data, q)
        pin.ccrba(model, data, q, np.zeros(model.nv))
        results.append({"frames": frames, "com": com.tolist(), "ag": data.Ag[:, cols].reshape(-1).tolist()})
    out = {"mass": float(pin.computeTotalMass(model)), "pinocchio_version": pin.__version__, "results": results}
    with open(sys.argv[2], "w") as f:
        json.dump(out, f)


if __name__ == "__main__":
    main()
