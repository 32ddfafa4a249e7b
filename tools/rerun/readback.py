"""Read a locoman `.rrd` back with the official rerun-sdk and print it as JSON, for the studio's
tests (studio/tests/rerun_rrd.rs, studio/tests/watch_session.rs).

Usage: python readback.py FILE.rrd [--summary]

Output: {"recordings": [{"id", "application_id", "name", "entities": [...],
"static": {entity: {column: value}}, "temporal": {entity: {column: [[t, value], ...]}},
"timelines": {entity: [timeline, ...]}}]}
with `t` in seconds on the `plan_time` timeline (`planner_time` for the planner's entities,
`/planner/...`, which the search tree also logs at plan time 0); `timelines` lists, per
temporal entity, the timelines (of `plan_time`, `planner_time`) its rows are on.
`--summary` leaves out the values. Uses `rerun.experimental.RrdReader` of rerun-sdk 0.36.3.
"""

import json
import sys

import pyarrow as pa
import rerun as rr
from rerun.experimental import RrdReader

TIMELINES = ("plan_time", "planner_time")


def plain(v):
    """Arrow scalars / lists as JSON values."""
    if isinstance(v, (list, tuple)):
        return [plain(x) for x in v]
    if isinstance(v, float):
        return v
    return v


def seconds(col):
    """A duration/int timeline column as float seconds."""
    if pa.types.is_duration(col.type):
        col = col.cast(pa.int64())
    return [None if x is None else x / 1e9 for x in col.to_pylist()]


def component_columns(batch):
    out = []
    for i, field in enumerate(batch.schema):
        name = field.name
        if name in TIMELINES or name.startswith("rerun.") or name in ("log_tick", "log_time"):
            continue
        if ":" not in name:
            continue
        out.append((name, batch.column(i)))
    return out


def read(path, summary):
    reader = RrdReader(path)
    result = []
    for entry in reader.recordings():
        store = reader.store(store=entry)
        rec = {
            "id": entry.recording_id,
            "application_id": entry.application_id,
            "name": None,
            "entities": set(),
            "static": {},
            "temporal": {},
            "timelines": {},
        }
        for chunk in store.stream().to_chunks():
            entity = chunk.entity_path
            batch = chunk.to_record_batch()
            cols = component_columns(batch)
            if entity == "/__properties" or entity.startswith("/__properties"):
                for name, col in cols:
                    if name.endswith(":name"):
                        vals = col.to_pylist()
                        if vals and vals[-1]:
                            v = vals[-1]
                            rec["name"] = v[0] if isinstance(v, list) else v
                continue
            rec["entities"].add(entity)
            if summary:
                continue
            if chunk.is_static:
                slot = rec["static"].setdefault(entity, {})
                for name, col in cols:
                    vals = col.to_pylist()
                    if vals:
                        slot[name] = plain(vals[-1])
                continue
            # The planner's entities by planner time (the search tree also sits at plan time 0).
            order = TIMELINES[::-1] if entity.startswith("/planner") else TIMELINES
            timeline = next((t for t in order if t in batch.schema.names), None)
            if timeline is None:
                continue
            on = rec["timelines"].setdefault(entity, set())
            for t in TIMELINES:
                if t in batch.schema.names:
                    col = batch.column(batch.schema.get_field_index(t))
                    if col.null_count < len(col):
                        on.add(t)
            times = seconds(batch.column(batch.schema.get_field_index(timeline)))
            slot = rec["temporal"].setdefault(entity, {})
            for name, col in cols:
                rows = slot.setdefault(name, [])
                for t, v in zip(times, col.to_pylist()):
                    if v is not None:
                        rows.append([t, plain(v)])
        for slot in rec["temporal"].values():
            for rows in slot.values():
                rows.sort(key=lambda r: r[0])
        rec["entities"] = sorted(rec["entities"])
        rec["timelines"] = {e: sorted(t) for e, t in rec["timelines"].items()}
        if summary:
            del rec["static"], rec["temporal"], rec["timelines"]
        result.append(rec)
    return {"rerun_version": rr.__version__, "recordings": result}


def main():
    args = sys.argv[1:]
    summary = "--summary" in args
    paths = [a for a in args if not a.startswith("--")]
    if len(paths) != 1:
        sys.exit(__doc__)
    json.dump(read(paths[0], summary), sys.stdout)


if __name__ == "__main__":
    main()
