<robot name="r"><link name="a"/><link name="b"/>
<joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
inf<joint name="j2" type="fixed"><parent link="b"/><child link="b"/></joint></robot>
