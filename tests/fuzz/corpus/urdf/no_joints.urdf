<robot name="r"><link name="a"><visual><geometry><mesh filename="package://nowhere/x.stl"/></geometry></visual></link></robot>
