#!/usr/bin/env bash
# Kinematics speed, side by side with Pinocchio 4.0.0 (C++ against the wheel's library, and its
# Python bindings), on ANYmal B + Kinova arm and locobot (18 actuated joints each).
# Usage: tools/bench-kinematics.sh        (from anywhere; takes about two minutes)
# Prints per-operation medians (ns) and the ratio ours / Pinocchio C++; see docs/benchmarks.md.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
TARGET="${CARGO_TARGET_DIR:-$ROOT/target}"
VENV="$TARGET/peer-venv"
OUT="$TARGET/peer-bench"
ERD="$ROOT/../shared/robots/example-robot-data/robots"
mkdir -p "$OUT"

if ! "$VENV/bin/python" -c "import pinocchio; assert pinocchio.__version__ == '4.0.0'" 2>/dev/null; then
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install --quiet pin==4.0.0 libpinocchio==4.0.0 numpy
fi
PREFIX="$("$VENV/bin/python" -c 'import cmeel, sys; print(cmeel.__path__[0] + ".prefix")' 2>/dev/null || true)"
[ -d "$PREFIX/include/eigen3" ] || "$VENV/bin/pip" install --quiet cmeel-eigen==3.4.1
PREFIX="$(ls -d "$VENV"/lib/python3*/site-packages/cmeel.prefix)"
BIN="$OUT/bench_pinocchio"
if [ ! -x "$BIN" ] || [ "$ROOT/tools/peer/bench_pinocchio.cpp" -nt "$BIN" ]; then
  echo "compiling the Pinocchio C++ benchmark..." >&2
  g++ -O3 -DNDEBUG -std=c++17 -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION \
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS \
    -I"$PREFIX/include" -I"$PREFIX/include/eigen3" "$ROOT/tools/peer/bench_pinocchio.cpp" -o "$BIN" \
    -L"$PREFIX/lib" -Wl,-rpath,"$PREFIX/lib" -lpinocchio_default
fi

echo "running the criterion benchmark (cargo bench -p locoman-model --bench kinematics)..." >&2
(cd "$ROOT" && cargo bench -p locoman-model --bench kinematics >"$OUT/criterion.log" 2>&1)

declare -A URDF=(
  [anymal_kinova]="$ERD/anymal_b_simple_description/robots/anymal-kinova.urdf"
  [locobot]="$ROOT/examples/robots/locobot/locobot.urdf"
)
declare -A EE=(
  [anymal_kinova]="LF_FOOT RF_FOOT LH_FOOT RH_FOOT j2s6s200_end_effector"
  [locobot]="LF_FOOT RF_FOOT LH_FOOT RH_FOOT gripper"
)
for robot in anymal_kinova locobot; do
  # shellcheck disable=SC2086
  "$VENV/bin/python" "$ROOT/tools/peer/bench_pinocchio.py" "${URDF[$robot]}" ${EE[$robot]} \
    --export "$OUT/$robot.model" >"$OUT/$robot.python.txt"
  # shellcheck disable=SC2086
  "$BIN" "$OUT/$robot.model" ${EE[$robot]} >"$OUT/$robot.cpp.txt" 2>"$OUT/$robot.cpp.err"
done

python3 - "$TARGET/criterion" "$OUT" <<'PY'
import json, pathlib, sys
crit, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
ops = [("fk_all_frames", "fk_all_frames", "FK + all frame placements"),
       ("jacobians_5_after_fk", "jacobians_5", "5 end-effector Jacobians (LWA)"),
       ("ag_after_fk", "ag", "centroidal momentum matrix A_G"),
       ("combined", "combined", "all three (FK + 5 Jacobians + A_G)")]
def ours(robot, bench):
    est = json.loads((crit / f"kinematics_{robot}" / bench / "new" / "estimates.json").read_text())
    return est["median"]["point_estimate"]
def peer(robot, kind):
    return dict((l.split()[0], float(l.split()[1])) for l in (out / f"{robot}.{kind}.txt").read_text().split("\n") if l.strip())
for robot in ("anymal_kinova", "locobot"):
    cpp, py = peer(robot, "cpp"), peer(robot, "python")
    print(f"\n{robot}: median ns per call")
    print(f"| operation | locoman | Pinocchio C++ | ratio (locoman / C++) | Pinocchio via Python |")
    print("|---|---|---|---|---|")
    for b, p, label in ops:
        o = ours(robot, b)
        print(f"| {label} | {o:.0f} | {cpp[p]:.0f} | {o / cpp[p]:.2f} | {py[p]:.0f} |")
    o = ours(robot, "combined")
    print(f"| all three, Pinocchio with one FK pass fewer (computeJointJacobians + updateFramePlacements + 5 getFrameJacobian + ccrba) | {o:.0f} | {cpp['combined_lean']:.0f} | {o / cpp['combined_lean']:.2f} | |")
    plain, full, der = ours(robot, "combined"), ours(robot, "combined_plus_derivatives"), ours(robot, "derivatives_only")
    print(f"| derivatives (5 d(Jv)/dq, d(A_G v)/dq, d(CoM)/dq), after the plain evaluation | {der:.0f} | | {der / plain:.2f} × plain evaluation | |")
    print(f"| plain evaluation + derivatives | {full:.0f} | | {full / plain:.2f} × plain evaluation | |")
PY
