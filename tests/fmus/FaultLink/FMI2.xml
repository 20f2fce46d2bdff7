<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="FaultLink" description="1-DOF link that crashes, exits, aborts, hangs or grows its memory on request (test only)"
  guid="{9a4f2c1e-7b3d-4e8a-b6c5-1d2e3f4a5b6c}" generationTool="tdcim-cosim tests" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="FaultLink" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true"/>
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
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous"><Real unit="s"/></ScalarVariable>
    <ScalarVariable name="tau" valueReference="1" causality="input" variability="continuous"><Real start="0" unit="N.m"/></ScalarVariable>
    <ScalarVariable name="q" valueReference="2" causality="output" variability="continuous" initial="calculated"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="qd" valueReference="3" causality="output" variability="continuous" initial="calculated"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="J" valueReference="4" causality="parameter" variability="fixed" initial="exact"><Real start="1" unit="kg.m2"/></ScalarVariable>
    <ScalarVariable name="q_start" valueReference="5" causality="parameter" variability="fixed" initial="exact"><Real start="0" unit="rad"/></ScalarVariable>
    <ScalarVariable name="qd_start" valueReference="6" causality="parameter" variability="fixed" initial="exact"><Real start="0" unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="fault" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="0 none, 1 segfault, 2 exit(3), 3 abort, 4 hang, 5 memory growth"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="fault_at" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="doStep misbehaves from this time on; negative: never"><Real start="-1" unit="s"/></ScalarVariable>
    <ScalarVariable name="fault_from" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="first instance number that misbehaves"><Real start="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="3" dependencies=""/><Unknown index="4" dependencies=""/></Outputs>
    <InitialUnknowns><Unknown index="3"/><Unknown index="4"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
