<?xml version="1.0"?>
<package format="2">
  <name>drake_nav</name>
  <version>0.1.0</version>
  <description>Robot models of drake_nav (the Turtlebot with a SICK TiM561 lidar).</description>
  <maintainer email="dev@drake-nav.invalid">drake_nav developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
