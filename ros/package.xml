<?xml version="1.0"?>
<!-- The manifest rospack and roslaunch need to find `trussseg`. The project's build makes the
     package without catkin (build/ros/setup.sh puts it on ROS_PACKAGE_PATH); in a catkin workspace
     the node builds against an installed trussseg (catkin.cmake). -->
<package format="2">
  <name>trussseg</name>
  <version>0.1.0</version>
  <description>Segments the bars of lattice structures in LiDAR point clouds (sensor_msgs/PointCloud2).</description>
  <maintainer email="trussseg@example.org">trussseg</maintainer>
  <license>see README.md</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>roslib</depend>
  <depend>sensor_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>rosbag_storage</depend>
</package>
