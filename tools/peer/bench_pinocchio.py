#!/usr/bin/env python3
"""Pinocchio timings of the work in model/benches/kinematics.rs, through the Python bindings.

Usage: bench_pinocchio.py URDF FRAME1 ... FRAME5 [--export FILE]
With --export, also writes the parsed model (joints, lumped inertias, frames), q and v as text
for bench_pinocchio.cpp, which rebuilds the identical model in C++ (the wheel ships no urdfdom
headers, so C++ cannot parse the URDF itself).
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


def row(x):
    return " ".join(repr(float(a)) for a in np.asarray(x).reshape(-1))


def export(model, q, v, path):
    """One line per item; SE3 as rotation (row-major 9) then translation (3)."""
    lines = [f"dims {model.nq} {model.nv}", "q " + row(q), "v " + row(v)]
    for j in range(2, model.njoints):  # 0 universe, 1 the free-flyer root
        jm = model.joints[j]
        axis = [0.0, 0.0, 0.0]
        if hasattr(jm, "axis"):
            axis = list(jm.axis)
        else:
            try:
                axis = list(jm.extract().axis)
            except Exception:
                pass
        M = model.jointPlacements[j]
        lines.append(f"joint {model.names[j]} {jm.shortname()} {model.parents[j]} {row(axis)} "
                     f"{row(M.rotation)} {row(M.translation)}")
    for j in range(1, model.njoints):
        Y = model.inertias[j]
        I = Y.inertia
        sym = [I[0, 0], I[0, 1], I[1, 1], I[0, 2], I[1, 2], I[2, 2]]
        lines.append(f"inertia {j} {float(Y.mass)!r} {row(Y.lever)} {row(sym)}")
    for f in list(model.frames)[1:]:
        M = f.placement
        lines.append(f"frame {f.name} {f.parentJoint} {f.parentFrame} {int(f.type)} {row(M.rotation)} {row(M.translation)}")
    with open(path, "w") as out:
        out.write("\n".join(lines) + "\n")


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
    if "--export" in sys.argv:
        export(model, q, v, sys.argv[sys.argv.index("--export") + 1])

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
