<?xml version="1.0" encoding="UTF-8" ?>
<!-- Still water in a 3D basin with a refined region (surge's Eulerian variable resolution,
     docs/vr.md): StillWaterVR2D_Def.xml extruded to an 8 m wide tank with walls front and back
     (30 m x 8 m x 15 m of water), the part x >= 20 m refined by dpratio 2 over the whole width,
     transition buffsizeh = 3 coarse h (with 2, as in the 2D basin, the Eulerian scheme goes
     unstable at the floor of the band in 3D: the mass gradient 3 ln 2 / buffsizeh must stay
     near the 2D basin's 2 ln 2 / 2, docs/vr.md section 7). tests/vr_run.rs runs it at -dp:1
     (fine 0.5 m, 16,154 particles). The 4 m wide tank tried first, whose every kernel support
     holds a wall particle, blew up (docs/vr.md section 7); this one has an interior across the
     band. -->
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
                <pointref x="0" y="0" z="0" />
                <pointmin x="-2" y="-2" z="-2" />
                <pointmax x="33" y="10" z="18" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <setmkfluid mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0" y="0" z="0" />
                        <size x="30" y="8" z="15" />
                    </drawbox>
                    <setmkbound mk="0" />
                    <drawbox>
                        <boxfill>bottom | left | right | front | back</boxfill>
                        <point x="0" y="0" z="0" />
                        <size x="30" y="8" z="16" />
                    </drawbox>
                </mainlist>
            </commands>
        </geometry>
        <vres active="true">
            <bufferbox>
                <point x="20" y="-2" z="-2" />
                <endpoint x="33" y="10" z="18" />
                <dpratio v="2" />
                <buffsizeh v="3" />
            </bufferbox>
        </vres>
    </casedef>
    <execution>
        <parameters>
            <parameter key="VariableResolution" value="1" comment="surge: 1 = Eulerian variable resolution (docs/vr.md)" />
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
