#!/usr/bin/env python3
"""Pinocchio timings of the work in model/benches/kinematics.rs, through the Python bindings.

Usage: bench_pinocchio.py URDF FRAME1 ... FRAME5
Prints "NAME MEDIAN_NS" per operation (median of 9 repeats of timed loops). Each Pinocchio call
through the bindings adds roughly 0.2-1 us, so these figures overstate Pinocchio's C++ time; the
C++ figures of ../shared/notes/peer-baselines.md are printed beside them by bench-kinematics.sh.
"""
import statistics
import sys
import time

import numpy as np
import pinocchio as pin


def median_ns(f, n=20000, repeats=9):
    for _ in range(2000):
        f()
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            f()
        runs.append((time.perf_counter() - t0) / n * 1e9)
    return statistics.median(runs)


def main():
    urdf, frames = sys.argv[1], sys.argv[2:7]
    model = pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer())
    data = model.createData()
    ee = [model.getFrameId(f) for f in frames]
    np.random.seed(7)
    lo, hi = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    lo[:3], hi[:3] = -1.0, 1.0
    q = pin.randomConfiguration(model, lo, hi)
    v = np.random.uniform(-1, 1, model.nv)
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def fk():
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)

    def jac():
        pin.computeJointJacobians(model, data, q)
        for f in ee:
            pin.getFrameJacobian(model, data, f, lwa)

    def ag():
        pin.ccrba(model, data, q, v)

    def combined():
        fk()
        jac()
        ag()

    for name, f in (("fk_all_frames", fk), ("jacobians_5", jac), ("ag", ag), ("combined", combined)):
        print(f"{name} {median_ns(f):.1f}")


if __name__ == "__main__":
    main()
