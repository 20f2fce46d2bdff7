<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="EulerLink" description="1-DOF link, one explicit Euler step per communication step (test only)"
  guid="{9d4a7c2e-1f58-4e3b-8a6d-0b7e5c3f2a91}" generationTool="Simulink (FMI Kit) ode1" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="EulerLink" canHandleVariableCommunicationStepSize="false" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logCalls"/><Category name="logStatusWarning"/><Category name="logStatusDiscard"/><Category name="logStatusError"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous"><Real unit="s"/></ScalarVariable>
    <ScalarVariable name="tau" valueReference="1" causality="input" variability="continuous"><Real start="0" unit="N.m"/></ScalarVariable>
    <ScalarVariable name="q" valueReference="2" causality="output" variability="continuous" initial="calculated"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="qd" valueReference="3" causality="output" variability="continuous" initial="calculated"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="J" valueReference="4" causality="parameter" variability="fixed" initial="exact"><Real start="1" unit="kg.m2"/></ScalarVariable>
    <ScalarVariable name="tau_c" valueReference="5" causality="parameter" variability="fixed" initial="exact"><Real start="5" unit="N.m"/></ScalarVariable>
    <ScalarVariable name="w_s" valueReference="6" causality="parameter" variability="fixed" initial="exact"><Real start="0.01" unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="q_start" valueReference="7" causality="parameter" variability="fixed" initial="exact"><Real start="0" unit="rad"/></ScalarVariable>
    <ScalarVariable name="qd_start" valueReference="8" causality="parameter" variability="fixed" initial="exact"><Real start="0" unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="output_lag" valueReference="9" causality="parameter" variability="fixed" initial="exact"><Real start="0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="3" dependencies=""/><Unknown index="4" dependencies=""/></Outputs>
    <InitialUnknowns><Unknown index="3"/><Unknown index="4"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
