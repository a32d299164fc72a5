"""Registry entries for the sensor-based baselines the paper compares itself with."""

from __future__ import annotations

from .apf import ApfConfig, ApfPlanner
from .bug import BugConfig, BugPlanner
from .himm import HimmConfig, HimmPlanner
from .reactive import scene_inputs
from .registry import register


def _factory(cls, name):
    def make(si, scene, config):
        obstacles, radius, sensor = scene_inputs(scene)
        return cls(si, config, obstacles, radius, sensor, name=name)

    return make


LOCAL_MINIMA = ("a potential field stalls where attraction and repulsion cancel, e.g. in "
                "front of a wall straight across the line to the goal (basic/wall)")

register("bug2", _factory(BugPlanner, "Bug2"), BugConfig(variant="bug2"),
         "Bug2 (Lumelsky & Stepanov 1987): m-line hit-and-leave", dims=(2,))
register("bug1", _factory(BugPlanner, "Bug1"), BugConfig(variant="bug1"),
         "Bug1 (Lumelsky & Stepanov 1987): circumnavigate, leave at the closest point",
         dims=(2,))
register("bug-sensor", _factory(BugPlanner, "BugSensor"), BugConfig(variant="sensor"),
         "the paper's hit-and-leave (6.1.4): random turn, leave point within sensor range",
         dims=(2,),
         limitation="the paper's variant only leaves within sensor range of the hit point; "
                    "after a random turn toward a side joined to the workspace boundary the "
                    "far side is out of reach")
register("himm", _factory(HimmPlanner, "HIMM-VFH"), HimmConfig(steering="vfh"),
         "HIMM histogram grid + VFH steering (Borenstein & Koren 1991)", dims=(2,),
         limitation="VFH is a local method: it can steer into a dead end (basic/l-robot, "
                    "where the wall it follows meets the workspace boundary)")
register("himm-vff", _factory(HimmPlanner, "HIMM-VFF"), HimmConfig(steering="vff"),
         "HIMM histogram grid + VFF forces (Borenstein & Koren 1989)", dims=(2,),
         limitation="VFF " + LOCAL_MINIMA)
register("apf", _factory(ApfPlanner, "APF"), ApfConfig(),
         "Khatib (1986) artificial potential field on sensed obstacles", dims=(2,),
         limitation="APF: " + LOCAL_MINIMA)
