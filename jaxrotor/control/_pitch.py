"""Prescribed collective blade pitch: constant or a piecewise-linear time series."""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .. import _validate as check


class PitchSchedule(eqx.Module):
    r"""Collective blade pitch as a function of time.

    Linear between the samples and held constant before the first and after the last.

    Attributes:
        times: sample times, s, shape (n,), strictly increasing ($n \ge 1$).
        pitch: pitch at the samples, rad, shape (n,), positive towards feather.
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
        """A fixed pitch.

        Args:
            pitch: rad.

        Returns:
            The schedule (one sample at $t = 0$).
        """
        return cls([0.0], [pitch])

    @classmethod
    def step(cls, t_step: float, before: float, after: float, duration: float = 0.1) -> PitchSchedule:
        """A pitch step, applied as a ramp: a pitch actuator cannot jump, and an adaptive
        solver prefers a continuous input.

        Args:
            t_step: start of the ramp, s.
            before: pitch before the step, rad.
            after: pitch after the step, rad.
            duration: length of the ramp, s, > 0.

        Returns:
            The schedule: ``before`` until ``t_step``, ``after`` from
            ``t_step + duration``.

        Raises:
            InputError: ``duration`` is not positive.
        """
        if not duration > 0:
            raise check.InputError(f"PitchSchedule.step: duration must be > 0 s, got {duration!r}")
        return cls([t_step, t_step + duration], [before, after])

    @classmethod
    def from_deg(cls, times, pitch_deg) -> PitchSchedule:
        """A schedule from degrees (files, CLI).

        Args:
            times: sample times, s, shape (n,).
            pitch_deg: pitch at the samples, deg, shape (n,).

        Returns:
            The schedule (rad).
        """
        return cls(times, np.radians(np.asarray(pitch_deg, float)))

    def __call__(self, t: Float[Array, ""]) -> Float[Array, ""]:
        """The pitch at a time.

        Args:
            t: time, s, scalar.

        Returns:
            The pitch, rad.
        """
        if self.times.shape[0] == 1:
            return self.pitch[0] + 0.0 * t
        return jnp.interp(t, self.times, self.pitch)
