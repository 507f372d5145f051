<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ViscoElasticJointC" guid="{5d0c7a52-94e1-4b53-9f0e-6a1c0de2b7a4}"
    description="ViscoElasticJoint's exact step written by hand in C (the benchmark's anchor)" generationTool="hand-written"
    variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="viscoelastic_joint_c" canHandleVariableCommunicationStepSize="true"
      canGetAndSetFMUstate="false" canSerializeFMUstate="false" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="N.m/rad"><BaseUnit kg="1" m="2" s="-2" rad="-1"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="1"><BaseUnit/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="MotorSource">
      <Enumeration>
        <Item name="velocity" value="1"/>
        <Item name="acceleration" value="2"/>
        <Item name="torque" value="3"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0.0" stopTime="1.0" tolerance="1e-10" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="M" valueReference="0" causality="parameter" variability="fixed"><Real unit="kg.m2" min="0.0" start="1.0"/></ScalarVariable>
    <ScalarVariable name="B" valueReference="1" causality="parameter" variability="fixed"><Real unit="kg.m2" min="0.0" start="0.3333333333333333"/></ScalarVariable>
    <ScalarVariable name="K_J" valueReference="2" causality="parameter" variability="fixed"><Real unit="N.m/rad" min="0.0" start="100.0"/></ScalarVariable>
    <ScalarVariable name="D_J" valueReference="3" causality="parameter" variability="fixed"><Real unit="N.m.s/rad" min="0.0" start="0.0"/></ScalarVariable>
    <ScalarVariable name="source" valueReference="4" causality="parameter" variability="fixed"><Enumeration declaredType="MotorSource" start="1"/></ScalarVariable>
    <ScalarVariable name="dtheta_max" valueReference="5" causality="parameter" variability="fixed"><Real unit="rad/s" min="0.0" start="1.0"/></ScalarVariable>
    <ScalarVariable name="q0" valueReference="6" causality="parameter" variability="fixed"><Real unit="rad" start="0.0"/></ScalarVariable>
    <ScalarVariable name="dq0" valueReference="7" causality="parameter" variability="fixed"><Real unit="rad/s" start="0.0"/></ScalarVariable>
    <ScalarVariable name="theta0" valueReference="8" causality="parameter" variability="fixed"><Real unit="rad" start="0.0"/></ScalarVariable>
    <ScalarVariable name="dtheta0" valueReference="9" causality="parameter" variability="fixed"><Real unit="rad/s" start="0.0"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="10" causality="input" variability="continuous"><Real start="0.0"/></ScalarVariable>
    <ScalarVariable name="q" valueReference="11" causality="output" variability="continuous"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="dq" valueReference="12" causality="output" variability="continuous"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="theta" valueReference="13" causality="output" variability="continuous"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="dtheta" valueReference="14" causality="output" variability="continuous"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="phi" valueReference="15" causality="output" variability="continuous"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="tau_J" valueReference="16" causality="output" variability="continuous"><Real unit="N.m"/></ScalarVariable>
    <ScalarVariable name="epsilon" valueReference="17" causality="output" variability="continuous"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="dtheta_state" valueReference="18" causality="local" variability="continuous"><Real unit="rad/s"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies="11"/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies="11"/>
      <Unknown index="18" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies="11"/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies="11"/>
      <Unknown index="18" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
