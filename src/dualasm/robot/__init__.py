"""Robots: a standard URDF plus a robot config; batched forward kinematics."""

from ._chain import ArmChain as ArmChain
from ._chain import chain_tcp_jacobian as chain_tcp_jacobian
from ._config import ARMS as ARMS
from ._config import ROBOT_DATA as ROBOT_DATA
from ._config import ArmConfig as ArmConfig
from ._config import GripperConfig as GripperConfig
from ._config import RobotConfig as RobotConfig
from ._config import TableConfig as TableConfig
from ._config import builtin_robots as builtin_robots
from ._ik import IkConfig as IkConfig
from ._ik import IkResult as IkResult
from ._ik import solve_ik as solve_ik
from ._kinematics import KinematicTree as KinematicTree
from ._robot import Robot as Robot
from ._urdf import MOUNT_PREFIX as MOUNT_PREFIX
from ._urdf import MOUNT_RGBA as MOUNT_RGBA
from ._urdf import mount_key as mount_key
from ._urdf import resolve_mesh as resolve_mesh
from ._urdf import robot_urdf as robot_urdf
from ._urdf import robot_urdf_with_meshes as robot_urdf_with_meshes
from ._urdf import robot_urdf_xml as robot_urdf_xml
