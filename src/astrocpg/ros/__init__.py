"""The ROS 1 interface: the CPG node, the simulator node, launch, timing, the real-time factor.

Importing this package does not import rospy; the nodes do when they start.
"""
