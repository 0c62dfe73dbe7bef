<?xml version="1.0" encoding="UTF-8" ?>
<!-- Lid-driven cavity (Ghia, Ghia & Shin 1982; Leonardi, Dominguez & Rung 2018): a 1 m x 1 m
     cavity, lid velocity U = 1 m/s along +x, no gravity, laminar viscosity nu = U L / Re.
     This file is Re = 100 (Visco = 0.01); Re 400 and 1000 are Visco = 0.0025 and 0.001.

     The no-slip planes are the inner wall rows: x = 0, x = 1, z = 0 (fixed, mk 0) and z = 1
     (the lid, mk 10). Fluid particles fill the lattice strictly inside (x, z in (0, 1)).

     The walls and the lid are 0.15 m thick, so that they cover the kernel support 2h of the
     fluid next to them for dp <= 0.053 (DBC needs that depth: with 0.05 m walls at dp 0.04,
     two rows, fluid was pushed through the lid with KGC, docs/kgc.md 11.1).
     The lid is a DualSPHysics moving boundary (mvrect at 1 m/s) that slides along itself: a
     strip of wall rows from x = -0.15 - U*TimeMax to 1.15, so that over the whole run it covers
     the top of the cavity and the kernel support beyond both corners (2h < 0.15 m for
     dp <= 0.053). The wall geometry the fluid sees never changes; the lid particles carry the
     lid velocity into the viscous term and the continuity equation, and the case runs
     unchanged in DualSPHysics. The domain is widened
     by U*TimeMax in x so that the lid stays inside it. Lid particles away from the cavity
     have no fluid neighbours and cost only the cell search.
     Measured drawback (docs/kgc.md §11.1): with DBC the sliding lid's density ratchets up
     (1050 kg/m^3 against 1009 at the fixed walls) and pushes the fluid away from it, so the
     vortex stays far too weak (0.17 U rms off Ghia at dp 0.04; KGC 1: 0.12 U at t = 3-4 s, docs/kgc.md 11.1).

     The lid length is tied to TimeMax: for a longer run lengthen the lid strip (point x and
     size x of the mk 10 box) and posmax x by U*(extra time).

     Speed of sound 10 m/s = 10 U (Mach 0.1, density variation about 1%). Density diffusion
     Fourtakas (2), delta 0.1, which is available with and without KernelGradientCorrection.
     dp = 0.02 here (50 x 50 cells); the talk's resolutions are -dp:0.01, 0.007, 0.005. -->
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
                <pointref x="0" y="0" z="0" />
                <pointmin x="-31" y="0" z="-1" />
                <pointmax x="2" y="0" z="2" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <setmkfluid mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0.0005" y="-1" z="0.0005" />
                        <size x="0.999" y="2" z="0.999" />
                    </drawbox>
                    <setmkbound mk="0" />
                    <drawbox comment="bottom">
                        <boxfill>solid</boxfill>
                        <point x="-0.15" y="-1" z="-0.15" />
                        <size x="1.3" y="2" z="0.15" />
                    </drawbox>
                    <drawbox comment="left">
                        <boxfill>solid</boxfill>
                        <point x="-0.15" y="-1" z="0.0005" />
                        <size x="0.15" y="2" z="0.999" />
                    </drawbox>
                    <drawbox comment="right">
                        <boxfill>solid</boxfill>
                        <point x="1" y="-1" z="0.0005" />
                        <size x="0.15" y="2" z="0.999" />
                    </drawbox>
                    <setmkbound mk="10" />
                    <drawbox comment="lid: x from -0.15 - U*TimeMax to 1.15">
                        <boxfill>solid</boxfill>
                        <point x="-30.15" y="-1" z="1" />
                        <size x="31.3" y="2" z="0.15" />
                    </drawbox>
                </mainlist>
            </commands>
        </geometry>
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
