"""``benchmark replay RUN_ID``: re-run one stored run alone and compare its path."""

from __future__ import annotations

import math

from baselines import registry

from ..errors import UsageError
from ..harness.folder import check_plugins, plugins_of, read_meta
from ..harness.records import RunSpec
from ..harness.store import ResultStore
from ._common import load_plugins, output_path, plugin_argument, read_plugins


def add_parser(sub, name: str) -> None:
    p = sub.add_parser(name, help="re-run one stored run and compare its path",
                       description="Re-run one run of a stored sweep in its own worker with "
                                   "the same seed and limits, and compare the new path with "
                                   "the stored one (same length to 1e-9 for planners that "
                                   "repeat under a seed). Exit 0 if reproduced, 1 if not. "
                                   "No code named by the folder is run: a run of a plugin's "
                                   "planner needs that plugin given with --plugin (its "
                                   "content must be the one the sweep recorded).")
    p.add_argument("run_id", help="a run id from DIR/runs.jsonl (or DIR/runs.csv)")
    p.add_argument("--out", default="results", metavar="DIR",
                   help="results folder of the sweep (default ./results)")
    p.add_argument("--animate", default=None, metavar="FILE.gif",
                   help="for a run of a scene with moving obstacles: write an animation of "
                        "the replayed drive, one frame per control cycle (default: none)")
    plugin_argument(p, checked=True)


def run(args) -> int:
    from pathlib import Path

    from ..harness.isolation import run_many  # the planners and kernels: only to re-run

    meta = read_meta(args.out)  # data only: the plugins it names are not imported
    recorded = plugins_of(meta)
    given = read_plugins(args.plugin)
    check_plugins(given, recorded, args.plugin_changed_ok, str(Path(args.out) / "meta.json"))
    load_plugins(given)
    store = ResultStore(f"{args.out}/runs.jsonl")
    old = next((r for r in store.iter_records(only={args.run_id})), None)
    if old is None:
        ids = [r.run_id for r in store.iter_records(lite=True)]
        import difflib

        close = difflib.get_close_matches(args.run_id, ids, n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        faults = [u for u in store.unused if u.kind != "duplicate"]
        skipped = f"; {len(faults)} stored line(s) not usable (first: {faults[0]})" \
            if faults else ""
        raise UsageError(f"no run '{args.run_id}' in {store.path}{hint}{skipped}")
    _check_registered(old.planner, recorded)
    out = output_path(args.animate) if args.animate else None
    if out is not None and not old.dynamic:
        raise UsageError(f"--animate: run {old.run_id} is not a run among moving obstacles")
    spec = RunSpec.of_record(old, meta.get("perception", "sensor"))
    new = run_many([spec])[0]
    same_status = new.status == old.status
    both = math.isfinite(old.length_m) and math.isfinite(new.length_m)
    same_length = both and abs(new.length_m - old.length_m) <= 1e-9
    same_path = _same_path(old.path, new.path)
    print(f"run        {old.run_id}  ({old.planner} on {old.scene}, seed {old.seed})")
    print(f"stored     {old.status.value}  length {old.length_m:.9f}  time {old.time_s:.4f} s")
    print(f"replayed   {new.status.value}  length {new.length_m:.9f}  time {new.time_s:.4f} s")
    if out is not None:
        _animate(new, out)
    deterministic = registry.get(old.planner).deterministic
    if same_status and (same_length or not both) and same_path:
        print("reproduced: same status and path length" +
              (", the same path state by state" if old.path else ""))
        return 0
    what = [w for w, same in (("status", same_status), ("path length", same_length or not both),
                              ("path", same_path)) if not same]
    note = "" if deterministic else f" ({old.planner} repeats only up to timing)"
    print(f"NOT reproduced: the {', the '.join(what)} differ{'s' if len(what) == 1 else ''}"
          f"{note}")
    return 1


def _check_registered(planner: str, recorded: list) -> None:
    """Refuse (one line) to replay a run whose planner no loaded code registers, naming
    the plugins the sweep used: they are never loaded from the folder's word."""
    try:
        registry.get(planner)
    except registry.RegistryError:
        used = ", ".join(map(str, recorded))
        ask = (f"the sweep used the plugin(s) {used}: give the one that registers it with "
               "--plugin FILE" if recorded else "the sweep recorded no plugin")
        raise UsageError(f"planner '{planner}' is not registered here; {ask}") from None


def _same_path(old, new, tol: float = 1e-9) -> bool:
    """The stored path and the replayed one are the same states, in order, to ``tol``
    per coordinate (a record stored without its path, e.g. a failed run, matches any)."""
    if not old:
        return True
    return len(old) == len(new) and all(
        len(a) == len(b) and all(abs(x - y) <= tol for x, y in zip(a, b))
        for a, b in zip(old, new))


def _animate(rec, out) -> None:
    from ..world.animate import Drive, animate_run
    from ..world.scenesets import SceneSource

    scene = SceneSource.from_id(rec.scene).load()
    drive = Drive(f"{rec.planner} ({rec.status.value})", rec.cycle_positions,
                  rec.collision_cycles, rec.cycle_plans, rec.subgoals, rec.agent_positions)
    n = animate_run(scene, drive, rec.control_period_s, out)
    print(f"wrote      {out} ({n} frames)")
