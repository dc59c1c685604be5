<robot name="tree">
  <link name="root"/>
  <link name="left"/>
  <link name="right"/>
  <joint name="jl" type="fixed"><parent link="root"/><child link="left"/><origin xyz="0 0.1 0"/></joint>
  <joint name="jr" type="revolute"><parent link="root"/><child link="right"/><axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>
</robot>
