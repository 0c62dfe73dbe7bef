<?xml version="1.0" encoding="UTF-8" ?>
<!-- Regular waves from a piston in a 2D flat-bottom tank with the free surface band and the
     wave gauge refined (surge's Eulerian variable resolution, docs/vr.md; tests/vr_waves.rs).
     The waves of xml_cases/PistonWaves2D_Def.xml: depth d = 0.4 m, k = 3.75 1/m, kd = 1.5
     (Biesel H/S = 1.393109), T = 1.088852 s, L = 1.67552 m, H = 0.06 m, first-order wave paddle
     (mkbound 10) with a one-period ramp, c0 = 10 m/s. A short tank (2.6 m of water) with a
     damping zone over its last 0.8 m (0.48 L). The test's gauge is at x = 0.8 m (2 depths from
     the paddle: the first evanescent mode, exp(-k1 x) with k1 d = 2.67, is down to 0.5% there).
     Resolution: coarse dp 0.05 m (the case's dp), refined by dpratio 2 (0.025 m) in the box
     x -0.5 .. 1.5 m, z 0.3 .. 0.7 m (the free surface band z = 0.4 -/+ 0.03 m with the fine
     kernel support, 2h = 0.085 m, below the troughs; the paddle's top and the gauge), blended
     over buffsizeh = 2 coarse h (0.17 m) outside it: below z = 0.13 m and beyond x = 1.67 m the
     water is coarse. The box covers the paddle's whole travel in x, so the map the moving paddle
     sees depends on z only and its particles keep the mass and h of their generation, which is
     what the map gives them wherever they move. All coordinates are multiples of 0.05 m, so the
     uniform run of the test (the same file with <vres active="false">, VariableResolution=0,
     -dp:0.025) draws the same geometry. Walls 0.15 m thick (4 coarse rows, 7 fine ones: the
     uniform fine run carries the extra rows, as a user running this file at the fine dp would). -->
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="-9.81" units_comment="m/s^2" />
            <rhop0 value="1000" units_comment="kg/m^3" />
            <rhopgradient value="3" comment="hydrostatic from the top of the water (flat tank: the same as 2)" />
            <hswl value="0" auto="true" />
            <gamma value="7" />
            <speedsystem value="0" auto="true" />
            <coefsound value="10" />
            <speedsound value="10" auto="false" comment="c0 = 10 m/s = 5 sqrt(g d): Mach 0.02 for the 0.2 m/s orbital velocities" />
            <coefh value="1.2" />
            <cflnumber value="0.2" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="9" />
        <geometry>
            <definition dp="0.05" units_comment="metres (m)">
                <pointref x="0" y="0" z="0" />
                <pointmin x="-0.5" y="0" z="-0.25" />
                <pointmax x="3.0" y="0" z="1.0" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <setmkfluid mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0" y="-1" z="0" />
                        <size x="2.6" y="2" z="0.4" />
                    </drawbox>
                    <setmkbound mk="0" />
                    <drawbox comment="floor, 4 coarse rows, under the piston's whole travel">
                        <boxfill>solid</boxfill>
                        <point x="-0.4" y="-1" z="-0.15" />
                        <size x="3.15" y="2" z="0.15" />
                    </drawbox>
                    <drawbox comment="end wall">
                        <boxfill>solid</boxfill>
                        <point x="2.6" y="-1" z="0.05" />
                        <size x="0.15" y="2" z="0.55" />
                    </drawbox>
                    <setmkbound mk="10" />
                    <drawbox comment="piston, 4 coarse columns">
                        <boxfill>solid</boxfill>
                        <point x="-0.15" y="-1" z="0.05" />
                        <size x="0.15" y="2" z="0.55" />
                    </drawbox>
                </mainlist>
            </commands>
        </geometry>
        <motion>
            <objreal ref="10">
                <begin mov="1" start="0" />
                <mvnull id="1" />
            </objreal>
        </motion>
        <vres active="true">
            <bufferbox>
                <point x="-0.5" y="0" z="0.3" />
                <endpoint x="1.5" y="0" z="0.7" />
                <dpratio v="2" />
                <buffsizeh v="2" />
            </bufferbox>
        </vres>
    </casedef>
    <execution>
        <special>
            <wavepaddles>
                <piston>
                    <mkbound value="10" />
                    <waveorder value="1" />
                    <start value="0" />
                    <duration value="0" />
                    <depth value="0.4" />
                    <pistondir x="1" y="0" z="0" />
                    <waveheight value="0.06" />
                    <waveperiod value="1.088852" />
                    <phase value="0" />
                    <ramp value="1" />
                </piston>
            </wavepaddles>
            <damping>
                <dampingzone>
                    <limitmin x="1.8" y="0" z="0" />
                    <limitmax x="2.6" y="0" z="0" />
                    <overlimit value="0.2" />
                    <redumax value="10" />
                </dampingzone>
            </damping>
        </special>
        <parameters>
            <parameter key="VariableResolution" value="1" comment="surge: 1 = Eulerian variable resolution (docs/vr.md)" />
            <parameter key="StepAlgorithm" value="2" comment="Symplectic" />
            <parameter key="Kernel" value="2" comment="Wendland" />
            <parameter key="ViscoTreatment" value="1" />
            <parameter key="Visco" value="0.01" />
            <parameter key="ViscoBoundFactor" value="0" comment="as 09_WavesPiston: no wall friction" />
            <parameter key="DensityDT" value="2" />
            <parameter key="DensityDTvalue" value="0.1" />
            <parameter key="TimeMax" value="4.4" units_comment="seconds" />
            <parameter key="TimeOut" value="0.02" units_comment="seconds" />
            <simulationdomain>
                <posmin x="default" y="default" z="default" />
                <posmax x="default" y="default" z="default + 50%" />
            </simulationdomain>
        </parameters>
    </execution>
</case>
