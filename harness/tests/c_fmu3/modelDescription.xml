<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Decay3" instantiationToken="{d3c4a7e2-5b1f-4c8e-9a60-3f3e0c1d0a03}"
    description="x' = -r x, recharged to x0 when x falls to a threshold" generationTool="hand-written"
    variableNamingConvention="flat">
  <CoSimulation modelIdentifier="decay3" canHandleVariableCommunicationStepSize="true"
      canGetAndSetFMUState="true" canSerializeFMUState="true" hasEventMode="true"
      mightReturnEarlyFromDoStep="true" canReturnEarlyAfterIntermediateUpdate="false"
      providesIntermediateUpdate="false"/>
  <UnitDefinitions>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="Rate" unit="1/s" min="0"/>
    <EnumerationType name="RateMode">
      <Item name="plain" value="1" description="r = k"/>
      <Item name="doubled" value="2" description="r = 2 k"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="recharges"/>
    <Category name="logStatusError" description="errors"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="k" valueReference="1" causality="parameter" variability="fixed" declaredType="Rate" start="1"/>
    <Float64 name="x0" valueReference="2" causality="parameter" variability="fixed" start="1"/>
    <Float64 name="threshold" valueReference="3" causality="parameter" variability="fixed" start="0.25"/>
    <Float64 name="x" valueReference="4" causality="output" initial="calculated">
      <Alias name="level" description="another name of x"/>
    </Float64>
    <Float64 name="der(x)" valueReference="5" causality="local" derivative="4"/>
    <Int32 name="events" valueReference="6" causality="output" variability="discrete" initial="exact" start="0"/>
    <Boolean name="reached" valueReference="7" causality="output" variability="discrete" initial="exact" start="false"/>
    <Float32 name="x32" valueReference="8" causality="output" initial="calculated"/>
    <UInt8 name="count8" valueReference="9" causality="output" variability="discrete" initial="exact" start="0"/>
    <String name="label" valueReference="10" causality="parameter" variability="fixed"><Start value="decay"/></String>
    <Enumeration name="mode" valueReference="11" causality="parameter" variability="fixed" declaredType="RateMode" start="1"/>
    <Float64 name="history" valueReference="12" causality="local" variability="discrete" initial="exact" start="0 0 0">
      <Dimension start="3"/>
    </Float64>
    <Binary name="blob" valueReference="13" causality="local" variability="discrete" initial="exact" start="00"/>
    <Float64 name="z" valueReference="14" causality="local" initial="calculated"/>
    <Int32 name="max_events" valueReference="15" causality="parameter" variability="fixed" start="0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="4" dependencies=""/>
    <Output valueReference="6" dependencies=""/>
    <Output valueReference="7" dependencies=""/>
    <Output valueReference="8" dependencies="4 12" dependenciesKind="dependent dependent"/>
    <Output valueReference="9" dependencies=""/>
    <ContinuousStateDerivative valueReference="5" dependencies="4"/>
    <InitialUnknown valueReference="4" dependencies="2"/>
    <InitialUnknown valueReference="5" dependencies="1 2 11"/>
    <EventIndicator valueReference="14" dependencies="4"/>
  </ModelStructure>
</fmiModelDescription>
