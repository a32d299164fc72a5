"""``benchmark train-ga``: evolve the GA step controller's chromosome (paper 6.1.2) on its
training scenes, deterministically from ``--seed``, and write it where ``ga`` reads it."""

from __future__ import annotations

from pathlib import Path

from ._common import UsageError


def add_parser(sub, name: str) -> None:
    p = sub.add_parser(name, help="evolve the GA controller's chromosome (paper 6.1.2)",
                       description="Evolve the chromosome of the `ga` planner with Goldberg's "
                                   "simple GA on its training scenes (baselines.ga.TRAINING) "
                                   "and write it as a Python module (default: the shipped "
                                   "baselines/ga_genome.py). Every random choice comes from "
                                   "--seed: the same seed gives the same chromosome.")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--population", type=int, default=30)
    p.add_argument("--generations", type=int, default=40)
    p.add_argument("--out", default=None, metavar="FILE",
                   help="module to write (default: the installed baselines/ga_genome.py)")


def run(args) -> int:
    from baselines import ga

    from ..world.problem import scene_problem
    from ..world.scenesets import SceneSource, scenes_root

    if args.population < 3 or args.generations < 1:
        raise UsageError("--population must be >= 3 and --generations >= 1")
    problems = [scene_problem(SceneSource(scenes_root() / key, None, "").load())
                for key in ga.TRAINING]
    genome, fit = ga.evolve(problems, args.seed, args.population, args.generations,
                            log=lambda m: print(m, flush=True))
    out = Path(args.out) if args.out else Path(ga.__file__).with_name("ga_genome.py")
    command = (f"benchmark train-ga --seed {args.seed} --population {args.population} "
               f"--generations {args.generations}")
    out.write_text(ga.genome_module(genome, fit, command), encoding="utf-8")
    print(f"wrote {out}: fitness {fit:.6f}")
    return 0


