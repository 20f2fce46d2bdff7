<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="DCMotor" description="DC motor drive: voltage in, speed in (back-EMF), torque out (test only)"
  guid="{4f2c8e71-6b3a-4d95-9e0f-8a1d7c5b2e64}" generationTool="VendorDrives 3.2" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="DCMotor" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="V"><BaseUnit kg="1" m="2" s="-3" A="-1"/></Unit>
    <Unit name="A"><BaseUnit A="1"/></Unit>
    <Unit name="Ohm"><BaseUnit kg="1" m="2" s="-3" A="-2"/></Unit>
    <Unit name="H"><BaseUnit kg="1" m="2" s="-2" A="-2"/></Unit>
    <Unit name="N.m/A"><BaseUnit kg="1" m="2" s="-2" A="-1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logCalls"/><Category name="logStatusWarning"/><Category name="logStatusDiscard"/><Category name="logStatusError"/>
  </LogCategories>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous"><Real unit="s"/></ScalarVariable>
    <ScalarVariable name="v" valueReference="1" causality="input" variability="continuous" description="Armature voltage"><Real start="0" unit="V"/></ScalarVariable>
    <ScalarVariable name="w" valueReference="2" causality="input" variability="continuous" description="Shaft speed"><Real start="0" unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="tau" valueReference="3" causality="output" variability="continuous" initial="calculated" description="Shaft torque"><Real unit="N.m"/></ScalarVariable>
    <ScalarVariable name="i" valueReference="4" causality="output" variability="continuous" initial="calculated" description="Armature current"><Real unit="A"/></ScalarVariable>
    <ScalarVariable name="R" valueReference="5" causality="parameter" variability="fixed" initial="exact"><Real start="1" unit="Ohm"/></ScalarVariable>
    <ScalarVariable name="L" valueReference="6" causality="parameter" variability="fixed" initial="exact"><Real start="1e-4" unit="H"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="7" causality="parameter" variability="fixed" initial="exact"><Real start="0.5" unit="N.m/A"/></ScalarVariable>
    <ScalarVariable name="i_start" valueReference="8" causality="parameter" variability="fixed" initial="exact"><Real start="0" unit="A"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="4" dependencies=""/><Unknown index="5" dependencies=""/></Outputs>
    <InitialUnknowns><Unknown index="4"/><Unknown index="5"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
