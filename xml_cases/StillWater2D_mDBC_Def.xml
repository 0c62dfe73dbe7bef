<?xml version="1.0" encoding="UTF-8" ?>
<!-- Still water in a 2D basin with mDBC walls (Boundary=2, SlipMode=1): the basin of
     StillWater2D_Def.xml (30 m x 15 m of water in a 30 m wide tank) laid out as DualSPHysics's
     mDBC examples are: the lattice offset by dp/2 (pointref), the wall surfaces at x = 0, 30
     and z = 0 drawn as shapes for the normals (GeometryForNormals, as in the official
     vresolution/01_DamBreak2D), the wall particles in five layers outside them
     (0.5 ... 4.5 dp), the fluid filling the tank from dp/2 off each wall. Expected: p = rho0 g
     (H - z) in the fluid and, extrapolated by mDBC, in the wall particles. -->
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="-9.81" units_comment="m/s^2" />
            <rhop0 value="1000" units_comment="kg/m^3" />
            <rhopgradient value="2" comment="water column" />
            <hswl value="0" auto="true" />
            <gamma value="7" />
            <speedsystem value="0" auto="true" />
            <coefsound value="10" />
            <speedsound value="0" auto="true" />
            <coefh value="1.0" />
            <cflnumber value="0.2" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="9" />
        <geometry>
            <definition dp="0.25" units_comment="metres (m)">
                <pointref x="#Dp/2" y="0" z="#Dp/2" />
                <pointmin x="-3" y="0" z="-3" />
                <pointmax x="33" y="0" z="18" />
            </definition>
            <commands>
                <list name="GeometryForNormals">
                    <setactive drawpoints="0" drawshapes="1" />
                    <setshapemode>actual | bound</setshapemode>
                    <setnormalinvert invert="true" />
                    <setmkbound mk="0" />
                    <drawbox>
                        <boxfill>bottom | left | right</boxfill>
                        <point x="0" y="-1" z="0" />
                        <size x="30" y="2" z="16" />
                    </drawbox>
                    <shapeout file="hdp" />
                    <resetdraw />
                </list>
                <mainlist>
                    <runlist name="GeometryForNormals" />
                    <setdrawmode mode="full" />
                    <setmkfluid mk="0" />
                    <drawbox comment="the top lattice row at 15 - dp/2: the free surface at z = 15">
                        <boxfill>solid</boxfill>
                        <point x="0" y="-1" z="0" />
                        <size x="30" y="2" z="#15-Dp/2" />
                    </drawbox>
                    <setmkbound mk="0" />
                    <drawbox>
                        <boxfill>bottom | left | right</boxfill>
                        <point x="0" y="-1" z="0" />
                        <size x="30" y="2" z="16" />
                        <layers vdp="0.5,1.5,2.5,3.5,4.5" />
                    </drawbox>
                </mainlist>
            </commands>
        </geometry>
        <normals active="true">
            <norgeometry>
                <geometryfile file="[CaseName]_hdp_Actual.vtk" />
                <distanceh v="4.0" />
            </norgeometry>
        </normals>
    </casedef>
    <execution>
        <parameters>
            <parameter key="Boundary" value="2" comment="mDBC" />
            <parameter key="SlipMode" value="1" comment="vel=0" />
            <parameter key="StepAlgorithm" value="2" comment="Symplectic" />
            <parameter key="Kernel" value="2" comment="Wendland" />
            <parameter key="ViscoTreatment" value="1" />
            <parameter key="Visco" value="0.05" />
            <parameter key="ViscoBoundFactor" value="1" />
            <parameter key="DensityDT" value="2" />
            <parameter key="DensityDTvalue" value="0.1" />
            <parameter key="TimeMax" value="5" units_comment="seconds" />
            <parameter key="TimeOut" value="0.5" units_comment="seconds" />
            <simulationdomain>
                <posmin x="default" y="default" z="default" />
                <posmax x="default" y="default" z="default + 20%" />
            </simulationdomain>
        </parameters>
    </execution>
</case>
