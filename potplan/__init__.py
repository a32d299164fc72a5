"""potplan: the potential-field + A* planner of Gupta & Jaiswal (IJCA 70(5), 2013).

The planner itself arrives with its own issue; this package currently holds the
geometry shared by the planner and the benchmark harness (:mod:`potplan.geometry`).
"""

__version__ = "0.1.0"
