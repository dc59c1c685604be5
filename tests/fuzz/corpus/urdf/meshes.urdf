<?xml version="1.0"?>
<robot name="m">
  <link name="base"/>
  <link name="l0">
    <collision><geometry><mesh filename="ok.stl"/></geometry></collision>
  </link>
  <joint name="j0" type="revolute"><parent link="base"/><child link="l0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="l1">
    <collision><geometry><mesh filename="ok.obj"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="l2">
    <collision><geometry><mesh filename="ascii.stl"/></geometry></collision>
  </link>
  <joint name="j2" type="revolute"><parent link="base"/><child link="l2"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
