<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="3.0"
  modelName="Link1DOF"
  description="One link rotating about a joint with Coulomb, viscous and Stribeck friction (paper Fig. 2)"
  instantiationToken="{6f54710a-a381-42e6-8586-1daf2f0b8663}"
  generationTool="tdcim-cosim"
  variableNamingConvention="structured">

  <CoSimulation
    modelIdentifier="Link1DOF"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="true"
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
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit rad="1" s="-1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit rad="1" s="-2"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <Float64Type name="Time" quantity="Time" unit="s"/>
    <Float64Type name="Length" quantity="Length" unit="m"/>
    <Float64Type name="Position" quantity="Position" unit="m"/>
    <Float64Type name="Mass" quantity="Mass" unit="kg" min="0"/>
    <Float64Type name="Angle" quantity="Angle" unit="rad" displayUnit="deg"/>
    <Float64Type name="AngularVelocity" quantity="AngularVelocity" unit="rad/s"/>
    <Float64Type name="AngularAcceleration" quantity="AngularAcceleration" unit="rad/s2"/>
    <Float64Type name="Acceleration" quantity="Acceleration" unit="m/s2"/>
    <Float64Type name="Torque" quantity="Torque" unit="N.m"/>
    <Float64Type name="MomentOfInertia" quantity="MomentOfInertia" unit="kg.m2"/>
    <Float64Type name="RotationalDampingConstant" quantity="RotationalDampingConstant" unit="N.m.s/rad"/>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logCalls" description="FMI calls (debug logging)"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusDiscard" description="Discarded calls"/>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="2" stepSize="1e-3"/>

  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" declaredType="Time" description="Simulation time"/>
    <Float64 name="tau" valueReference="1" causality="input" variability="continuous" declaredType="Torque" start="0" description="Joint torque applied by the actuator"/>
    <Float64 name="q" valueReference="2" causality="output" variability="continuous" initial="calculated" declaredType="Angle" description="Joint angle"/>
    <Float64 name="qd" valueReference="3" causality="output" variability="continuous" initial="calculated" declaredType="AngularVelocity" displayUnit="deg/s" description="Joint velocity"/>
    <Float64 name="qdd" valueReference="4" causality="output" variability="continuous" initial="calculated" declaredType="AngularAcceleration" description="True joint acceleration (diagnostics)"/>
    <Float64 name="tau_f" valueReference="5" causality="output" variability="continuous" initial="calculated" declaredType="Torque" description="Friction torque acting against motion"/>
    <Int32 name="mode" valueReference="6" causality="output" variability="discrete" initial="calculated" description="Friction mode: -1 backward, 0 stuck, 1 forward"/>
    <Float64 name="m" valueReference="7" causality="parameter" variability="fixed" initial="exact" declaredType="Mass" start="1.0" description="Link mass"/>
    <Float64 name="l" valueReference="8" causality="parameter" variability="fixed" initial="exact" declaredType="Length" start="1.0" description="Link length"/>
    <Float64 name="lc" valueReference="9" causality="parameter" variability="fixed" initial="exact" declaredType="Length" start="1.0" description="Joint axis to centre of mass (point mass at the tip by default)"/>
    <Float64 name="Jc" valueReference="10" causality="parameter" variability="fixed" initial="exact" declaredType="MomentOfInertia" start="0.0" description="Inertia about the centre of mass"/>
    <Float64 name="g" valueReference="11" causality="parameter" variability="fixed" initial="exact" declaredType="Acceleration" start="0.0" description="Gravity along -y (0: horizontal link, as in the paper)"/>
    <Float64 name="tau_c" valueReference="12" causality="parameter" variability="fixed" initial="exact" declaredType="Torque" start="5.0" description="Coulomb friction torque (paper tau_slip)"/>
    <Float64 name="d" valueReference="13" causality="parameter" variability="fixed" initial="exact" declaredType="RotationalDampingConstant" start="0.0" description="Viscous friction"/>
    <Float64 name="peak" valueReference="14" causality="parameter" variability="fixed" initial="exact" start="1.0" description="Break-away / Coulomb torque ratio (&gt;= 1)"/>
    <Float64 name="w_stribeck" valueReference="15" causality="parameter" variability="fixed" initial="exact" declaredType="AngularVelocity" start="0.0" description="Stribeck velocity, 0 = no Stribeck decay"/>
    <Float64 name="q_start" valueReference="16" causality="parameter" variability="fixed" initial="exact" declaredType="Angle" start="0.0" description="Initial angle"/>
    <Float64 name="qd_start" valueReference="17" causality="parameter" variability="fixed" initial="exact" declaredType="AngularVelocity" displayUnit="deg/s" start="0.0" description="Initial velocity"/>
    <Float64 name="h_max" valueReference="18" causality="parameter" variability="fixed" initial="exact" declaredType="Time" start="1e-4" description="Largest inner integration step"/>
    <Float64 name="J" valueReference="19" causality="output" variability="continuous" initial="calculated" declaredType="MomentOfInertia" description="Inertia about the joint J = Jc + m lc^2: the 1x1 joint-space mass matrix"/>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="2" dependencies=""/>
    <Output valueReference="3" dependencies=""/>
    <Output valueReference="4" dependencies=""/>
    <Output valueReference="5" dependencies=""/>
    <Output valueReference="6" dependencies=""/>
    <Output valueReference="19" dependencies=""/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="4"/>
    <InitialUnknown valueReference="5"/>
    <InitialUnknown valueReference="6"/>
    <InitialUnknown valueReference="19"/>
  </ModelStructure>

</fmiModelDescription>
