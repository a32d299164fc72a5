"""The world model: what a benchmark task is, independent of how it is run.

Holds: the scene model (:mod:`.scene`), its loader and limits (:mod:`.loader`,
:mod:`.limits`), MovingAI import (:mod:`.movingai`), scene sets (:mod:`.scenesets`),
the planner's view of a scene (:mod:`.problem`), the python-fcl collision world
(:mod:`.collision`), the OMPL builder (:mod:`.ompl_setup`), reference lengths
(:mod:`.reference`) and drawing (:mod:`.draw`).

May import: :mod:`potplan` (geometry, the ``Problem``), :mod:`benchmarks.errors`, ompl,
python-fcl, shapely, numpy, PyYAML, matplotlib (drawing only).  Never imports
:mod:`benchmarks.harness`, :mod:`benchmarks.report`, :mod:`benchmarks.cli` or
:mod:`baselines`.
"""
