"""V-RVO and ORCA multi-agent collision avoidance (the vrvo Rust workspace, from Python).

- :class:`World`: a simulated world (agents, obstacles, metrics), with numpy arrays.
- :class:`VRvo`, :class:`Orca`, :class:`Bvc`: one agent's planner, for a simulator of your own.
- :mod:`vrvo.rvo2`: Python-RVO2's ``PyRVOSimulator``; change ``import rvo2`` to
  ``import vrvo.rvo2 as rvo2``.

Units: metres, seconds, m/s, m/s².
"""

from ._vrvo import Bvc, Orca, VRvo, World, __version__, crowd

__all__ = ["World", "VRvo", "Orca", "Bvc", "crowd", "__version__"]
