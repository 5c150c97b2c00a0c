"""Command-line tools of pac2002_ros (no ROS imports)."""
