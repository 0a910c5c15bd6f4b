<?xml version="1.0"?>
<package format="3">
  <name>std_srvs</name>
  <description>ROS 2's std_srvs services (Empty, Trigger, SetBool), for costbt without a ROS installation: rosbags' stores hold messages only.</description>
</package>
