"""ROS 2 message definitions of the project's own messages (``imitate_msgs/msg/*.msg``)."""

from pathlib import Path

MSG_DIR = Path(__file__).resolve().parent
