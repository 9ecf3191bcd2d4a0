"""ROS 2 interface: PX4 uXRCE-DDS /fmu topics (px4_msgs of the claimed release, XCDR1, mapping)."""
