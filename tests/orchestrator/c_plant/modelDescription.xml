<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="CMassDamper" guid="{8c4e810f-3df3-4a00-8276-176fa3c9f000}"
  description="mass-damper plant in C with the LpmsmPlant interface (ideal current loop)" generationTool="gcc (lpmsm-cosim tests)"
  numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="CMassDamper" canHandleVariableCommunicationStepSize="false"/>
  <UnitDefinitions>
    <Unit name="A"><BaseUnit A="1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg/s"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="N/A"><BaseUnit kg="1" m="1" s="-2" A="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <ModelVariables>
    <ScalarVariable name="iq_ref" valueReference="0" causality="input" variability="continuous" description="q-axis current command [A]"><Real start="0" unit="A"/></ScalarVariable>
    <ScalarVariable name="f_load" valueReference="1" causality="input" variability="continuous" description="load force [N]"><Real start="0" unit="N"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="2" causality="output" variability="continuous" initial="exact" description="position [m]"><Real start="0" unit="m"/></ScalarVariable>
    <ScalarVariable name="v" valueReference="3" causality="output" variability="continuous" initial="exact" description="velocity [m/s]"><Real start="0" unit="m/s"/></ScalarVariable>
    <ScalarVariable name="iq" valueReference="4" causality="output" variability="continuous" initial="calculated" description="q-axis current [A]"><Real unit="A"/></ScalarVariable>
    <ScalarVariable name="f_e" valueReference="5" causality="output" variability="continuous" initial="calculated" description="electric force [N]"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="M" valueReference="6" causality="parameter" variability="tunable" description="mass [kg]"><Real start="4.55" unit="kg"/></ScalarVariable>
    <ScalarVariable name="D" valueReference="7" causality="parameter" variability="tunable" description="viscous damping [kg/s]"><Real start="56.875" unit="kg/s"/></ScalarVariable>
    <ScalarVariable name="Kt" valueReference="8" causality="parameter" variability="tunable" description="force constant [N/A]"><Real start="35.44" unit="N/A"/></ScalarVariable>
    <ScalarVariable name="x_resolution" valueReference="9" causality="parameter" variability="fixed" description="encoder resolution [m]"><Real start="1e-6" unit="m"/></ScalarVariable>
    <ScalarVariable name="fail_time" valueReference="10" causality="parameter" variability="fixed" description="test hook: fail from this time on, -1 never [s]"><Real start="-1" unit="s"/></ScalarVariable>
    <ScalarVariable name="quantize" valueReference="0" causality="parameter" variability="fixed" description="round x to x_resolution"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="fail_status" valueReference="0" causality="parameter" variability="fixed" description="test hook: status returned by doStep on failure (2 Discard, 3 Error, 4 Fatal)"><Integer start="3"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies="1"/>
      <Unknown index="6" dependencies="1"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="5" dependencies="1"/>
      <Unknown index="6" dependencies="1"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
