<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated from the variable table of motor_disc_rig by fmi_export; do not edit by hand. -->
<fmiModelDescription fmiVersion="3.0" modelName="motor_disc_rig" instantiationToken="{6a1c3f0e-2b7d-4c55-9f0e-6363e09f4231}" description="Motor-disc rig of Schmitt et al. 2013 (section 2.3, Fig. 1b): AE and PDE motors on one disc, SE spring, electromagnet, load motor, encoders, load cell, with its 1 kHz AE/PDE controller" author="The hill_cosim authors" version="0.1.0" copyright="Copyright 2026 The hill_cosim authors" license="MIT OR Apache-2.0" generationTool="hill_cosim fmi_export 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="motor_disc_rig" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="1"><BaseUnit /></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="m"><BaseUnit m="1"/><DisplayUnit name="mm" factor="1000"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/><DisplayUnit name="ms" factor="1000"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="Dimensionless_1" unit="1"/>
    <Float64Type name="Force_N" unit="N"/>
    <Float64Type name="Torque_N.m" unit="N.m"/>
    <Float64Type name="Damping_N.s/m" unit="N.s/m"/>
    <Float64Type name="Stiffness_N/m" unit="N/m"/>
    <Float64Type name="Mass_kg" unit="kg"/>
    <Float64Type name="Inertia_kg.m2" unit="kg.m2"/>
    <Float64Type name="Length_m" unit="m"/>
    <Float64Type name="Length_m_mm" unit="m" displayUnit="mm"/>
    <Float64Type name="Velocity_m/s" unit="m/s"/>
    <Float64Type name="Time_s" unit="s"/>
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
  <DefaultExperiment startTime="0" stopTime="3.5" stepSize="0.005"/>
  <ModelVariables>
    <Float64 name="time" valueReference="48" description="Simulation time (the independent variable)" causality="independent" variability="continuous"/>
    <Float64 name="activation" valueReference="0" description="AE activation q in [0, 1], sampled by the 1 kHz controller; F_AE = q F_AE_max (A.4)" causality="input" variability="continuous" declaredType="Dimensionless_1" min="0" max="1" start="1"/>
    <Float64 name="F_ext" valueReference="1" description="Set force of the load motor on the CE end after the release at t_QR (pulls the CE longer)" causality="input" variability="continuous" declaredType="Force_N" min="0" start="5"/>
    <Float64 name="y1" valueReference="2" description="AE/PDE length y1 = l_AE as the disc encoder reads it (quantized, last sample)" causality="output" variability="discrete" initial="calculated" declaredType="Length_m_mm"/>
    <Float64 name="y2" valueReference="3" description="CE length y2 = l_CE as the load-motor encoder reads it (quantized, last sample)" causality="output" variability="discrete" initial="calculated" declaredType="Length_m_mm"/>
    <Float64 name="l_AE" valueReference="4" description="True AE/PDE length (plant state)" causality="output" variability="continuous" initial="calculated" declaredType="Length_m_mm"/>
    <Float64 name="l_CE" valueReference="5" description="True CE length (plant state)" causality="output" variability="continuous" initial="calculated" declaredType="Length_m_mm"/>
    <Float64 name="v_CE" valueReference="6" description="CE velocity as the rig measures it: least-squares slope of the y2 encoder over the last n_slope samples (negative = shortening)" causality="output" variability="discrete" initial="calculated" declaredType="Velocity_m/s"/>
    <Float64 name="v_AE" valueReference="7" description="AE velocity: least-squares slope of the y1 encoder over the last n_slope samples" causality="output" variability="discrete" initial="calculated" declaredType="Velocity_m/s"/>
    <Float64 name="v_CE_true" valueReference="8" description="True CE end velocity (plant state)" causality="output" variability="continuous" initial="calculated" declaredType="Velocity_m/s"/>
    <Float64 name="F_CE" valueReference="9" description="CE force as the load cell in the rope reads it (offset and noise included, last sample)" causality="output" variability="discrete" initial="calculated" declaredType="Force_N"/>
    <Float64 name="F_SE" valueReference="10" description="True rope tension k_SE max(0, l_CE - l_AE - l_SE0)" causality="output" variability="continuous" initial="calculated" declaredType="Force_N"/>
    <Float64 name="F_cmd" valueReference="11" description="Commanded rope force F_AE + F_PDE = (T_AE + T_PDE) / r_disc, eq. (4), after the torque limit" causality="output" variability="discrete" initial="calculated" declaredType="Force_N"/>
    <Float64 name="F_AE_cmd" valueReference="12" description="Commanded AE force q F_AE_max (A.4), after the torque limit" causality="output" variability="discrete" initial="calculated" declaredType="Force_N"/>
    <Float64 name="F_PDE_cmd" valueReference="13" description="Commanded PDE force d_PDE(F_CE) v_AE (A.1), (A.2) on the measured signals, after the torque limit" causality="output" variability="discrete" initial="calculated" declaredType="Force_N"/>
    <Float64 name="T_AE" valueReference="14" description="AE motor torque command (limited to +-T_max)" causality="output" variability="discrete" initial="calculated" declaredType="Torque_N.m"/>
    <Float64 name="T_PDE" valueReference="15" description="PDE motor torque command (limited to +-T_max)" causality="output" variability="discrete" initial="calculated" declaredType="Torque_N.m"/>
    <Float64 name="F_AE_max" valueReference="16" description="Maximum AE force F_AE,max of the law (rat gastrocnemius, Table 1)" causality="parameter" variability="fixed" initial="exact" declaredType="Force_N" min="0" start="13.4"/>
    <Float64 name="D_PDE_max" valueReference="17" description="Maximum PDE damping D_PDE,max (A.2), from (A.6) with B = 0.042 m/s" causality="parameter" variability="fixed" initial="exact" declaredType="Damping_N.s/m" min="0" start="382.85714285714283"/>
    <Float64 name="R_PDE" valueReference="18" description="Force-independent fraction R_PDE of the PDE damping (A.2), from (A.6) with A = 2.68 N" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" max="1" start="0.16666666666666666"/>
    <Float64 name="r_disc" valueReference="19" description="Disc radius r_disc (paper, section 2.3)" causality="parameter" variability="fixed" initial="exact" declaredType="Length_m" min="0" start="0.05"/>
    <Float64 name="J_disc" valueReference="20" description="Combined inertia of the two rotors and the disc (not in the paper: two EC-max 40 class rotors and a steel disc of 12 mm)" causality="parameter" variability="fixed" initial="exact" declaredType="Inertia_kg.m2" min="0" start="0.001"/>
    <Float64 name="T_max" valueReference="21" description="Torque limit of each motor (not in the paper: short-time torque of an EC-max 40 class motor)" causality="parameter" variability="fixed" initial="exact" declaredType="Torque_N.m" min="0" start="1"/>
    <Float64 name="b_disc" valueReference="22" description="Viscous friction of the disc at the rope (not in the paper)" causality="parameter" variability="fixed" initial="exact" declaredType="Damping_N.s/m" min="0" start="0.1"/>
    <Float64 name="f_coulomb" valueReference="23" description="Coulomb friction of the disc at the rope, f tanh(v / v_coulomb) (not in the paper: about 2 mN.m per motor)" causality="parameter" variability="fixed" initial="exact" declaredType="Force_N" min="0" start="0.08"/>
    <Float64 name="v_coulomb" valueReference="24" description="Velocity scale of the smoothed Coulomb friction" causality="parameter" variability="fixed" initial="exact" declaredType="Velocity_m/s" min="0" start="0.001"/>
    <Float64 name="k_SE" valueReference="25" description="SE spring stiffness (paper)" causality="parameter" variability="fixed" initial="exact" declaredType="Stiffness_N/m" min="0" start="2401"/>
    <Float64 name="l_SE0" valueReference="26" description="Unstretched SE length" causality="parameter" variability="fixed" initial="exact" declaredType="Length_m" min="0" start="0.1"/>
    <Float64 name="l_CE_start" valueReference="27" description="CE length at the start, SE unstretched" causality="parameter" variability="fixed" initial="exact" declaredType="Length_m" min="0" start="0.5"/>
    <Float64 name="m_load" valueReference="28" description="Mass moved with the CE end after release (clamp, magnet anchor, load-motor rotor and pulley at the rope); 0 = massless end" causality="parameter" variability="fixed" initial="exact" declaredType="Mass_kg" min="0" start="0.02"/>
    <Float64 name="c_load" valueReference="29" description="Viscous damping of the load path to the frame (load motor, rope); ignored with a massless end" causality="parameter" variability="fixed" initial="exact" declaredType="Damping_N.s/m" min="0" start="2"/>
    <Float64 name="r_load" valueReference="30" description="Pulley radius of the load motor that carries the y2 encoder (not in the paper)" causality="parameter" variability="fixed" initial="exact" declaredType="Length_m" min="0" start="0.05"/>
    <Float64 name="dt_sample" valueReference="31" description="Sampling period of the controller and the data acquisition (paper: 1 kHz)" causality="parameter" variability="fixed" initial="exact" declaredType="Time_s_ms" min="0" start="0.001"/>
    <Float64 name="sigma_cell" valueReference="32" description="Load-cell noise, standard deviation per sample (not in the paper)" causality="parameter" variability="fixed" initial="exact" declaredType="Force_N" min="0" start="0.03"/>
    <Float64 name="sigma_torque_gain" valueReference="33" description="Trial-to-trial relative error of the AE/PDE motor torque" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" start="0.01"/>
    <Float64 name="sigma_friction" valueReference="34" description="Trial-to-trial relative spread of the disc friction" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" start="0.2"/>
    <Float64 name="sigma_load_gain" valueReference="35" description="Trial-to-trial relative error of the load motor force" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" start="0.01"/>
    <Float64 name="sigma_load_offset" valueReference="36" description="Trial-to-trial offset of the load motor force" causality="parameter" variability="fixed" initial="exact" declaredType="Force_N" min="0" start="0.02"/>
    <Float64 name="sigma_cell_offset" valueReference="37" description="Trial-to-trial load-cell offset (tare drift)" causality="parameter" variability="fixed" initial="exact" declaredType="Force_N" min="0" start="0.02"/>
    <Float64 name="t_QR" valueReference="38" description="Release time of the electromagnet (paper: 3 s); must not lie before the start time" causality="parameter" variability="fixed" initial="exact" declaredType="Time_s" start="3"/>
    <Int32 name="encoder_ppr" valueReference="39" description="Encoder pulses per revolution (paper: 5000); 0 = no quantization" causality="parameter" variability="fixed" initial="exact" min="0" max="1000000" start="5000"/>
    <Int32 name="quadrature" valueReference="40" description="Quadrature decoding factor (counts per pulse: 1, 2 or 4)" causality="parameter" variability="fixed" initial="exact" min="1" max="4" start="4"/>
    <Int32 name="n_diff_ctrl" valueReference="41" description="The controller's v_AE: backward difference of y1 over this many samples" causality="parameter" variability="fixed" initial="exact" min="1" max="1000" start="2"/>
    <Int32 name="n_slope" valueReference="42" description="Samples in the least-squares slope that gives the reported v_CE and v_AE" causality="parameter" variability="fixed" initial="exact" min="2" max="100000" start="20"/>
    <Int32 name="seed" valueReference="43" description="Seed of the trial-to-trial variation and of the load-cell noise (SplitMix64)" causality="parameter" variability="fixed" initial="exact" min="-2147483648" max="2147483647" start="1"/>
    <Int32 name="saturated_samples" valueReference="44" description="Number of samples so far at which a torque command was limited to T_max" causality="output" variability="discrete" initial="calculated" min="0" max="2147483647"/>
    <Boolean name="ideal" valueReference="45" description="Theory check: no inertia, massless end, no friction, no quantization, no noise, no variation" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Boolean name="saturated" valueReference="46" description="A torque command was limited to T_max at the last sample" causality="output" variability="discrete" initial="calculated"/>
    <Boolean name="released" valueReference="47" description="The electromagnet has released the CE end" causality="output" variability="discrete" initial="calculated"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2" dependencies="" dependenciesKind=""/>
    <Output valueReference="3" dependencies="" dependenciesKind=""/>
    <Output valueReference="4" dependencies="" dependenciesKind=""/>
    <Output valueReference="5" dependencies="" dependenciesKind=""/>
    <Output valueReference="6" dependencies="" dependenciesKind=""/>
    <Output valueReference="7" dependencies="" dependenciesKind=""/>
    <Output valueReference="8" dependencies="" dependenciesKind=""/>
    <Output valueReference="9" dependencies="" dependenciesKind=""/>
    <Output valueReference="10" dependencies="" dependenciesKind=""/>
    <Output valueReference="11" dependencies="" dependenciesKind=""/>
    <Output valueReference="12" dependencies="" dependenciesKind=""/>
    <Output valueReference="13" dependencies="" dependenciesKind=""/>
    <Output valueReference="14" dependencies="" dependenciesKind=""/>
    <Output valueReference="15" dependencies="" dependenciesKind=""/>
    <Output valueReference="44" dependencies="" dependenciesKind=""/>
    <Output valueReference="46" dependencies="" dependenciesKind=""/>
    <Output valueReference="47" dependencies="" dependenciesKind=""/>
    <InitialUnknown valueReference="2" dependencies="0 1 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="3" dependencies="0 1 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="4" dependencies="0 1 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="5" dependencies="0 1 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="6" dependencies="0 1 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="7" dependencies="0 1 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="8" dependencies="0 1 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="9" dependencies="0 1 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="10" dependencies="0 1 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="11" dependencies="0 1 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="12" dependencies="0 1 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="13" dependencies="0 1 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="14" dependencies="0 1 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="15" dependencies="0 1 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="44" dependencies="0 1 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="46" dependencies="0 1 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="47" dependencies="0 1 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
  </ModelStructure>
</fmiModelDescription>
