"""cograsp: human-robot cooperative grasping on a simulated Meka humanoid.

An implementation of Chen Nutan, *Human-Robot Cooperative Grasping* (NUS, 2012): skeleton
teleoperation, gesture-activated autonomous grasping of known objects, and IR-based grasp
assistance for unknown objects.
"""

from cograsp.errors import CograspError

__all__ = ["CograspError", "__version__"]
__version__ = "0.1.0"
