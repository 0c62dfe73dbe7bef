<?xml version="1.0" encoding="UTF-8" ?>
<!-- compat: the 2D flat-bottom piston tank of PistonTank2D_Def.xml (depth 0.5 m, tank 10 m,
     piston mk 10 with mvrectsinu, S = 0.1 m, T = 1.62543 s, kd = 1, Biesel H = 0.0982 m at the
     SWL gauges x = 2 and 3 m) with the free surface band and the gauges refined for surge's
     Eulerian variable resolution (docs/vr.md; the compat case piston2d's vr_source): the box
     x -0.5 .. 3.5 m, z 0.35 .. 0.8 m (surface 0.5 m, troughs 0.45 m) at dpratio 2, blended over
     buffsizeh = 2 coarse h outside it. The suite's dp is the coarse dp (the fine one is half of
     it). The box covers the piston's travel, so the map along the piston depends on z only.
     rhopgradient 3 (the Eulerian generation's hydrostatic option; the same as 2 in a flat
     tank). -->
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="-9.81" units_comment="m/s^2" />
            <rhop0 value="1000" units_comment="kg/m^3" />
            <rhopgradient value="3" />
            <hswl value="0" auto="true" />
            <gamma value="7" />
            <speedsystem value="0" auto="true" />
            <coefsound value="20" />
            <speedsound value="0" auto="true" />
            <coefh value="1.2" />
            <cflnumber value="0.2" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="9" />
        <geometry>
            <definition dp="0.02" units_comment="metres (m)">
                <pointref x="0" y="0" z="0" />
                <pointmin x="-0.5" y="0" z="-0.5" />
                <pointmax x="10.5" y="0" z="1.5" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <setmkfluid mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0" y="-1" z="0" />
                        <size x="10" y="2" z="0.5" />
                    </drawbox>
                    <setmkbound mk="0" />
                    <drawbox>
                        <boxfill>bottom | right</boxfill>
                        <point x="-0.3" y="-1" z="0" />
                        <size x="10.3" y="2" z="1" />
                    </drawbox>
                    <setmkbound mk="10" />
                    <drawbox>
                        <boxfill>left</boxfill>
                        <point x="0" y="-1" z="0" />
                        <size x="10" y="2" z="1" />
                    </drawbox>
                </mainlist>
            </commands>
        </geometry>
        <motion>
            <objreal ref="10">
                <begin mov="1" start="0" finish="100" />
                <mvrectsinu id="1" duration="100" anglesunits="radians">
                    <freq x="0.615222" y="0" z="0" />
                    <ampl x="0.05" y="0" z="0" />
                    <phase x="4.71238898" y="0" z="0" />
                </mvrectsinu>
            </objreal>
        </motion>
        <vres active="true">
            <bufferbox>
                <point x="-0.5" y="0" z="0.35" />
                <endpoint x="3.5" y="0" z="0.8" />
                <dpratio v="2" />
                <buffsizeh v="2" />
            </bufferbox>
        </vres>
    </casedef>
    <execution>
        <parameters>
            <parameter key="VariableResolution" value="1" comment="surge: 1 = Eulerian variable resolution (docs/vr.md)" />
            <parameter key="StepAlgorithm" value="2" comment="Symplectic" />
            <parameter key="Kernel" value="2" comment="Wendland" />
            <parameter key="ViscoTreatment" value="1" />
            <parameter key="Visco" value="0.01" />
            <parameter key="ViscoBoundFactor" value="0" comment="free-slip-like walls, as in wave flumes" />
            <parameter key="DensityDT" value="2" />
            <parameter key="DensityDTvalue" value="0.1" />
            <parameter key="DtAllParticles" value="1" />
            <parameter key="TimeMax" value="10" units_comment="seconds" />
            <parameter key="TimeOut" value="0.02" units_comment="seconds" />
            <simulationdomain>
                <posmin x="default" y="default" z="default" />
                <posmax x="default" y="default" z="default + 50%" />
            </simulationdomain>
        </parameters>
    </execution>
</case>
