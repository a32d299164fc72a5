"""A potential field may start its first wave on the filled grid it was given
(``own_template``), sparing a copy; without that it never writes into the caller's grid,
and either way the potentials are the same."""

from __future__ import annotations

import numpy as np
import pytest

from potplan import PotentialField
from potplan.globalmap.grid import GridSpec, neighbourhood
from potplan.globalmap.potentials import OBSTACLE, WaveOrder, new_potential_array


def _template(occupied):
    nb = neighbourhood(8, 2)
    spec = GridSpec((0.0, 0.0), 1.0, occupied.shape, nb.radius)
    template = new_potential_array(spec.padded_shape, spec.pad)
    template[spec.pad:-spec.pad, spec.pad:-spec.pad][occupied] = OBSTACLE
    return spec, template


@pytest.mark.parametrize("order", [WaveOrder.TOWARD, WaveOrder.DISTANCE])
def test_a_field_owning_its_template_waves_on_it_with_the_same_potentials(order):
    occupied = np.random.default_rng(0).random((30, 20)) < 0.2
    occupied[0, 0] = occupied[-1, -1] = False
    spec, template = _template(occupied)
    kept = template.copy()
    borrowed = PotentialField(spec, 8, template, order=order)
    given = kept.copy()
    owner = PotentialField(spec, 8, given, order=order, own_template=True)
    goal, start = spec.flat((29, 19)), spec.flat((0, 0))
    for field in (borrowed, owner):
        field.potentials(goal, until=[start])
    assert np.array_equal(template, kept)  # the borrowed grid is untouched
    assert np.shares_memory(owner.pot, given)  # waved in place
    assert not np.shares_memory(borrowed.pot, template)
    assert np.array_equal(borrowed.distance_grid(), owner.distance_grid(), equal_nan=True)
    first = owner.pot
    owner.potentials(spec.flat((5, 5)), until=[start])  # a new goal: a fresh array
    borrowed.potentials(spec.flat((5, 5)), until=[start])
    assert owner.pot is not first
    assert np.array_equal(borrowed.distance_grid(), owner.distance_grid(), equal_nan=True)
