"""ROS 2 adapters: thin nodes that translate messages and parameters to the mechanics."""
