"""What a newcomer's first sweep must show (run by .ci/run after the Quickstart's sweep).

1. No run of a built-in planner on a shipped scene ended as ``timeout`` or ``crash``: a
   budget or a crash, not the planner's own rule, would then decide its result, and a
   slower machine would decide differently.
2. Every claim is judged, on the paper's method and on our extension: "not tested"
   (runs missing) and "limit-bound" (a budget too tight) are failures; "insufficient
   evidence" is the quick preset's honest answer where its runs are too few.

Prints what it found; exit 1 on a failure.
"""

from __future__ import annotations

import sys
from collections import Counter
from pathlib import Path


def main(folder: str) -> int:
    from baselines import registry
    from benchmarks.report.analysis import judge_claims, load

    records, _ = load(Path(folder))
    builtin = [r for r in records if registry.is_builtin(registry.canonical(r.planner))]
    bad = [r for r in builtin if r.status.value in ("timeout", "crash")]
    print(f"{len(records)} runs, {len(builtin)} of built-in planners; statuses: "
          + ", ".join(f"{k} {v}" for k, v in sorted(Counter(r.status.value
                                                            for r in records).items())))
    for r in bad:
        print(f"FAIL {r.status.value}: {r.planner} on {r.scene_key or r.scene}: {r.message}")
    failed = bool(bad)
    for c in judge_claims(records):
        for who, verdict in (("paper's method", c.verdict),
                             ("our extension", c.ours.verdict if c.ours else "not tested")):
            undecided = verdict == "not tested" or verdict.startswith("limit-bound")
            failed |= undecided
            print(f"{'FAIL' if undecided else 'ok  '} {c.section:16s} {who}: {verdict}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "results"))
