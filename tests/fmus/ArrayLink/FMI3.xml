<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="3.0"
  modelName="ArrayLink"
  description="1-DOF link with Coulomb friction, its inertia from an array parameter m [3] (test only)"
  instantiationToken="{5d1e7a3c-8b24-4f0e-a6c9-2e7b9d4f1a83}"
  generationTool="ForeignTool 7.1"
  variableNamingConvention="structured">

  <CoSimulation
    modelIdentifier="ArrayLink"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="false"
    canSerializeFMUState="false"
    providesDirectionalDerivatives="false"
    providesAdjointDerivatives="false"
    maxOutputDerivativeOrder="0"
    hasEventMode="false"
    providesIntermediateUpdate="false"/>

  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="deg">
      <BaseUnit rad="1" factor="0.017453292519943295"/>
    </Unit>
    <Unit name="deg/s">
      <BaseUnit rad="1" s="-1" factor="0.017453292519943295"/>
      <DisplayUnit name="rpm" factor="0.16666666666666666"/>
    </Unit>
    <Unit name="mN.m">
      <BaseUnit kg="1" m="2" s="-2" factor="0.001"/>
      <DisplayUnit name="N.m" factor="0.001"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <Float64Type name="Modelica.Units.SI.Time" quantity="Time" unit="s"/>
    <Float64Type name="Modelica.Units.NonSI.Angle_deg" quantity="Angle" unit="deg"/>
    <Float64Type name="Modelica.Units.NonSI.AngularVelocity_degs" quantity="AngularVelocity" unit="deg/s"/>
    <Float64Type name="Torque_mNm" quantity="Torque" unit="mN.m"/>
    <Float64Type name="Modelica.Units.SI.MomentOfInertia" quantity="MomentOfInertia" unit="kg.m2"/>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logCalls" description="FMI calls (debug logging)"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusDiscard" description="Discarded calls"/>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="2" stepSize="1e-3"/>

  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" declaredType="Modelica.Units.SI.Time"/>
    <Float64 name="joint.torque" valueReference="1" causality="input" variability="continuous" declaredType="Torque_mNm" start="0" description="Motor torque"/>
    <Float64 name="joint.angle" valueReference="2" causality="output" variability="continuous" initial="calculated" declaredType="Modelica.Units.NonSI.Angle_deg" description="Joint angle"/>
    <Float64 name="joint.speed" valueReference="3" causality="output" variability="continuous" initial="calculated" declaredType="Modelica.Units.NonSI.AngularVelocity_degs" displayUnit="rpm" description="Joint speed"/>
    <Float64 name="joint.friction" valueReference="4" causality="output" variability="continuous" initial="calculated" declaredType="Torque_mNm" description="Friction torque"/>
    <Float64 name="m" valueReference="5" causality="parameter" variability="fixed" initial="exact" unit="kg" start="1 1 1" description="Masses of three bodies at 1 m from the joint: J = sum(m) r^2">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="coulomb" valueReference="6" causality="parameter" variability="fixed" initial="exact" declaredType="Torque_mNm" displayUnit="N.m" start="5000.0" description="Coulomb friction torque"/>
    <Float64 name="angle0" valueReference="7" causality="parameter" variability="fixed" initial="exact" declaredType="Modelica.Units.NonSI.Angle_deg" start="0.0" description="Initial angle"/>
    <Float64 name="speed0" valueReference="8" causality="parameter" variability="fixed" initial="exact" declaredType="Modelica.Units.NonSI.AngularVelocity_degs" start="0.0" description="Initial speed"/>
    <Float64 name="fail_at" valueReference="9" causality="parameter" variability="fixed" initial="exact" declaredType="Modelica.Units.SI.Time" start="-1.0" description="doStep fails from this time on (test only); negative: never"/>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="2" dependencies=""/>
    <Output valueReference="3" dependencies=""/>
    <Output valueReference="4" dependencies=""/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="4"/>
  </ModelStructure>

</fmiModelDescription>
