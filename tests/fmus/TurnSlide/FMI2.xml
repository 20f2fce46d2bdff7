<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="TurnSlide" description="A revolute and a prismatic joint, uncoupled (test only)"
  guid="{1e7b4c92-8d05-4f3a-b6c1-9a2e5d0f7c43}" generationTool="tdcim-cosim tests" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="TurnSlide" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="mm"><BaseUnit m="1" factor="0.001"/></Unit>
    <Unit name="mm/s"><BaseUnit m="1" s="-1" factor="0.001"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logCalls"/><Category name="logStatusWarning"/><Category name="logStatusDiscard"/><Category name="logStatusError"/>
  </LogCategories>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous"><Real unit="s"/></ScalarVariable>
    <ScalarVariable name="tau" valueReference="1" causality="input" variability="continuous"><Real start="0" unit="N.m"/></ScalarVariable>
    <ScalarVariable name="F" valueReference="2" causality="input" variability="continuous"><Real start="0" unit="N"/></ScalarVariable>
    <ScalarVariable name="phi" valueReference="3" causality="output" variability="continuous" initial="calculated"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="w" valueReference="4" causality="output" variability="continuous" initial="calculated"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="5" causality="output" variability="continuous" initial="calculated"><Real unit="mm"/></ScalarVariable>
    <ScalarVariable name="v" valueReference="6" causality="output" variability="continuous" initial="calculated"><Real unit="mm/s"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="4" dependencies=""/><Unknown index="5" dependencies=""/><Unknown index="6" dependencies=""/><Unknown index="7" dependencies=""/></Outputs>
    <InitialUnknowns><Unknown index="4"/><Unknown index="5"/><Unknown index="6"/><Unknown index="7"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
