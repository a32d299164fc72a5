"""The harness: runs planners on tasks and keeps what they did.

Holds: the run schema and identity (:mod:`.records`), execution and scoring of one
run (:mod:`.execute`), process isolation (:mod:`.isolation`, its warm children
:mod:`.warm_child`, its long-lived workers :mod:`.workers`), the result store and
its lock (:mod:`.store`), the execution loop for moving obstacles (:mod:`.dynamic`),
path metrics (:mod:`.metrics`), and the stored forms of a sweep (:mod:`.export`: tables,
OMPL logs, provenance).

May import: :mod:`benchmarks.world`, :mod:`baselines` (the registry), :mod:`potplan`,
pandas.  Never imports :mod:`benchmarks.report` or :mod:`benchmarks.cli`.
"""
