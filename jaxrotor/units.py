"""Unit helpers for the edges of the API (CLI, files, printing).

Inside jaxrotor angles are radians and rotor speeds rad/s; these helpers convert at the
boundaries only.
"""

import math

__all__ = ["RPM_PER_RAD_S", "deg", "rad_s_to_rpm", "rpm_to_rad_s", "to_deg"]

RPM_PER_RAD_S = 30.0 / math.pi
r"""Revolutions per minute in one rad/s: $30/\pi \approx 9.549$."""


def rpm_to_rad_s(rpm):
    """Rotor speed in rpm -> rad/s.

    Args:
        rpm: rotor speed, rpm, any shape.

    Returns:
        The rotor speed in rad/s, same shape.
    """
    return rpm / RPM_PER_RAD_S


def rad_s_to_rpm(omega):
    """Rotor speed in rad/s -> rpm.

    Args:
        omega: rotor speed, rad/s, any shape.

    Returns:
        The rotor speed in rpm, same shape.
    """
    return omega * RPM_PER_RAD_S


def deg(x):
    """Degrees -> radians (read ``deg(15)`` as "15 degrees").

    Args:
        x: angle, deg, any shape.

    Returns:
        The angle in rad, same shape.
    """
    return x * (math.pi / 180.0)


def to_deg(x):
    """Radians -> degrees.

    Args:
        x: angle, rad, any shape.

    Returns:
        The angle in deg, same shape.
    """
    return x * (180.0 / math.pi)
