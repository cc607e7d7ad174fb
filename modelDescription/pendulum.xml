<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated from the variable table of pendulum by fmi_export; do not edit by hand. -->
<fmiModelDescription fmiVersion="2.0" modelName="pendulum" guid="{6a1c3f0e-2b7d-4c55-9f0e-5028d67fbf8f}" description="Inverted pendulum S1 on a perturbed foot S2 of Schmitt et al. 2013 (section 2.5, Fig. 2), with a torque port and two muscle ports" author="The hill_cosim authors" version="0.1.0" copyright="Copyright 2026 The hill_cosim authors" license="MIT OR Apache-2.0" generationTool="hill_cosim fmi_export 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="pendulum" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="pendulum" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="m"><BaseUnit m="1"/><DisplayUnit name="mm" factor="1000"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/><DisplayUnit name="deg/s" factor="57.29577951308232"/></Unit>
    <Unit name="rad/s2"><BaseUnit rad="1" s="-2"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Events: initialization results, releases, saturations, termination"/>
    <Category name="logStatusWarning" description="Messages of calls that return fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages of calls that return fmi2Discard"/>
    <Category name="logStatusError" description="Messages of calls that return fmi2Error"/>
    <Category name="logStatusFatal" description="Messages of calls that return fmi2Fatal"/>
    <Category name="logAll" description="Every message, including each call"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.002"/>
  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="tau" valueReference="0" description="Torque of the direct torque generator on S1 (forward positive), held over the step" causality="input" variability="continuous"><Real unit="N.m" start="0"/></ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="F_flexor" valueReference="1" description="Flexor muscle force (pulling positive; the muscle model's serial damper can make it slightly negative at a slack tendon); torque +r_moment F_flexor" causality="input" variability="continuous"><Real unit="N" start="0"/></ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="F_extensor" valueReference="2" description="Extensor muscle force (pulling positive, see F_flexor); torque -r_moment F_extensor (restores a forward lean)" causality="input" variability="continuous"><Real unit="N" start="0"/></ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="theta" valueReference="3" description="Absolute angle of S1 from the vertical (forward positive)" causality="output" variability="continuous" initial="calculated"><Real unit="rad" displayUnit="deg"/></ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="omega" valueReference="4" description="Angular velocity d theta/dt of S1" causality="output" variability="continuous" initial="calculated"><Real unit="rad/s" displayUnit="deg/s" derivative="4"/></ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="alpha" valueReference="5" description="Foot rotation alpha(t) of the prescribed perturbation" causality="output" variability="continuous" initial="calculated"><Real unit="rad" displayUnit="deg"/></ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="beta" valueReference="6" description="beta = theta - alpha: lean of S1 relative to the foot (the feedback signal of Fig. 4)" causality="output" variability="continuous" initial="calculated"><Real unit="rad" displayUnit="deg"/></ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="beta_dot" valueReference="7" description="d beta/dt = omega - d alpha/dt" causality="output" variability="continuous" initial="calculated"><Real unit="rad/s" displayUnit="deg/s"/></ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="l_MTC_flexor" valueReference="8" description="Flexor muscle-tendon length l_MTC0 - r_moment beta" causality="output" variability="continuous" initial="calculated"><Real unit="m" displayUnit="mm"/></ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="v_MTC_flexor" valueReference="9" description="Flexor lengthening velocity -r_moment beta_dot" causality="output" variability="continuous" initial="calculated"><Real unit="m/s"/></ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="l_MTC_extensor" valueReference="10" description="Extensor muscle-tendon length l_MTC0 + r_moment beta" causality="output" variability="continuous" initial="calculated"><Real unit="m" displayUnit="mm"/></ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="v_MTC_extensor" valueReference="11" description="Extensor lengthening velocity r_moment beta_dot" causality="output" variability="continuous" initial="calculated"><Real unit="m/s"/></ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="m" valueReference="12" description="Mass of S1 (section 2.5)" causality="parameter" variability="fixed" initial="exact"><Real unit="kg" min="0" start="50"/></ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="J" valueReference="13" description="Moment of inertia of S1 about the hinge (section 2.5)" causality="parameter" variability="fixed" initial="exact"><Real unit="kg.m2" min="0" start="45.125"/></ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="h_COG" valueReference="14" description="Hinge to centre of gravity of S1 (section 2.5)" causality="parameter" variability="fixed" initial="exact"><Real unit="m" min="0" start="0.95"/></ScalarVariable>
    <!-- 16 -->
    <ScalarVariable name="g" valueReference="15" description="Gravitational acceleration" causality="parameter" variability="fixed" initial="exact"><Real unit="m/s2" min="0" start="9.81"/></ScalarVariable>
    <!-- 17 -->
    <ScalarVariable name="alpha_amplitude" valueReference="16" description="Amplitude A of the foot perturbation (paper: 1 deg)" causality="parameter" variability="fixed" initial="exact"><Real unit="rad" displayUnit="deg" min="-3.141592653589793" max="3.141592653589793" start="0.017453292519943295"/></ScalarVariable>
    <!-- 18 -->
    <ScalarVariable name="r_moment" valueReference="17" description="Moment arm of both muscles about the hinge (not in the paper)" causality="parameter" variability="fixed" initial="exact"><Real unit="m" min="0" start="0.05"/></ScalarVariable>
    <!-- 19 -->
    <ScalarVariable name="l_MTC0" valueReference="18" description="Muscle-tendon length of both muscles at beta = 0 (not in the paper)" causality="parameter" variability="fixed" initial="exact"><Real unit="m" displayUnit="mm" min="0" start="0.33"/></ScalarVariable>
    <!-- 20 -->
    <ScalarVariable name="theta_start" valueReference="19" description="theta at the start time (omega starts at 0); default 1 deg, so the default experiment shows the fall and the topple (the experiments set 0)" causality="parameter" variability="fixed" initial="exact"><Real unit="rad" displayUnit="deg" min="-3.141592653589793" max="3.141592653589793" start="0.017453292519943295"/></ScalarVariable>
    <!-- 21 -->
    <ScalarVariable name="topple_angle" valueReference="20" description="|theta| beyond which S1 has toppled and the simulation ends (max 2 pi: never for a free swing)" causality="parameter" variability="fixed" initial="exact"><Real unit="rad" displayUnit="deg" min="0" max="6.283185307179586" start="0.5235987755982988"/></ScalarVariable>
    <!-- 22 -->
    <ScalarVariable name="a_MTC_flexor" valueReference="21" description="Flexor MTC acceleration -r_moment beta'' now, for the forces acting now (with interpolate_inputs: those set before the last step; otherwise the inputs as set); connect to the muscle's a_MTC for a second-order hold of l_MTC" causality="output" variability="continuous" initial="calculated"><Real unit="m/s2"/></ScalarVariable>
    <!-- 23 -->
    <ScalarVariable name="a_MTC_extensor" valueReference="22" description="Extensor MTC acceleration r_moment beta'' now (see a_MTC_flexor)" causality="output" variability="continuous" initial="calculated"><Real unit="m/s2"/></ScalarVariable>
    <!-- 24 -->
    <ScalarVariable name="perturbation" valueReference="23" description="Foot perturbation alpha(t): 0 none, 1 ramp A min(t, 1), 2 A sin(2 pi t), 3 A sin(0.2 pi t)" causality="parameter" variability="fixed" initial="exact"><Integer min="0" max="3" start="0"/></ScalarVariable>
    <!-- 25 -->
    <ScalarVariable name="toppled" valueReference="24" description="|theta| &gt; topple_angle (latched); the step that sets it ends the simulation (FMI 2.0: fmi2Discard and fmi2Terminated; FMI 3.0: terminateSimulation)" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 26 -->
    <ScalarVariable name="interpolate_inputs" valueReference="25" description="false: inputs held over each step (zero-order hold); true: the inputs set before a step are taken as the values at its end and the torque moves linearly from the previous step's values (for a Gauss-Seidel master that steps the actuators first)" causality="parameter" variability="fixed" initial="exact"><Boolean start="false"/></ScalarVariable>
    <!-- 27 -->
    <ScalarVariable name="der(omega)" valueReference="26" description="Angular acceleration theta'' = (m g h_COG sin(theta) + tau + r_moment (F_flexor - F_extensor)) / J for the inputs acting now (the derivative of the Model Exchange state omega)" causality="local" variability="continuous" initial="calculated"><Real unit="rad/s2" derivative="5"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4" dependencies="4" dependenciesKind="dependent"/>
      <Unknown index="5" dependencies="5" dependenciesKind="dependent"/>
      <Unknown index="6" dependencies="" dependenciesKind=""/>
      <Unknown index="7" dependencies="4" dependenciesKind="dependent"/>
      <Unknown index="8" dependencies="5" dependenciesKind="dependent"/>
      <Unknown index="9" dependencies="4" dependenciesKind="dependent"/>
      <Unknown index="10" dependencies="5" dependenciesKind="dependent"/>
      <Unknown index="11" dependencies="4" dependenciesKind="dependent"/>
      <Unknown index="12" dependencies="5" dependenciesKind="dependent"/>
      <Unknown index="22" dependencies="1 2 3 4" dependenciesKind="fixed fixed fixed dependent"/>
      <Unknown index="23" dependencies="1 2 3 4" dependenciesKind="fixed fixed fixed dependent"/>
      <Unknown index="25" dependencies="4 5" dependenciesKind="dependent dependent"/>
    </Outputs>
    <Derivatives>
      <Unknown index="5" dependencies="5" dependenciesKind="dependent"/>
      <Unknown index="27" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="4" dependencies="13 14 15 16 17 18 19 20 21 24 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="5" dependencies="13 14 15 16 17 18 19 20 21 24 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="6" dependencies="13 14 15 16 17 18 19 20 21 24 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="7" dependencies="13 14 15 16 17 18 19 20 21 24 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="8" dependencies="13 14 15 16 17 18 19 20 21 24 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="9" dependencies="13 14 15 16 17 18 19 20 21 24 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="10" dependencies="13 14 15 16 17 18 19 20 21 24 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="11" dependencies="13 14 15 16 17 18 19 20 21 24 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="12" dependencies="13 14 15 16 17 18 19 20 21 24 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="22" dependencies="1 2 3 13 14 15 16 17 18 19 20 21 24 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="23" dependencies="1 2 3 13 14 15 16 17 18 19 20 21 24 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="25" dependencies="13 14 15 16 17 18 19 20 21 24 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="27" dependencies="1 2 3 13 14 15 16 17 18 19 20 21 24 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
