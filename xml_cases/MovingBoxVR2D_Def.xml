<?xml version="1.0" encoding="UTF-8" ?>
<!-- A moving body inside a refined region (issue 7's stiff case; surge's Eulerian variable
     resolution, docs/vr.md §3.6; tests/vr_moving_body.rs). A 2D tank of still water 1 m long
     and 0.75 m deep; a square box 0.15 m x 0.15 m (mkbound 10) at x 0.40 .. 0.55 m,
     z 0.20 .. 0.35 m oscillates horizontally, x(t) = A (sin(phi + 2 pi f t) - sin phi) with
     A = 0.03 m, f = 2 Hz, phi = 3 pi / 2: it starts at rest and swings 0 .. 0.06 m to the right,
     peak speed A 2 pi f = 0.377 m/s, peak acceleration 4.7 m/s^2.
     Resolution: coarse dp 0.05 m (the case's dp), refined by dpratio 2 (0.025 m) in the box
     x 0.25 .. 0.75 m, z 0.1 .. 0.45 m, which holds the body's whole travel with the fine kernel
     support (2 h = 0.085 m) around it, blended over buffsizeh = 2 coarse h (0.17 m) outside it.
     The band stays under water: its top, z = 0.62 m, is 0.13 m below the surface at 0.75 m
     (the surface particles' kernels reach 0.04 m into it); at the bottom it meets the floor.
     The body never enters the band, so its particles keep the fine mass and h of their
     generation, which is the map's value wherever the body goes. All coordinates are
     multiples of 0.05 m, so the uniform run of the test (this file with <vres active="false">,
     VariableResolution=0, -dp:0.025) draws the same geometry. -->
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="-9.81" units_comment="m/s^2" />
            <rhop0 value="1000" units_comment="kg/m^3" />
            <rhopgradient value="3" comment="hydrostatic from the top of the water" />
            <hswl value="0" auto="true" />
            <gamma value="7" />
            <speedsystem value="0" auto="true" />
            <coefsound value="10" />
            <speedsound value="15" auto="false" comment="c0 = 15 m/s: Mach 0.025 for the body's 0.377 m/s, 3.3% hydrostatic compression at the floor" />
            <coefh value="1.2" />
            <cflnumber value="0.2" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="9" />
        <geometry>
            <definition dp="0.05" units_comment="metres (m)">
                <pointref x="0" y="0" z="0" />
                <pointmin x="-0.25" y="0" z="-0.25" />
                <pointmax x="1.25" y="0" z="1.2" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <setmkfluid mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0" y="-1" z="0" />
                        <size x="1" y="2" z="0.75" />
                    </drawbox>
                    <setmkbound mk="0" />
                    <drawbox comment="floor, 4 coarse rows">
                        <boxfill>solid</boxfill>
                        <point x="-0.15" y="-1" z="-0.15" />
                        <size x="1.3" y="2" z="0.15" />
                    </drawbox>
                    <drawbox comment="left wall">
                        <boxfill>solid</boxfill>
                        <point x="-0.15" y="-1" z="0.05" />
                        <size x="0.15" y="2" z="0.85" />
                    </drawbox>
                    <drawbox comment="right wall">
                        <boxfill>solid</boxfill>
                        <point x="1" y="-1" z="0.05" />
                        <size x="0.15" y="2" z="0.85" />
                    </drawbox>
                    <setmkbound mk="10" />
                    <drawbox comment="the moving body (fine lattice: 7 x 7 particles)">
                        <boxfill>solid</boxfill>
                        <point x="0.4" y="-1" z="0.2" />
                        <size x="0.15" y="2" z="0.15" />
                    </drawbox>
                </mainlist>
            </commands>
        </geometry>
        <motion>
            <objreal ref="10">
                <begin mov="1" start="0" finish="100" />
                <mvrectsinu id="1" duration="100" anglesunits="radians">
                    <freq x="2" y="0" z="0" />
                    <ampl x="0.03" y="0" z="0" />
                    <phase x="4.71238898" y="0" z="0" />
                </mvrectsinu>
            </objreal>
        </motion>
        <vres active="true">
            <bufferbox>
                <point x="0.25" y="0" z="0.1" />
                <endpoint x="0.75" y="0" z="0.45" />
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
            <parameter key="ViscoBoundFactor" value="1" />
            <parameter key="DensityDT" value="2" />
            <parameter key="DensityDTvalue" value="0.1" />
            <parameter key="TimeMax" value="1.5" units_comment="seconds" />
            <parameter key="TimeOut" value="0.02" units_comment="seconds" />
            <simulationdomain>
                <posmin x="default" y="default" z="default" />
                <posmax x="default" y="default" z="default + 50%" />
            </simulationdomain>
        </parameters>
    </execution>
</case>
