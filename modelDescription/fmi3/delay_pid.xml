<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated from the variable table of delay_pid by fmi_export; do not edit by hand. -->
<fmiModelDescription fmiVersion="3.0" modelName="delay_pid" instantiationToken="{6a1c3f0e-2b7d-4c55-9f0e-e5535752df96}" description="Transport delay and none/P/PID controller with torque and antagonistic stimulation outputs (Schmitt et al. 2013, section 2.5)" author="The hill_cosim authors" version="0.1.0" copyright="Copyright 2026 The hill_cosim authors" license="MIT OR Apache-2.0" generationTool="hill_cosim fmi_export 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="delay_pid" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="1"><BaseUnit /></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
    <Unit name="rad.s"><BaseUnit rad="1" s="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/><DisplayUnit name="deg/s" factor="57.29577951308232"/></Unit>
    <Unit name="s"><BaseUnit s="1"/><DisplayUnit name="ms" factor="1000"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="Dimensionless_1" unit="1"/>
    <Float64Type name="Torque_N.m" unit="N.m"/>
    <Float64Type name="Angle_rad_deg" unit="rad" displayUnit="deg"/>
    <Float64Type name="AngleTime_rad.s" unit="rad.s"/>
    <Float64Type name="AngularVelocity_rad/s_deg/s" unit="rad/s" displayUnit="deg/s"/>
    <Float64Type name="Time_s_ms" unit="s" displayUnit="ms"/>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Events: initialization results, releases, saturations, termination"/>
    <Category name="logStatusWarning" description="Messages of calls that return fmi3Warning"/>
    <Category name="logStatusDiscard" description="Messages of calls that return fmi3Discard"/>
    <Category name="logStatusError" description="Messages of calls that return fmi3Error"/>
    <Category name="logStatusFatal" description="Messages of calls that return fmi3Fatal"/>
    <Category name="logAll" description="Every message, including each call"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="20" description="Simulation time (the independent variable)" causality="independent" variability="continuous"/>
    <Float64 name="measurement" valueReference="0" description="Measured signal x (beta of the pendulum, forward lean positive); its value at the start time is the delayed signal until start + delay" causality="input" variability="continuous" declaredType="Angle_rad_deg" start="0"/>
    <Float64 name="setpoint" valueReference="1" description="Setpoint of the measured signal (upright: 0)" causality="input" variability="continuous" declaredType="Angle_rad_deg" start="0"/>
    <Float64 name="tau" valueReference="2" description="Torque command clamp(control, -tau_max, tau_max) for the torque generator" causality="output" variability="continuous" initial="calculated" declaredType="Torque_N.m"/>
    <Float64 name="u_flexor" valueReference="3" description="Flexor stimulation clip(u0 + stim_gain control, 0, 1)" causality="output" variability="continuous" initial="calculated" declaredType="Dimensionless_1"/>
    <Float64 name="u_extensor" valueReference="4" description="Extensor stimulation clip(u0 - stim_gain control, 0, 1)" causality="output" variability="continuous" initial="calculated" declaredType="Dimensionless_1"/>
    <Float64 name="delayed_measurement" valueReference="5" description="x(t - delay), linear interpolation of the stored measurements" causality="output" variability="continuous" initial="calculated" declaredType="Angle_rad_deg"/>
    <Float64 name="error" valueReference="6" description="e = setpoint - delayed_measurement" causality="output" variability="continuous" initial="calculated" declaredType="Angle_rad_deg"/>
    <Float64 name="error_dot" valueReference="7" description="de/dt = -slope of the delayed history (derivative on the measurement; backward difference at sample times)" causality="output" variability="continuous" initial="calculated" declaredType="AngularVelocity_rad/s_deg/s"/>
    <Float64 name="error_integral" valueReference="8" description="Integral of e since the start (PID only; held while the anti-windup output is saturated)" causality="output" variability="continuous" initial="calculated" declaredType="AngleTime_rad.s"/>
    <Float64 name="control" valueReference="9" description="Unclamped controller output Kp e + Ki error_integral + Kd error_dot (N.m for the torque generator)" causality="output" variability="continuous" initial="calculated"/>
    <Float64 name="delay" valueReference="10" description="Transport delay of the measurement (paper: 0.1 s)" causality="parameter" variability="fixed" initial="exact" declaredType="Time_s_ms" min="0" start="0.1"/>
    <Float64 name="Kp" valueReference="11" description="Proportional gain (paper: torque 500, muscle 1)" causality="parameter" variability="fixed" initial="exact" start="1"/>
    <Float64 name="Ki" valueReference="12" description="Integral gain, PID only (paper: torque 50, muscle 0.3)" causality="parameter" variability="fixed" initial="exact" start="0.3"/>
    <Float64 name="Kd" valueReference="13" description="Derivative gain, PID only (paper: torque 500, muscle 0.3)" causality="parameter" variability="fixed" initial="exact" start="0.3"/>
    <Float64 name="u0" valueReference="14" description="Baseline co-contraction stimulation of both muscles" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" max="1" start="0.05"/>
    <Float64 name="stim_gain" valueReference="15" description="Stimulation per unit controller output: c = stim_gain control (tau does not use it)" causality="parameter" variability="fixed" initial="exact" start="1"/>
    <Float64 name="tau_max" valueReference="16" description="Limit of the torque command, &gt; 0 (default: none)" causality="parameter" variability="fixed" initial="exact" declaredType="Torque_N.m" min="0" start="1.7976931348623157e308"/>
    <Int32 name="controller" valueReference="17" description="Controller: 0 none (tau = 0, both stimulations u0), 1 P, 2 PID" causality="parameter" variability="fixed" initial="exact" min="0" max="2" start="2"/>
    <Int32 name="anti_windup" valueReference="18" description="Conditional integration stops while saturated: 0 off, 1 stimulation pair (|c| &gt;= max(u0, 1 - u0)), 2 torque (|control| &gt;= tau_max)" causality="parameter" variability="fixed" initial="exact" min="0" max="2" start="1"/>
    <Int32 name="history_capacity" valueReference="19" description="Samples the delay line can hold (needs about delay / step + 3; checked at initialization for 1 ms steps)" causality="parameter" variability="fixed" initial="exact" min="3" max="4194304" start="65536"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2" dependencies="0 1" dependenciesKind="dependent dependent"/>
    <Output valueReference="3" dependencies="0 1" dependenciesKind="dependent dependent"/>
    <Output valueReference="4" dependencies="0 1" dependenciesKind="dependent dependent"/>
    <Output valueReference="5" dependencies="0" dependenciesKind="dependent"/>
    <Output valueReference="6" dependencies="0 1" dependenciesKind="dependent dependent"/>
    <Output valueReference="7" dependencies="0" dependenciesKind="dependent"/>
    <Output valueReference="8" dependencies="" dependenciesKind=""/>
    <Output valueReference="9" dependencies="0 1" dependenciesKind="dependent dependent"/>
    <InitialUnknown valueReference="2" dependencies="0 1 10 11 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="3" dependencies="0 1 10 11 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="4" dependencies="0 1 10 11 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="5" dependencies="0 10 11 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="6" dependencies="0 1 10 11 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="7" dependencies="0 10 11 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="8" dependencies="0 10 11 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="9" dependencies="0 1 10 11 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
  </ModelStructure>
</fmiModelDescription>
