<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="CGain3" instantiationToken="{5f0b7e52-1c55-4f5e-9a83-0c3f3ad7f001}"
  description="FMI 3.0 test FMU: sampled gain y = k u, step counter" generationTool="gcc (lpmsm-cosim tests)">
  <CoSimulation modelIdentifier="CGain3" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" description="simulation time [s]"/>
    <Float64 name="u" valueReference="1" causality="input" variability="continuous" start="0" description="input [1]"/>
    <Float64 name="y" valueReference="2" causality="output" variability="continuous" initial="exact" start="0" description="k u(t_step) [1]"/>
    <Float64 name="k" valueReference="3" causality="parameter" variability="tunable" start="1" description="gain [1]"/>
    <Float64 name="stop_at" valueReference="4" causality="parameter" variability="fixed" start="-1" description="terminate from this time [s]"/>
    <Int32 name="n" valueReference="10" causality="output" variability="discrete" initial="exact" start="0" description="steps done"/>
    <Boolean name="flag" valueReference="20" causality="input" variability="discrete" start="false" description="Boolean input"/>
    <Boolean name="flag_out" valueReference="21" causality="output" variability="discrete" initial="exact" start="false" description="flag at the last step"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2" dependencies=""/>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="21" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
