<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="SliderLink" description="Prismatic joint: a carriage on a rail with smooth friction (test only)"
  guid="{6a3e9d05-2c71-4b8f-a4e6-1d0f7b9c5e28}" generationTool="tdcim-cosim tests" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="SliderLink" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logCalls"/><Category name="logStatusWarning"/><Category name="logStatusDiscard"/><Category name="logStatusError"/>
  </LogCategories>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous"><Real unit="s"/></ScalarVariable>
    <ScalarVariable name="F" valueReference="1" causality="input" variability="continuous"><Real start="0" quantity="Force" unit="N"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="2" causality="output" variability="continuous" initial="calculated"><Real quantity="Position" unit="m"/></ScalarVariable>
    <ScalarVariable name="v" valueReference="3" causality="output" variability="continuous" initial="calculated"><Real quantity="Velocity" unit="m/s"/></ScalarVariable>
    <ScalarVariable name="m" valueReference="4" causality="parameter" variability="fixed" initial="exact"><Real start="2" unit="kg"/></ScalarVariable>
    <ScalarVariable name="F_c" valueReference="5" causality="parameter" variability="fixed" initial="exact"><Real start="3" unit="N"/></ScalarVariable>
    <ScalarVariable name="v_s" valueReference="6" causality="parameter" variability="fixed" initial="exact"><Real start="1e-3" unit="m/s"/></ScalarVariable>
    <ScalarVariable name="x_start" valueReference="7" causality="parameter" variability="fixed" initial="exact"><Real start="0" unit="m"/></ScalarVariable>
    <ScalarVariable name="v_start" valueReference="8" causality="parameter" variability="fixed" initial="exact"><Real start="0" unit="m/s"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="3" dependencies=""/><Unknown index="4" dependencies=""/></Outputs>
    <InitialUnknowns><Unknown index="3"/><Unknown index="4"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
