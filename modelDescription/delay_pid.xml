<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated from the variable table of delay_pid by fmi_export; do not edit by hand. -->
<fmiModelDescription fmiVersion="2.0" modelName="delay_pid" guid="{6a1c3f0e-2b7d-4c55-9f0e-c861d3bee57a}" description="Transport delay and none/P/PID controller with torque and antagonistic stimulation outputs (Schmitt et al. 2013, section 2.5)" author="The hill_cosim authors" version="0.1.0" copyright="Copyright 2026 The hill_cosim authors" license="MIT OR Apache-2.0" generationTool="hill_cosim fmi_export 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="delay_pid" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1"><BaseUnit /></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
    <Unit name="rad.s"><BaseUnit rad="1" s="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/><DisplayUnit name="deg/s" factor="57.29577951308232"/></Unit>
    <Unit name="s"><BaseUnit s="1"/><DisplayUnit name="ms" factor="1000"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Events: initialization results, releases, saturations, termination"/>
    <Category name="logStatusWarning" description="Messages of calls that return fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages of calls that return fmi2Discard"/>
    <Category name="logStatusError" description="Messages of calls that return fmi2Error"/>
    <Category name="logStatusFatal" description="Messages of calls that return fmi2Fatal"/>
    <Category name="logAll" description="Every message, including each call"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.001"/>
  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="measurement" valueReference="0" description="Measured signal x (beta of the pendulum, forward lean positive); its value at the start time is the delayed signal until start + delay" causality="input" variability="continuous"><Real unit="rad" displayUnit="deg" start="0"/></ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="setpoint" valueReference="1" description="Setpoint of the measured signal (upright: 0)" causality="input" variability="continuous"><Real unit="rad" displayUnit="deg" start="0"/></ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="tau" valueReference="2" description="Torque command clamp(control, -tau_max, tau_max) for the torque generator" causality="output" variability="continuous" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="u_flexor" valueReference="3" description="Flexor stimulation clip(u0 + stim_gain control, 0, 1)" causality="output" variability="continuous" initial="calculated"><Real unit="1"/></ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="u_extensor" valueReference="4" description="Extensor stimulation clip(u0 - stim_gain control, 0, 1)" causality="output" variability="continuous" initial="calculated"><Real unit="1"/></ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="delayed_measurement" valueReference="5" description="x(t - delay), linear interpolation of the stored measurements" causality="output" variability="continuous" initial="calculated"><Real unit="rad" displayUnit="deg"/></ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="error" valueReference="6" description="e = setpoint - delayed_measurement" causality="output" variability="continuous" initial="calculated"><Real unit="rad" displayUnit="deg"/></ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="error_dot" valueReference="7" description="de/dt = -slope of the delayed history (derivative on the measurement; backward difference at sample times)" causality="output" variability="continuous" initial="calculated"><Real unit="rad/s" displayUnit="deg/s"/></ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="error_integral" valueReference="8" description="Integral of e since the start (PID only; held while the anti-windup output is saturated)" causality="output" variability="continuous" initial="calculated"><Real unit="rad.s"/></ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="control" valueReference="9" description="Unclamped controller output Kp e + Ki error_integral + Kd error_dot (N.m for the torque generator)" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="delay" valueReference="10" description="Transport delay of the measurement (paper: 0.1 s)" causality="parameter" variability="fixed" initial="exact"><Real unit="s" displayUnit="ms" min="0" start="0.1"/></ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="Kp" valueReference="11" description="Proportional gain (paper: torque 500, muscle 1)" causality="parameter" variability="fixed" initial="exact"><Real start="1"/></ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="Ki" valueReference="12" description="Integral gain, PID only (paper: torque 50, muscle 0.3)" causality="parameter" variability="fixed" initial="exact"><Real start="0.3"/></ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="Kd" valueReference="13" description="Derivative gain, PID only (paper: torque 500, muscle 0.3)" causality="parameter" variability="fixed" initial="exact"><Real start="0.3"/></ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="u0" valueReference="14" description="Baseline co-contraction stimulation of both muscles" causality="parameter" variability="fixed" initial="exact"><Real unit="1" min="0" max="1" start="0.05"/></ScalarVariable>
    <!-- 16 -->
    <ScalarVariable name="stim_gain" valueReference="15" description="Stimulation per unit controller output: c = stim_gain control (tau does not use it)" causality="parameter" variability="fixed" initial="exact"><Real start="1"/></ScalarVariable>
    <!-- 17 -->
    <ScalarVariable name="tau_max" valueReference="16" description="Limit of the torque command, &gt; 0 (default: none)" causality="parameter" variability="fixed" initial="exact"><Real unit="N.m" min="0" start="1.7976931348623157e308"/></ScalarVariable>
    <!-- 18 -->
    <ScalarVariable name="controller" valueReference="17" description="Controller: 0 none (tau = 0, both stimulations u0), 1 P, 2 PID" causality="parameter" variability="fixed" initial="exact"><Integer min="0" max="2" start="2"/></ScalarVariable>
    <!-- 19 -->
    <ScalarVariable name="anti_windup" valueReference="18" description="Conditional integration stops while saturated: 0 off, 1 stimulation pair (|c| &gt;= max(u0, 1 - u0)), 2 torque (|control| &gt;= tau_max)" causality="parameter" variability="fixed" initial="exact"><Integer min="0" max="2" start="1"/></ScalarVariable>
    <!-- 20 -->
    <ScalarVariable name="history_capacity" valueReference="19" description="Samples the delay line can hold (needs about delay / step + 3; checked at initialization for 1 ms steps)" causality="parameter" variability="fixed" initial="exact"><Integer min="3" max="4194304" start="65536"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="1 2" dependenciesKind="dependent dependent"/>
      <Unknown index="4" dependencies="1 2" dependenciesKind="dependent dependent"/>
      <Unknown index="5" dependencies="1 2" dependenciesKind="dependent dependent"/>
      <Unknown index="6" dependencies="1" dependenciesKind="dependent"/>
      <Unknown index="7" dependencies="1 2" dependenciesKind="dependent dependent"/>
      <Unknown index="8" dependencies="1" dependenciesKind="dependent"/>
      <Unknown index="9" dependencies="" dependenciesKind=""/>
      <Unknown index="10" dependencies="1 2" dependenciesKind="dependent dependent"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3" dependencies="1 2 11 12 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="4" dependencies="1 2 11 12 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="5" dependencies="1 2 11 12 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="6" dependencies="1 11 12 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="7" dependencies="1 2 11 12 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="8" dependencies="1 11 12 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="9" dependencies="1 11 12 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="10" dependencies="1 2 11 12 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
