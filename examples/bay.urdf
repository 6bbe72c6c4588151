<?xml version="1.0"?>
<!-- a static bay: its collision mesh is concave, so it says concave="yes" (make_examples.py) -->
<robot name="bay">
  <link name="walls">
    <inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
    <visual><geometry><mesh filename="bay_walls.obj"/></geometry></visual>
    <collision concave="yes"><geometry><mesh filename="bay_walls.obj"/></geometry></collision>
  </link>
</robot>
