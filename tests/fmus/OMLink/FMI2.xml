<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="OMLink" description="1-DOF link with tanh friction, units as OpenModelica writes them (test only)"
  guid="{7c1f0a52-3d9e-4b61-a8f2-5e0d4c9b1a37}" generationTool="OpenModelica Compiler OMCompiler v1.22.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="OMLink" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="1"><BaseUnit/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="rad"><BaseUnit/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Modelica.Units.SI.Angle"><Real unit="rad"/></SimpleType>
    <SimpleType name="Modelica.Units.SI.AngularVelocity"><Real unit="rad/s"/></SimpleType>
    <SimpleType name="Modelica.Units.SI.Torque"><Real unit="N.m"/></SimpleType>
    <SimpleType name="Modelica.Units.SI.RotationalDampingConstant"><Real unit="N.m.s/rad"/></SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logCalls"/><Category name="logStatusWarning"/><Category name="logStatusDiscard"/><Category name="logStatusError"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.001"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous"><Real unit="s"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="M_A" valueReference="1" causality="input" variability="continuous" description="Torque on flange A"><Real declaredType="Modelica.Units.SI.Torque" start="0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="phiA" valueReference="2" causality="output" variability="continuous" initial="calculated" description="Absolute rotation angle of flange A"><Real declaredType="Modelica.Units.SI.Angle"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="wA" valueReference="3" causality="output" variability="continuous" initial="calculated" description="Absolute angular velocity of flange A"><Real declaredType="Modelica.Units.SI.AngularVelocity"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="R[1,1]" valueReference="4" causality="output" variability="continuous" initial="calculated"><Real unit="1"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="R[1,2]" valueReference="5" causality="output" variability="continuous" initial="calculated"><Real unit="1"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="R[2,1]" valueReference="6" causality="output" variability="continuous" initial="calculated"><Real unit="1"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="R[2,2]" valueReference="7" causality="output" variability="continuous" initial="calculated"><Real unit="1"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="J" valueReference="8" causality="parameter" variability="fixed" initial="exact"><Real start="1" unit="kg.m2"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="tau_c" valueReference="9" causality="parameter" variability="fixed" initial="exact"><Real declaredType="Modelica.Units.SI.Torque" start="5"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="w_s" valueReference="10" causality="parameter" variability="fixed" initial="exact"><Real declaredType="Modelica.Units.SI.AngularVelocity" start="0.01"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="d" valueReference="11" causality="parameter" variability="fixed" initial="exact"><Real declaredType="Modelica.Units.SI.RotationalDampingConstant" start="0"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="phi_start" valueReference="12" causality="parameter" variability="fixed" initial="exact"><Real declaredType="Modelica.Units.SI.Angle" start="0"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="w_start" valueReference="13" causality="parameter" variability="fixed" initial="exact"><Real declaredType="Modelica.Units.SI.AngularVelocity" start="0"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="h_max" valueReference="14" causality="parameter" variability="fixed" initial="exact"><Real start="1e-5" unit="s"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="3" dependencies=""/><Unknown index="4" dependencies=""/><Unknown index="5" dependencies=""/><Unknown index="6" dependencies=""/><Unknown index="7" dependencies=""/><Unknown index="8" dependencies=""/></Outputs>
    <InitialUnknowns><Unknown index="3"/><Unknown index="4"/><Unknown index="5"/><Unknown index="6"/><Unknown index="7"/><Unknown index="8"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
