"""Python-RVO2's API over vrvo: ``import vrvo.rvo2 as rvo2`` and a Python-RVO2 script runs as is.

``PyRVOSimulator`` takes Python-RVO2's method names and argument orders. With the default
``planner="orca"`` its velocities are RVO2's (conformant within 1e-5 m on RVO2's reference
trajectories); ``planner="vrvo"`` plans with V-RVO towards
``position + prefVelocity * timeHorizon`` at no more than ``|prefVelocity|``.
``set_default_planner("vrvo")`` makes that the planner of simulators made without ``planner=``
(a script that makes them with positional arguments only switches without a change).
"""

from ._vrvo import PyRVOSimulator, default_planner, set_default_planner

__all__ = ["PyRVOSimulator", "default_planner", "set_default_planner"]
