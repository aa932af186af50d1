"""Numerical building blocks shared by the physics layers: a componentwise bracketed root
finder (:class:`Chandrupatla`) and Rosenbrock-W solvers for ``diffrax`` (:class:`RosenbrockW`)."""

from ._rootfind import Chandrupatla, first_point
from ._rosenbrock import ROS34PW2, AbstractWJacobian, AbstractWOperator, DenseJacobian, RosenbrockTableau, RosenbrockW

__all__ = [
    "Chandrupatla", "first_point",
    "ROS34PW2", "AbstractWJacobian", "AbstractWOperator", "DenseJacobian", "RosenbrockTableau", "RosenbrockW",
]
