"""The scene's ``sensor`` block: the range sensor of reactive planners and the perception
of map-based ones (a part of :mod:`benchmarks.world.scene`, re-exported there)."""

from __future__ import annotations

from dataclasses import dataclass

from potplan.problem import Perception

#: the sonar's misreading rates (fields of :class:`Sensor`, keys of its YAML block)
MISREAD_RATES = ("dropout_rate", "specular_rate", "crosstalk_rate")


@dataclass(frozen=True)
class Sensor:
    """An ultrasonic-like range sensor for reactive planners.

    ``beams`` evenly spaced beams, each a cone of ``beam_width_deg`` reporting the
    nearest obstacle within ``max_range``; Gaussian range noise of ``noise_sigma``; and
    per beam and reading the rates of the sonar's misreadings: no echo
    (``dropout_rate``), a specular reflection reading long (``specular_rate``), a
    crosstalk ghost reading short (``crosstalk_rate``); ``guard``: whether the simulator
    refuses a colliding step (True) or the robot drives on its readings alone (False);
    see :class:`potplan.problem.SensorConfig`.  ``perception``: how map-based planners
    observe moving obstacles in this scene (:class:`potplan.problem.Perception`; None:
    the sweep's ``--perception``), e.g. ``sonar`` to feed potplan's local map through
    this sensor.  ``latency_s``: the age of the lidar perception's scans (0: current).
    """

    beams: int = 16
    max_range: float = 2.0
    beam_width_deg: float = 15.0
    noise_sigma: float = 0.0
    dropout_rate: float = 0.0
    specular_rate: float = 0.0
    crosstalk_rate: float = 0.0
    guard: bool = True
    perception: Perception | None = None
    latency_s: float = 0.0

    def to_dict(self) -> dict:
        out = {
            "beams": self.beams,
            "max_range": self.max_range,
            "beam_width_deg": self.beam_width_deg,
            "noise_sigma": self.noise_sigma,
        }
        for k in MISREAD_RATES:
            if getattr(self, k):
                out[k] = getattr(self, k)
        if not self.guard:
            out["guard"] = False
        if self.perception is not None:
            out["perception"] = self.perception.value
        if self.latency_s:
            out["latency_s"] = self.latency_s
        return out
