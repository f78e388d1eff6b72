<?xml version="1.0"?>
<package format="2">
  <name>e2dc_downstream_test</name>
  <version>0.1.0</version>
  <description>A package outside e2dc that links e2dc_core and adds a task to its registry
    (scripts/install_space_test.sh).</description>
  <maintainer email="e2dc@example.org">e2dc developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>e2dc</depend>
</package>
