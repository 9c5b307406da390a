<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="VanDerPolFixture"
  description="Van der Pol oscillator with an input: hand-written fixture for the HexLow FMI 2.0 framework tests"
  guid="{6f1d2c7e-8a43-4b59-9e21-3c0d5a7b9f10}"
  generationTool="HexLow (hand-written test fixture)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <ModelExchange
    modelIdentifier="VanDerPolFixture"
    needsExecutionTool="false"
    completedIntegratorStepNotNeeded="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="false"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false">
    <SourceFiles>
      <File name="fmi2Functions.c"/>
      <File name="cosimulation.c"/>
      <File name="model.c"/>
    </SourceFiles>
  </ModelExchange>

  <CoSimulation
    modelIdentifier="VanDerPolFixture"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="false"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false">
    <SourceFiles>
      <File name="fmi2Functions.c"/>
      <File name="cosimulation.c"/>
      <File name="model.c"/>
    </SourceFiles>
  </CoSimulation>

  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Mode changes and events"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors: illegal calls, rejected values, failed checks"/>
    <Category name="logAll" description="All messages, including solver details"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="20" tolerance="1e-6" stepSize="0.01"/>

  <ModelVariables>
    <!-- index 1 --><ScalarVariable name="x0" valueReference="0" description="first state" causality="output" variability="continuous" initial="exact">
      <Real start="2"/>
    </ScalarVariable>
    <!-- index 2 --><ScalarVariable name="der(x0)" valueReference="1" description="derivative of x0" causality="local" variability="continuous" initial="calculated">
      <Real derivative="1"/>
    </ScalarVariable>
    <!-- index 3 --><ScalarVariable name="x1" valueReference="2" description="second state" causality="output" variability="continuous" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 4 --><ScalarVariable name="der(x1)" valueReference="3" description="derivative of x1" causality="local" variability="continuous" initial="calculated">
      <Real derivative="3"/>
    </ScalarVariable>
    <!-- index 5 --><ScalarVariable name="mu" valueReference="4" description="damping parameter" causality="parameter" variability="fixed" initial="exact">
      <Real start="1" min="0"/>
    </ScalarVariable>
    <!-- index 6 --><ScalarVariable name="mu2" valueReference="5" description="2*mu" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 7 --><ScalarVariable name="u" valueReference="6" description="external force added to der(x1) when flag is true" causality="input" variability="continuous">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 8 --><ScalarVariable name="internalStepSize" valueReference="7" description="fixed step of the Co-Simulation RK4 solver" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s" start="0.001" min="1e-12"/>
    </ScalarVariable>
    <!-- index 9 --><ScalarVariable name="n" valueReference="0" description="an Integer parameter (unused by the equations)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="3" min="0" max="10"/>
    </ScalarVariable>
    <!-- index 10 --><ScalarVariable name="flag" valueReference="0" description="if true, the input u acts on der(x1)" causality="parameter" variability="tunable" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 11 --><ScalarVariable name="big" valueReference="1" description="x0 &gt; 1" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies="1" dependenciesKind="constant"/>
      <Unknown index="3" dependencies="3" dependenciesKind="constant"/>
      <Unknown index="11" dependencies="1" dependenciesKind="dependent"/>
    </Outputs>
    <Derivatives>
      <Unknown index="2" dependencies="3" dependenciesKind="constant"/>
      <Unknown index="4" dependencies="1 3 7" dependenciesKind="dependent dependent tunable"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="2" dependencies="3" dependenciesKind="constant"/>
      <Unknown index="4" dependencies="1 3 5 7 10" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="6" dependencies="5" dependenciesKind="constant"/>
      <Unknown index="11" dependencies="1" dependenciesKind="dependent"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
