"""Prescribed collective blade pitch: constant or a piecewise-linear time series."""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .. import _validate as check


class PitchSchedule(eqx.Module):
    """Collective blade pitch as a function of time, linear between the samples and held
    constant before the first and after the last (rad).

    Attributes:
        times: s, (n,), strictly increasing (n >= 1).
        pitch: rad, (n,), positive towards feather.
    """

    times: Float[Array, " n"]
    pitch: Float[Array, " n"]

    def __init__(self, times, pitch):
        self.times = jnp.atleast_1d(jnp.asarray(times, float))
        self.pitch = jnp.atleast_1d(jnp.asarray(pitch, float))

    def __check_init__(self):
        check.same_shape("PitchSchedule", times=self.times, pitch=self.pitch)
        check.finite("PitchSchedule", "pitch", self.pitch)
        check.finite("PitchSchedule", "times", self.times)
        if self.times.shape[0] > 1:
            check.increasing("PitchSchedule", "times", self.times)

    @classmethod
    def constant(cls, pitch: float) -> PitchSchedule:
        """Fixed pitch (rad)."""
        return cls([0.0], [pitch])

    @classmethod
    def step(cls, t_step: float, before: float, after: float, duration: float = 0.1) -> PitchSchedule:
        """A pitch step (rad) at ``t_step`` (s), applied as a ramp over ``duration`` (s): a
        pitch actuator cannot jump, and an adaptive solver prefers a continuous input."""
        if not duration > 0:
            raise check.InputError(f"PitchSchedule.step: duration must be > 0 s, got {duration!r}")
        return cls([t_step, t_step + duration], [before, after])

    @classmethod
    def from_deg(cls, times, pitch_deg) -> PitchSchedule:
        """From degrees (files, CLI)."""
        return cls(times, np.radians(np.asarray(pitch_deg, float)))

    def __call__(self, t: Float[Array, ""]) -> Float[Array, ""]:
        """Pitch at time ``t`` (s), rad."""
        if self.times.shape[0] == 1:
            return self.pitch[0] + 0.0 * t
        return jnp.interp(t, self.times, self.pitch)
