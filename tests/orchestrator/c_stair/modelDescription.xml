<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="CStair" guid="{0e2f6c1a-7d51-4a8e-b0c4-5ad1e3f7a902}"
  description="staircase that asks to terminate the simulation, after the Reference FMU Stair" generationTool="gcc (lpmsm-cosim tests)"
  numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="CStair" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <ModelVariables>
    <ScalarVariable name="counter" valueReference="0" causality="output" variability="discrete" initial="exact" description="1 + number of periods elapsed"><Integer start="1"/></ScalarVariable>
    <ScalarVariable name="limit" valueReference="1" causality="parameter" variability="fixed" description="the step reaching this count asks to terminate"><Integer start="10"/></ScalarVariable>
    <ScalarVariable name="period" valueReference="0" causality="parameter" variability="fixed" description="counting period [s]"><Real start="1" unit="s"/></ScalarVariable>
    <ScalarVariable name="refuse_at" valueReference="1" causality="parameter" variability="fixed" description="test hook: refuse steps (Discard, not terminated) from this time on, -1 never [s]"><Real start="-1" unit="s"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
    </Outputs>
    <InitialUnknowns/>
  </ModelStructure>
</fmiModelDescription>
