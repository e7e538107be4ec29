<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="CGain3" instantiationToken="{5f0b7e52-1c55-4f5e-9a83-0c3f3ad7f001}"
  description="FMI 3.0 test FMU: sampled gain y = k u, step counter" generationTool="gcc (lpmsm-cosim tests)">
  <CoSimulation modelIdentifier="CGain3" canHandleVariableCommunicationStepSize="true"/>
  <TypeDefinitions>
    <EnumerationType name="Mode">
      <Item name="off" value="0"/>
      <Item name="on" value="1"/>
      <Item name="boost" value="7"/>
    </EnumerationType>
  </TypeDefinitions>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" description="simulation time [s]"/>
    <Float64 name="u" valueReference="1" causality="input" variability="continuous" start="0" description="input [1]"/>
    <Float64 name="y" valueReference="2" causality="output" variability="continuous" initial="exact" start="0" description="k u(t_step) [1]"/>
    <Float64 name="k" valueReference="3" causality="parameter" variability="tunable" start="1" description="gain [1]"/>
    <Float64 name="stop_at" valueReference="4" causality="parameter" variability="fixed" start="-1" description="terminate from this time [s]"/>
    <Int32 name="n" valueReference="10" causality="output" variability="discrete" initial="exact" start="0" description="steps done"/>
    <Boolean name="flag" valueReference="20" causality="input" variability="discrete" start="false" description="Boolean input"/>
    <Boolean name="flag_out" valueReference="21" causality="output" variability="discrete" initial="exact" start="false" description="flag at the last step"/>
    <Enumeration name="mode" valueReference="30" declaredType="Mode" causality="input" variability="discrete" start="0" description="Enumeration input"/>
    <Enumeration name="mode_out" valueReference="31" declaredType="Mode" causality="output" variability="discrete" initial="exact" start="0" description="mode at the last step"/>
    <Float32 name="u32" valueReference="40" causality="input" variability="continuous" start="0" description="Float32 input [1]"/>
    <Float32 name="y32" valueReference="41" causality="output" variability="continuous" initial="exact" start="0" description="2 u32 at the last step [1]"/>
    <Int64 name="big" valueReference="42" causality="output" variability="discrete" initial="exact" start="0" description="2^40 + n [1]"/>
    <Float64 name="vec" valueReference="50" causality="output" variability="continuous" initial="exact" start="0 0 0" description="(0, 0, n) [1]">
      <Dimension start="3"/>
    </Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2" dependencies=""/>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="21" dependencies=""/>
    <Output valueReference="31" dependencies=""/>
    <Output valueReference="41" dependencies=""/>
    <Output valueReference="42" dependencies=""/>
    <Output valueReference="50" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
