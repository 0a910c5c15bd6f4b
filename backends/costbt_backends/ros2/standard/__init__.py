"""costbt's copies of standard ROS 2 interface packages that rosbags' type stores lack (std_srvs' services)."""
