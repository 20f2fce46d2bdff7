<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="DymolaLink" description="1-DOF link, states as locals, reaction torque input (test only)"
  guid="{2b8e6f14-9a3c-4d07-b5e1-c6f9a0d2e873}" generationTool="Dymola Version 2024x" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="DymolaLink" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Modelica.Units.SI.Angle"><Real quantity="Angle" unit="rad" displayUnit="deg"/></SimpleType>
    <SimpleType name="Modelica.Units.SI.AngularVelocity"><Real quantity="AngularVelocity" unit="rad/s"/></SimpleType>
    <SimpleType name="Modelica.Units.SI.Torque"><Real quantity="Torque" unit="N.m"/></SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logCalls"/><Category name="logStatusWarning"/><Category name="logStatusDiscard"/><Category name="logStatusError"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.001"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous"><Real unit="s"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="f" valueReference="1" causality="input" variability="continuous" description="Cut torque in the flange (reaction)"><Real declaredType="Modelica.Units.SI.Torque" start="0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="angle" valueReference="2" causality="output" variability="continuous" initial="calculated"><Real declaredType="Modelica.Units.SI.Angle"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="speed" valueReference="3" causality="output" variability="continuous" initial="calculated"><Real declaredType="Modelica.Units.SI.AngularVelocity"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="phi" valueReference="4" causality="local" variability="continuous" initial="exact" description="Absolute rotation angle"><Real declaredType="Modelica.Units.SI.Angle" start="0.5"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="w" valueReference="5" causality="local" variability="continuous" initial="exact" description="Absolute angular velocity"><Real declaredType="Modelica.Units.SI.AngularVelocity" start="0"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="J" valueReference="6" causality="parameter" variability="fixed" initial="exact"><Real start="1" unit="kg.m2"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="tau_c" valueReference="7" causality="parameter" variability="fixed" initial="exact"><Real declaredType="Modelica.Units.SI.Torque" start="5"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="w_s" valueReference="8" causality="parameter" variability="fixed" initial="exact"><Real declaredType="Modelica.Units.SI.AngularVelocity" start="0.01"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="d" valueReference="9" causality="parameter" variability="fixed" initial="exact"><Real unit="N.m.s/rad" start="0"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="h_max" valueReference="10" causality="parameter" variability="fixed" initial="exact"><Real start="1e-5" unit="s"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="3" dependencies=""/><Unknown index="4" dependencies=""/></Outputs>
    <InitialUnknowns><Unknown index="3"/><Unknown index="4"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
