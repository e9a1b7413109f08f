#!/usr/bin/env python3
"""Compares two result JSON documents key by key (issue 27: a refactor keeps results bit-identical).

Usage: compare_results.py OLD.json NEW.json
       compare_results.py --stores OLD.db NEW.db   (every job's stored result, by job id)
Every leaf must be equal (floats compared exactly, as written); only wall-clock keys differ by
design. Exit 0: identical; 1: prints the first differing keys.
"""
import json
import sqlite3
import sys

WALL_CLOCK = {"wall_time_s", "wall_s", "cpu_s", "cpu_s_per_run", "mean_wall_s"}


def leaves(obj, path=""):
    if isinstance(obj, dict):
        for k, v in obj.items():
            if k in WALL_CLOCK:
                continue
            yield from leaves(v, f"{path}.{k}")
    elif isinstance(obj, list):
        yield f"{path}#len", len(obj)
        for i, v in enumerate(obj):
            yield from leaves(v, f"{path}[{i}]")
    else:
        yield path, obj


def stores(old_db, new_db):
    def load(db):
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as c:
            return {j: json.loads(r) for j, r in c.execute("SELECT job_id, result_json FROM results")}
    old, new = load(old_db), load(new_db)
    differ = 0
    for job in sorted(set(old) | set(new)):
        a = dict(leaves(old.get(job, {})))
        b = dict(leaves(new.get(job, {})))
        if a != b:
            differ += 1
            if differ <= 5:
                keys = [k for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
                print(f"  job {job}: {len(keys)} keys differ, first {keys[:3]}")
    print(f"{len(old)} and {len(new)} stored results, {differ} differ")
    return 1 if differ or set(old) != set(new) else 0


def main():
    if sys.argv[1] == "--stores":
        return stores(sys.argv[2], sys.argv[3])
    old = dict(leaves(json.load(open(sys.argv[1]))))
    new = dict(leaves(json.load(open(sys.argv[2]))))
    diffs = [k for k in sorted(set(old) | set(new)) if old.get(k, "<missing>") != new.get(k, "<missing>")]
    for k in diffs[:10]:
        print(f"  {k}: {old.get(k, '<missing>')!r} -> {new.get(k, '<missing>')!r}")
    print(f"{len(old)} keys, {len(diffs)} differ")
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main())
