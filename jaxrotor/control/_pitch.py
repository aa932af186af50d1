"""Prescribed collective blade pitch: constant or a piecewise-linear time series, with an
optional fixed offset per blade (a pitch misalignment: an aerodynamic imbalance)."""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .. import _validate as check

MAX_PITCH_OFFSET_DEG = 30.0
r"""The largest pitch misalignment of one blade, deg.

Pitch misalignments of practical interest (blade mounting, encoder calibration) are a few
degrees; 30 deg is far beyond them yet keeps each blade at angles of attack where the polars
and the steady BEM are used at ordinary collective pitch. A larger offset is a
pitch-actuator runaway (90 deg: a feathered blade), a different fault this parameter is not
meant for.
"""


def _check_offset(owner: str, name: str, offset) -> None:
    check.finite(owner, name, offset)
    if check.is_concrete(offset):
        deg = np.degrees(np.asarray(offset, float))
        bad = np.abs(deg) > MAX_PITCH_OFFSET_DEG
        if bad.any():
            i = int(np.flatnonzero(np.ravel(bad))[0])
            raise check.InputError(f"{owner}.{name}: must lie in [-{MAX_PITCH_OFFSET_DEG:g}, "
                                   f"{MAX_PITCH_OFFSET_DEG:g}] deg, got {np.ravel(deg)[i]:g} deg at index {i}")


class PitchSchedule(eqx.Module):
    r"""Collective blade pitch as a function of time.

    Linear between the samples and held constant before the first and after the last.
    Blade $j$ is at ``pitch(t) + blade_offset[j]`` (:meth:`blade_pitch`).

    Attributes:
        times: sample times, s, shape (n,), strictly increasing ($n \ge 1$).
        pitch: pitch at the samples, rad, shape (n,), positive towards feather.
        blade_offset: fixed pitch offset of each blade, rad, shape (B,), in
            $\pm$ :data:`MAX_PITCH_OFFSET_DEG`; ``None`` (default): no offset (the blades
            share the collective pitch, a scalar, exactly as without this field). An array
            leaf: results are differentiable in it (zeros: an intact rotor, for fitting
            every blade's misalignment at once).

    Raises:
        InputError: non-finite samples, times not increasing, or an offset that is not
            finite, not 1-D or larger than 30 deg.
    """

    times: Float[Array, " n"]
    pitch: Float[Array, " n"]
    blade_offset: Float[Array, " B"] | None = None

    def __init__(self, times, pitch, blade_offset=None):
        self.times = jnp.atleast_1d(jnp.asarray(times, float))
        self.pitch = jnp.atleast_1d(jnp.asarray(pitch, float))
        self.blade_offset = None if blade_offset is None else jnp.asarray(blade_offset, float)

    def __check_init__(self):
        check.same_shape("PitchSchedule", times=self.times, pitch=self.pitch)
        check.finite("PitchSchedule", "pitch", self.pitch)
        check.finite("PitchSchedule", "times", self.times)
        if self.times.shape[0] > 1:
            check.increasing("PitchSchedule", "times", self.times)
        if self.blade_offset is not None:
            if self.blade_offset.ndim != 1:
                raise check.InputError(f"PitchSchedule.blade_offset: one value per blade, shape (B,), got shape "
                                       f"{self.blade_offset.shape}")
            _check_offset("PitchSchedule", "blade_offset", self.blade_offset)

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

    def blade_pitch(self, t: Float[Array, ""]):
        """The pitch of every blade at a time.

        Args:
            t: time, s, scalar.

        Returns:
            The collective pitch, rad, a scalar, without ``blade_offset``; else
            ``pitch(t) + blade_offset``, rad, shape (B,).
        """
        theta = self(t)
        return theta if self.blade_offset is None else theta + self.blade_offset

    def with_blade_offset(self, blade_offset) -> PitchSchedule:
        """The same schedule with other blade offsets.

        Args:
            blade_offset: rad, shape (B,), or ``None``.

        Returns:
            The :class:`PitchSchedule`.
        """
        return PitchSchedule(self.times, self.pitch, blade_offset)


class PitchOffset(eqx.Module):
    r"""A pitch misalignment of one blade (or one per blade), as a fault: blade $j$ at the
    collective pitch plus ``offset`` (an aerodynamic imbalance).

    Given among the faults of :func:`jaxrotor.system.build_system`, it is added to the
    system's :attr:`PitchSchedule.blade_offset` (:func:`with_pitch_offsets`).

    Attributes:
        blade: the blade, 0-based (static); ``None``: every blade, ``offset`` of shape (B,).
        offset: rad, positive towards feather, in $\pm$ :data:`MAX_PITCH_OFFSET_DEG`;
            scalar, or shape (B,) with ``blade=None``.

    Raises:
        InputError: a non-finite offset or one larger than 30 deg; a non-scalar offset for
            one blade, or a non-1-D one with ``blade=None``.
    """

    blade: int | None = eqx.field(static=True)
    offset: Float[Array, "..."]

    def __init__(self, blade, offset):
        self.blade = None if blade is None else int(blade)
        self.offset = jnp.asarray(offset, float)

    def __check_init__(self):
        if (self.blade is None) != (self.offset.ndim == 1) or self.offset.ndim > 1:
            raise check.InputError(f"PitchOffset.offset: a scalar for one blade, shape (B,) with blade=None, got "
                                   f"shape {self.offset.shape} for blade={self.blade!r}")
        _check_offset("PitchOffset", "offset", self.offset)


def with_pitch_offsets(schedule: PitchSchedule, offsets, n_blades: int) -> PitchSchedule:
    """A schedule with some pitch offsets added to its blade offsets.

    Args:
        schedule: the pitch schedule.
        offsets: :class:`PitchOffset` faults (other objects are ignored).
        n_blades: B.

    Returns:
        ``schedule`` itself without a :class:`PitchOffset`, else the schedule with
        ``blade_offset`` of shape (B,) (the sum of its own and the faults').

    Raises:
        InputError: an offset on a blade that does not exist, or with ``blade=None`` another
            number of values than blades.
    """
    offsets = [f for f in offsets if isinstance(f, PitchOffset)]
    if not offsets:
        return schedule
    total = jnp.zeros((n_blades,)) if schedule.blade_offset is None else schedule.blade_offset
    if total.shape != (n_blades,):
        raise check.InputError(f"PitchSchedule.blade_offset: one value per blade, shape ({n_blades},), got "
                               f"{total.shape}")
    for f in offsets:
        if f.blade is None:
            if f.offset.shape != (n_blades,):
                raise check.InputError(f"PitchOffset.offset: one value per blade, shape ({n_blades},), got "
                                       f"{f.offset.shape}")
            total = total + f.offset
        else:
            if not 0 <= f.blade < n_blades:
                raise check.InputError(f"PitchOffset.blade: blade index {f.blade} outside 0..{n_blades - 1}")
            total = total.at[f.blade].add(f.offset)
    return schedule.with_blade_offset(total)
