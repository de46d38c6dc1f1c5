# A stamped scalar, e.g. the grasp aperture in metres (/demo/aperture) or the gripper closure (/sim/gripper).
std_msgs/Header header
float64 value
