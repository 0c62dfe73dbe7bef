<?xml version="1.0" encoding="UTF-8" ?>
<!-- Lid-driven cavity with mDBC walls (Boundary=2, SlipMode=1): the cavity of
     LidCavity2D_Def.xml (1 m x 1 m, lid U = 1 m/s along +x, no gravity, laminar viscosity
     nu = U L / Re; this file Re = 100, Visco 0.01) laid out as DualSPHysics's mDBC examples
     are: the lattice offset by dp/2 (pointref), the wall surfaces x = 0, x = 1, z = 0 and the
     lid surface z = 1 drawn as shapes for the normals (GeometryForNormals), the wall and lid
     particles filling 0.15 m outside them, the fluid the open square (0, 1) x (0, 1) from dp/2
     off each wall (50 x 50 at dp 0.02).

     The lid is the same sliding strip as in LidCavity2D_Def.xml (mvrect at 1 m/s, x from
     -30.15 to 1.15, the domain widened by U*TimeMax); its normals point down to z = 1 and
     translate with it. With mDBC each wall and lid particle takes the density extrapolated
     from the fluid at its ghost node (src/sph/mdbc.rs), so the DBC lid's density ratchet
     (docs/kgc.md 11.1) does not arise.

     The lid length is tied to TimeMax: for a longer run lengthen the lid strip (point x and
     size x of the mk 10 boxes) and posmax x by U*(extra time). -->
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="0" units_comment="m/s^2" />
            <rhop0 value="1000" units_comment="kg/m^3" />
            <rhopgradient value="1" />
            <hswl value="0" auto="true" />
            <gamma value="7" />
            <speedsystem value="0" auto="true" />
            <coefsound value="10" />
            <speedsound value="10" auto="false" comment="10 x U_lid" />
            <coefh value="1.0" />
            <cflnumber value="0.2" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="9" />
        <geometry>
            <definition dp="0.02" units_comment="metres (m)">
                <pointref x="#Dp/2" y="0" z="#Dp/2" />
                <pointmin x="-31" y="0" z="-1" />
                <pointmax x="2" y="0" z="2" />
            </definition>
            <commands>
                <list name="GeometryForNormals">
                    <setactive drawpoints="0" drawshapes="1" />
                    <setshapemode>actual | bound</setshapemode>
                    <setnormalinvert invert="true" />
                    <setmkbound mk="0" />
                    <drawbox comment="cavity walls x = 0, x = 1, z = 0">
                        <boxfill>bottom | left | right</boxfill>
                        <point x="0" y="-1" z="0" />
                        <size x="1" y="2" z="1" />
                    </drawbox>
                    <setmkbound mk="10" />
                    <drawbox comment="lid surface z = 1 along the whole strip">
                        <boxfill>bottom</boxfill>
                        <point x="-30.15" y="-1" z="1" />
                        <size x="31.3" y="2" z="0.15" />
                    </drawbox>
                    <shapeout file="hdp" />
                    <resetdraw />
                </list>
                <mainlist>
                    <runlist name="GeometryForNormals" />
                    <setdrawmode mode="full" />
                    <!-- Particle boxes with faces a quarter dp off the surfaces, so that each
                         face snaps to the node dp/2 from the surface on its own side (a face
                         on a surface would sit half-way between two nodes). -->
                    <setmkfluid mk="0" />
                    <drawbox comment="fluid: nodes dp/2 ... 1 - dp/2">
                        <boxfill>solid</boxfill>
                        <point x="#Dp/4" y="-1" z="#Dp/4" />
                        <size x="#1-Dp/2" y="2" z="#1-Dp/2" />
                    </drawbox>
                    <setmkbound mk="0" />
                    <drawbox comment="bottom: nodes below z = 0">
                        <boxfill>solid</boxfill>
                        <point x="-0.15" y="-1" z="-0.15" />
                        <size x="1.3" y="2" z="#0.15-Dp/4" />
                    </drawbox>
                    <drawbox comment="left: nodes left of x = 0">
                        <boxfill>solid</boxfill>
                        <point x="-0.15" y="-1" z="#Dp/4" />
                        <size x="#0.15-Dp/4" y="2" z="#1-Dp/2" />
                    </drawbox>
                    <drawbox comment="right: nodes right of x = 1">
                        <boxfill>solid</boxfill>
                        <point x="#1+Dp/4" y="-1" z="#Dp/4" />
                        <size x="#0.15-Dp/4" y="2" z="#1-Dp/2" />
                    </drawbox>
                    <setmkbound mk="10" />
                    <drawbox comment="lid: nodes above z = 1, x from -0.15 - U*TimeMax to 1.15">
                        <boxfill>solid</boxfill>
                        <point x="-30.15" y="-1" z="#1+Dp/4" />
                        <size x="31.3" y="2" z="#0.15-Dp/4" />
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
        <motion>
            <objreal ref="10">
                <begin mov="1" start="0" />
                <mvrect id="1" duration="30">
                    <vel x="1" y="0" z="0" units_comment="m/s" />
                </mvrect>
            </objreal>
        </motion>
    </casedef>
    <execution>
        <parameters>
            <parameter key="Boundary" value="2" comment="mDBC" />
            <parameter key="SlipMode" value="1" comment="vel=0" />
            <parameter key="StepAlgorithm" value="2" />
            <parameter key="Kernel" value="2" />
            <parameter key="ViscoTreatment" value="3" comment="laminar" />
            <parameter key="Visco" value="0.01" comment="nu = U L / Re: 0.01 (Re 100), 0.0025 (400), 0.001 (1000)" units_comment="m^2/s" />
            <parameter key="ViscoBoundFactor" value="1" />
            <parameter key="DensityDT" value="2" />
            <parameter key="DensityDTvalue" value="0.1" />
            <parameter key="KernelGradientCorrection" value="0" comment="0 off, 1 first order, 2 second order (docs/kgc.md)" />
            <parameter key="RhopOutMin" value="700" />
            <parameter key="RhopOutMax" value="1300" />
            <parameter key="TimeMax" value="30" comment="the lid strip is 30 m longer than the cavity" units_comment="seconds" />
            <parameter key="TimeOut" value="0.5" units_comment="seconds" />
            <simulationdomain>
                <posmin x="default" y="default" z="default" />
                <posmax x="default + 30" y="default" z="default" />
            </simulationdomain>
        </parameters>
    </execution>
</case>
