"""The robot: the Panda built from its DH table, and its kinematics."""
