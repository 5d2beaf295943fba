"""The plan for execution (a leaf): ROS 2 ``trajectory_msgs/JointTrajectory`` in a bag (SQLite or
MCAP storage) and CSV."""

from ._csv import write_csv as write_csv
from ._ros2 import TOPICS as TOPICS
from ._ros2 import write_ros2_bag as write_ros2_bag
from ._trajectory import SegmentTrajectory as SegmentTrajectory
from ._trajectory import trajectories as trajectories
