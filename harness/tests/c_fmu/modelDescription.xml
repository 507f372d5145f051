<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Dahlquist" guid="{8c4e810f-3df3-4a00-8276-176fa3c9f000}"
    description="x' = -k x + u by forward Euler, one step per doStep" generationTool="hand-written"
    variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="dahlquist" canHandleVariableCommunicationStepSize="true"
      canGetAndSetFMUstate="true" canSerializeFMUstate="true" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError"/>
    <Category name="logAll"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="k" valueReference="0" causality="parameter" variability="fixed" description="decay rate"><Real unit="1/s" start="1"/></ScalarVariable>
    <ScalarVariable name="x0" valueReference="1" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="2" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="u" valueReference="3" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="steps" valueReference="0" causality="output" variability="discrete"><Integer/></ScalarVariable>
    <ScalarVariable name="positive" valueReference="0" causality="output" variability="discrete"><Boolean/></ScalarVariable>
    <ScalarVariable name="label" valueReference="0" causality="parameter" variability="fixed"><String start="dahlquist"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="4" causality="output" description="2 u"><Real/></ScalarVariable>
    <ScalarVariable name="period" valueReference="5" causality="parameter" variability="fixed"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="nextEvent" valueReference="6" causality="output" variability="discrete"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="8" dependencies="4"/>
      <Unknown index="10" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3" dependencies="2"/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies="2"/>
      <Unknown index="8" dependencies="4"/>
      <Unknown index="10" dependencies="9"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
