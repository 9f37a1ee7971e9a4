"""A tyre's first substep on the grid, and the first after a reset, has length zero.

Truth (README "Timing"): no model time passes in that substep, so the carcass is still
undeflected (report eq. 19-20: kappa' = u / sigma_kappa, tan alpha' = v_alpha / sigma_alpha
with u = v_alpha = 0): the transient slips are exactly zero at the first output, whatever
the input, and a step of any length after it deflects the carcass towards the slip.
"""
import math

from tire_model.tire_grid import TireGrid, sample_from_wheel_state
from tire_model.transient import Tire

MS = 1_000_000


def _sample(t_ns, vy):
    return sample_from_wheel_state(t_ns, (0, 0, 0.30), (0, 0, 0, 1), (15.0, vy, 0.0),
                                   (0, 16.0 / 0.305, 0), 0.3165)


def _grid(params):
    return TireGrid({"w": Tire(params)}, substep_s=0.001)


def test_first_output_is_the_undeflected_tyre(default_params):
    grid = _grid(default_params)
    for k in range(5):
        grid.add_sample("w", _sample(k * MS, vy=1.0))
    grid.advance_to(0)
    o = grid.wheels["w"].output
    assert o is not None and grid.wheels["w"].steps == 1
    assert o.kappa_t == 0.0 and o.alpha_t == 0.0
    assert o.alpha > 0.05 and o.kappa > 0.01            # while the kinematic slips are not 0
    grid.advance_to(1 * MS)
    o = grid.wheels["w"].output
    assert o.alpha_t > 0.0 and o.kappa_t > 0.0           # one substep later: deflected


def test_first_output_after_a_non_finite_reset_is_undeflected(default_params):
    grid = _grid(default_params)
    for k in range(40):
        grid.add_sample("w", _sample(k * MS, vy=1.0))
    grid.advance_to(0)
    grid.advance_to(20 * MS)
    ch = grid.wheels["w"]
    assert ch.output.alpha_t > 0.001
    ch.tire.state.v_alpha = math.nan                     # a state that left the reals
    grid.advance_to(21 * MS)
    assert ch.output is None and ch.model_resets == 1    # reset, nothing published
    grid.advance_to(22 * MS)
    assert ch.output.alpha_t == 0.0 and ch.output.kappa_t == 0.0
    grid.advance_to(23 * MS)
    assert ch.output.alpha_t > 0.0
