//! ROS 2
