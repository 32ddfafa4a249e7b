#!/usr/bin/env bash
# One segment solve (T = 1.4 s) of ours beside a trot of the same horizon for ANYmal B solved
# by Crocoddyl 3.2.1 (FDDP), in one run so the ratio is measured on the same machine state.
# Usage: tools/bench-segment.sh        (from anywhere; a few minutes)
# Prints criterion's medians for `cargo bench -p locoman-planner --bench segment` and one JSON
# line from tools/peer/crocoddyl_trot.py; see docs/benchmarks.md, "Segment solve".
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
TARGET="${CARGO_TARGET_DIR:-$ROOT/target}"
VENV="$TARGET/peer-venv"
OUT="$TARGET/peer-bench"
mkdir -p "$OUT"

# The versions that install together (shared notes): crocoddyl 3.2.1 is built against 4.0.0.
if ! "$VENV/bin/python" -c "import crocoddyl, pinocchio; assert pinocchio.__version__ == '4.0.0'" 2>/dev/null; then
  [ -x "$VENV/bin/python" ] || python3 -m venv "$VENV"
  "$VENV/bin/pip" install --quiet pin==4.0.0 libpinocchio==4.0.0 crocoddyl==3.2.1 \
    example-robot-data==5.0.0 numpy
fi

echo "running cargo bench -p locoman-planner --bench segment ..." >&2
(cd "$ROOT" && cargo bench -p locoman-planner --bench segment 2>&1 | tee "$OUT/segment.log" |
  grep -E "^(segment|  +time:)|status|iterations" || true)
echo "running the Crocoddyl trot (tools/peer/crocoddyl_trot.py) ..." >&2
"$VENV/bin/python" "$ROOT/tools/peer/crocoddyl_trot.py" --runs 5 | tee "$OUT/crocoddyl.json"
