"""Reference timing: a trot for ANYmal B solved by Crocoddyl's FDDP.

What users of the field pick today for a fixed-schedule whole-body OCP. Prints one JSON line
with the problem size, iterations and the median wall time of `--runs` solves, so the segment
benchmark (`tools/bench-segment.sh`) can put it beside ours in one run.

Needs `pin==4.0.0 libpinocchio==4.0.0 crocoddyl==3.2.1 example-robot-data==5.0.0`
(versions that install together; see docs/benchmarks.md).
"""

import argparse
import json
import statistics
import time

import crocoddyl
import example_robot_data
import numpy as np
import pinocchio
from crocoddyl.utils.quadruped import SimpleQuadrupedalGaitProblem


def build(steps, step_length, step_height, dt, step_knots, support_knots):
    """A trot of `steps` diagonal steps (first one half length), double support between."""
    anymal = example_robot_data.load("anymal")
    model, data = anymal.model, anymal.model.createData()
    q0 = model.referenceConfigurations["standing"].copy()
    x0 = np.concatenate([q0, np.zeros(model.nv)])
    gait = SimpleQuadrupedalGaitProblem(model, "LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT")
    pinocchio.forwardKinematics(model, data, q0)
    pinocchio.updateFramePlacements(model, data)
    ids = {n: model.getFrameId(n) for n in ("LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT")}
    pos = {n: data.oMf[i].translation.copy() for n, i in ids.items()}
    com = sum(pos.values()) / 4
    com[2] = pinocchio.centerOfMass(model, data, q0)[2].item()
    all_feet = list(ids.values())
    models = [gait.createSwingFootModel(dt, all_feet) for _ in range(support_knots)]
    pairs = [("RF_FOOT", "LH_FOOT"), ("LF_FOOT", "RH_FOOT")]
    for k in range(steps):
        swing = pairs[k % 2]
        support = [ids[n] for n in ids if n not in swing]
        length = 0.5 * step_length if k == 0 else step_length
        models += gait.createFootstepModels(
            com, [pos[n] for n in swing], length, step_height, dt, step_knots,
            support, [ids[n] for n in swing])
        models += [gait.createSwingFootModel(dt, all_feet) for _ in range(support_knots)]
    return x0, crocoddyl.ShootingProblem(x0, models[:-1], models[-1])


def solve_once(problem, x0, max_iter):
    solver = crocoddyl.SolverFDDP(problem)
    xs = [x0] * (problem.T + 1)
    us = problem.quasiStatic([x0] * problem.T)
    start = time.perf_counter()
    solver.solve(xs, us, max_iter, False, 0.1)
    return time.perf_counter() - start, solver.iter, solver.cost


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--max-iter", type=int, default=100)
    ap.add_argument("--steps", type=int, default=5)
    args = ap.parse_args()
    pinocchio.seed(0)
    np.random.seed(0)
    x0, problem = build(args.steps, 0.25, 0.15, 1e-2, 25, 2)
    times, iters, cost = [], 0, 0.0
    for _ in range(args.runs):
        t, iters, cost = solve_once(problem, x0, args.max_iter)
        times.append(t)
    print(json.dumps({
        "peer": f"crocoddyl {crocoddyl.__version__} FDDP, pinocchio {pinocchio.__version__}",
        "robot": "anymal (example-robot-data)",
        "knots": problem.T,
        "horizon_s": round(problem.T * 1e-2, 6),
        "steps": args.steps,
        "iterations": iters,
        "cost": cost,
        "solve_s_median": statistics.median(times),
        "solve_s_min": min(times),
    }))


if __name__ == "__main__":
    main()
