"""Numerical building blocks shared by the physics layers."""

from .rootfind import Chandrupatla, first_point

__all__ = ["Chandrupatla", "first_point"]
