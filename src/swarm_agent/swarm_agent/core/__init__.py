"""The pure numpy core of the thesis algorithms: no rclpy, no ROS messages."""
