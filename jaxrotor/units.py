"""Unit helpers for the edges of the API (CLI, files, printing).

Inside jaxrotor angles are radians and rotor speeds rad/s; these helpers convert at the
boundaries only.
"""

import math

__all__ = ["RPM_PER_RAD_S", "deg", "rad_s_to_rpm", "rpm_to_rad_s", "to_deg"]

RPM_PER_RAD_S = 30.0 / math.pi


def rpm_to_rad_s(rpm):
    """Rotor speed in rpm -> rad/s."""
    return rpm / RPM_PER_RAD_S


def rad_s_to_rpm(omega):
    """Rotor speed in rad/s -> rpm."""
    return omega * RPM_PER_RAD_S


def deg(x):
    """Degrees -> radians (read ``deg(15)`` as "15 degrees")."""
    return x * (math.pi / 180.0)


def to_deg(x):
    """Radians -> degrees."""
    return x * (180.0 / math.pi)
