<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Link1DOF"
  description="One link rotating about a joint with Coulomb, viscous and Stribeck friction (paper Fig. 2)"
  guid="{6f54710a-a381-42e6-8586-1daf2f0b8663}"
  generationTool="tdcim-cosim"
  variableNamingConvention="structured">

  <CoSimulation modelIdentifier="Link1DOF" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true" canSerializeFMUstate="false" canNotUseMemoryManagementFunctions="true" providesDirectionalDerivative="false" canInterpolateInputs="false" maxOutputDerivativeOrder="0"/>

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
    <SimpleType name="Time">
      <Real quantity="Time" unit="s"/>
    </SimpleType>
    <SimpleType name="Length">
      <Real quantity="Length" unit="m"/>
    </SimpleType>
    <SimpleType name="Position">
      <Real quantity="Position" unit="m"/>
    </SimpleType>
    <SimpleType name="Mass">
      <Real quantity="Mass" unit="kg" min="0"/>
    </SimpleType>
    <SimpleType name="Angle">
      <Real quantity="Angle" unit="rad" displayUnit="deg"/>
    </SimpleType>
    <SimpleType name="AngularVelocity">
      <Real quantity="AngularVelocity" unit="rad/s"/>
    </SimpleType>
    <SimpleType name="AngularAcceleration">
      <Real quantity="AngularAcceleration" unit="rad/s2"/>
    </SimpleType>
    <SimpleType name="Acceleration">
      <Real quantity="Acceleration" unit="m/s2"/>
    </SimpleType>
    <SimpleType name="Torque">
      <Real quantity="Torque" unit="N.m"/>
    </SimpleType>
    <SimpleType name="MomentOfInertia">
      <Real quantity="MomentOfInertia" unit="kg.m2"/>
    </SimpleType>
    <SimpleType name="RotationalDampingConstant">
      <Real quantity="RotationalDampingConstant" unit="N.m.s/rad"/>
    </SimpleType>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logCalls" description="FMI calls (debug logging)"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusDiscard" description="Discarded calls"/>
    <Category name="logStatusError" description="Errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="2" stepSize="1e-3"/>

  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time">
      <Real declaredType="Time"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="tau" valueReference="1" causality="input" variability="continuous" description="Joint torque applied by the actuator">
      <Real start="0" declaredType="Torque"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="q" valueReference="2" causality="output" variability="continuous" initial="calculated" description="Joint angle">
      <Real declaredType="Angle"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="qd" valueReference="3" causality="output" variability="continuous" initial="calculated" description="Joint velocity">
      <Real declaredType="AngularVelocity" displayUnit="deg/s"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="qdd" valueReference="4" causality="output" variability="continuous" initial="calculated" description="True joint acceleration (diagnostics)">
      <Real declaredType="AngularAcceleration"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="tau_f" valueReference="5" causality="output" variability="continuous" initial="calculated" description="Friction torque acting against motion">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="mode" valueReference="6" causality="output" variability="discrete" initial="calculated" description="Friction mode: -1 backward, 0 stuck, 1 forward">
      <Integer/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="m" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="Link mass">
      <Real start="1.0" declaredType="Mass"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="l" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="Link length">
      <Real start="1.0" declaredType="Length"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="lc" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="Joint axis to centre of mass (point mass at the tip by default)">
      <Real start="1.0" declaredType="Length"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="Jc" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="Inertia about the centre of mass">
      <Real start="0.0" declaredType="MomentOfInertia"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="g" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="Gravity along -y (0: horizontal link, as in the paper)">
      <Real start="0.0" declaredType="Acceleration"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="tau_c" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="Coulomb friction torque (paper tau_slip)">
      <Real start="5.0" declaredType="Torque"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="d" valueReference="13" causality="parameter" variability="fixed" initial="exact" description="Viscous friction">
      <Real start="0.0" declaredType="RotationalDampingConstant"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="peak" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="Break-away / Coulomb torque ratio (&gt;= 1)">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="w_stribeck" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="Stribeck velocity, 0 = no Stribeck decay">
      <Real start="0.0" declaredType="AngularVelocity"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="q_start" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="Initial angle">
      <Real start="0.0" declaredType="Angle"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="qd_start" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="Initial velocity">
      <Real start="0.0" declaredType="AngularVelocity" displayUnit="deg/s"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="h_max" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="Largest inner integration step">
      <Real start="1e-4" declaredType="Time"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="J" valueReference="19" causality="output" variability="continuous" initial="calculated" description="Inertia about the joint J = Jc + m lc^2: the 1x1 joint-space mass matrix">
      <Real declaredType="MomentOfInertia"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="20" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="20"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
