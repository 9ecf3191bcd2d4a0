"""Transports of the ROS 2 interface (fcu.dds): Cyclone DDS and Zenoh (optional extra ``ros2``)."""
