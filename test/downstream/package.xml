<?xml version="1.0"?>
<package format="2">
  <name>sparse_nav_downstream</name>
  <version>0.1.0</version>
  <description>
    A tiny downstream package for scripts/install_test.sh: it finds an installed sparse_nav with
    find_package(catkin REQUIRED COMPONENTS sparse_nav) and links its core library.
  </description>
  <maintainer email="sparse-nav@example.org">sparse_nav developers</maintainer>
  <license>GPL-3.0-or-later</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>sparse_nav</depend>
</package>
