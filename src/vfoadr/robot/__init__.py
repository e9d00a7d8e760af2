"""The robot face: a ROS 2-compatible controller node, a simulated vehicle node, MCAP logs.

* :mod:`vfoadr.robot.node`: the transport-agnostic controller node (:class:`ControllerNode`);
* :mod:`vfoadr.robot.frames`: ROS ENU/FLU ↔ vfoadr NED/FRD;
* :mod:`vfoadr.robot.dds`: the DDS transport (Cyclone DDS, ROS 2 names, QoS, loopback);
* :mod:`vfoadr.robot.sim_node`: the simulated vehicle of software-in-the-loop runs;
* :mod:`vfoadr.robot.sil`: the two-process software-in-the-loop run and its comparison;
* :mod:`vfoadr.robot.mcap_log`: MCAP logs in ROS 2 encoding.

``cyclonedds``, ``mcap`` and ``mcap-ros2-support`` are the optional extra
``pip install 'vfoadr[robot]'``, imported only where used.
"""

from .frames import Frames
from .node import Command, ControllerNode, Sample
from .sim_node import SimVehicle

__all__ = ["Command", "ControllerNode", "Frames", "Sample", "SimVehicle"]
