"""`tograsp bench tog --study` output (candidates.jsonl), as analysis/rank_rules.py,
diagnose_study.py and contact_probe.py read it."""
import collections
import json
import sys


def read_views(path):
    """{(source, category, task, object, view): [candidate, ...]} in the file's order; exits with
    one line naming the file for a missing, malformed or empty one."""
    views = collections.defaultdict(list)
    try:
        with open(path) as f:
            for line in f:
                c = json.loads(line)
                views[(c["source"], c["category"], c["task"], c["object"], c["view"])].append(c)
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"{path}: expected candidates.jsonl of bench tog --study ({e})")
    if not views:
        sys.exit(f"{path}: expected candidates, found none")
    return views


def headline(views, min_oracle):
    """The (source, category, task) whose sample holds an on-task candidate in at least
    `min_oracle` of their views."""
    held = collections.defaultdict(list)
    for key, cs in views.items():
        held[key[:3]].append(any(c["on_task"] and c["held"] for c in cs))
    return {t for t, h in held.items() if sum(h) >= min_oracle * len(h)}
