<?xml version="1.0" encoding="UTF-8" ?>
<!-- Still water in a 2D basin with mDBC walls (Boundary=2, SlipMode=1) and a refined region
     (surge's Eulerian variable resolution, docs/vr.md §3.7): the mDBC basin of
     StillWater2D_mDBC_Def.xml (30 m x 15 m of water, wall layers outside the wall surfaces
     x = 0, 30 and z = 0, normals from their shapes) with the right part x >= 20 m refined by
     dpratio 2 as in StillWaterVR2D_Def.xml. The particles lie on one lattice of the fine
     spacing offset by the coarse dp/2 from the walls: the coarse fluid and wall rows are the
     mDBC layout of the uniform case (dp/2 off the surfaces); in the refined part the wall
     rows start on the surfaces and the fluid one fine spacing inside, with the mDBC surface
     half a fine spacing inside the drawn one (docs/vr.md 3.7). Default dp 0.25 m; tests use
     -dp:1 (fine 0.5 m). -->
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="-9.81" units_comment="m/s^2" />
            <rhop0 value="1000" units_comment="kg/m^3" />
            <rhopgradient value="3" comment="max. water height (flat basin: the same as 2)" />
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
        <vres active="true">
            <bufferbox>
                <point x="20" y="0" z="-3" />
                <endpoint x="33" y="0" z="18" />
                <dpratio v="2" />
                <buffsizeh v="2" />
            </bufferbox>
        </vres>
    </casedef>
    <execution>
        <parameters>
            <parameter key="VariableResolution" value="1" comment="surge: 1 = Eulerian variable resolution (docs/vr.md)" />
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
