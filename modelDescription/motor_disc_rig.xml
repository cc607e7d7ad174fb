<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated from the variable table of motor_disc_rig by fmi_export; do not edit by hand. -->
<fmiModelDescription fmiVersion="2.0" modelName="motor_disc_rig" guid="{6a1c3f0e-2b7d-4c55-9f0e-7b08b775acf0}" description="Motor-disc rig of Schmitt et al. 2013 (section 2.3, Fig. 1b): AE and PDE motors on one disc, SE spring, electromagnet, load motor, encoders, load cell, with its 1 kHz AE/PDE controller" author="The hill_cosim authors" version="0.1.0" copyright="Copyright 2026 The hill_cosim authors" license="MIT OR Apache-2.0" generationTool="hill_cosim fmi_export 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="motor_disc_rig" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
  <LogCategories>
    <Category name="logEvents" description="Events: initialization results, releases, saturations, termination"/>
    <Category name="logStatusWarning" description="Messages of calls that return fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages of calls that return fmi2Discard"/>
    <Category name="logStatusError" description="Messages of calls that return fmi2Error"/>
    <Category name="logStatusFatal" description="Messages of calls that return fmi2Fatal"/>
    <Category name="logAll" description="Every message, including each call"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="3.5" stepSize="0.005"/>
  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="activation" valueReference="0" description="AE activation q in [0, 1], sampled by the 1 kHz controller; F_AE = q F_AE_max (A.4)" causality="input" variability="continuous"><Real unit="1" min="0" max="1" start="1"/></ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="F_ext" valueReference="1" description="Set force of the load motor on the CE end after the release at t_QR (pulls the CE longer)" causality="input" variability="continuous"><Real unit="N" min="0" start="5"/></ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="y1" valueReference="2" description="AE/PDE length y1 = l_AE as the disc encoder reads it (quantized, last sample)" causality="output" variability="discrete" initial="calculated"><Real unit="m" displayUnit="mm"/></ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="y2" valueReference="3" description="CE length y2 = l_CE as the load-motor encoder reads it (quantized, last sample)" causality="output" variability="discrete" initial="calculated"><Real unit="m" displayUnit="mm"/></ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="l_AE" valueReference="4" description="True AE/PDE length (plant state)" causality="output" variability="continuous" initial="calculated"><Real unit="m" displayUnit="mm"/></ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="l_CE" valueReference="5" description="True CE length (plant state)" causality="output" variability="continuous" initial="calculated"><Real unit="m" displayUnit="mm"/></ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="v_CE" valueReference="6" description="CE velocity as the rig measures it: least-squares slope of the y2 encoder over the last n_slope samples (negative = shortening)" causality="output" variability="discrete" initial="calculated"><Real unit="m/s"/></ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="v_AE" valueReference="7" description="AE velocity: least-squares slope of the y1 encoder over the last n_slope samples" causality="output" variability="discrete" initial="calculated"><Real unit="m/s"/></ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="v_CE_true" valueReference="8" description="True CE end velocity (plant state)" causality="output" variability="continuous" initial="calculated"><Real unit="m/s"/></ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="F_CE" valueReference="9" description="CE force as the load cell in the rope reads it (offset and noise included, last sample)" causality="output" variability="discrete" initial="calculated"><Real unit="N"/></ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="F_SE" valueReference="10" description="True rope tension k_SE max(0, l_CE - l_AE - l_SE0)" causality="output" variability="continuous" initial="calculated"><Real unit="N"/></ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="F_cmd" valueReference="11" description="Commanded rope force F_AE + F_PDE = (T_AE + T_PDE) / r_disc, eq. (4), after the torque limit" causality="output" variability="discrete" initial="calculated"><Real unit="N"/></ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="F_AE_cmd" valueReference="12" description="Commanded AE force q F_AE_max (A.4), after the torque limit" causality="output" variability="discrete" initial="calculated"><Real unit="N"/></ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="F_PDE_cmd" valueReference="13" description="Commanded PDE force d_PDE(F_CE) v_AE (A.1), (A.2) on the measured signals, after the torque limit" causality="output" variability="discrete" initial="calculated"><Real unit="N"/></ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="T_AE" valueReference="14" description="AE motor torque command (limited to +-T_max)" causality="output" variability="discrete" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 16 -->
    <ScalarVariable name="T_PDE" valueReference="15" description="PDE motor torque command (limited to +-T_max)" causality="output" variability="discrete" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 17 -->
    <ScalarVariable name="F_AE_max" valueReference="16" description="Maximum AE force F_AE,max of the law (rat gastrocnemius, Table 1)" causality="parameter" variability="fixed" initial="exact"><Real unit="N" min="0" start="13.4"/></ScalarVariable>
    <!-- 18 -->
    <ScalarVariable name="D_PDE_max" valueReference="17" description="Maximum PDE damping D_PDE,max (A.2), from (A.6) with B = 0.042 m/s" causality="parameter" variability="fixed" initial="exact"><Real unit="N.s/m" min="0" start="382.85714285714283"/></ScalarVariable>
    <!-- 19 -->
    <ScalarVariable name="R_PDE" valueReference="18" description="Force-independent fraction R_PDE of the PDE damping (A.2), from (A.6) with A = 2.68 N" causality="parameter" variability="fixed" initial="exact"><Real unit="1" min="0" max="1" start="0.16666666666666666"/></ScalarVariable>
    <!-- 20 -->
    <ScalarVariable name="r_disc" valueReference="19" description="Disc radius r_disc (paper, section 2.3)" causality="parameter" variability="fixed" initial="exact"><Real unit="m" min="0" start="0.05"/></ScalarVariable>
    <!-- 21 -->
    <ScalarVariable name="J_disc" valueReference="20" description="Combined inertia of the two rotors and the disc (not in the paper: two EC-max 40 class rotors and a steel disc of 12 mm)" causality="parameter" variability="fixed" initial="exact"><Real unit="kg.m2" min="0" start="0.001"/></ScalarVariable>
    <!-- 22 -->
    <ScalarVariable name="T_max" valueReference="21" description="Torque limit of each motor (not in the paper: short-time torque of an EC-max 40 class motor)" causality="parameter" variability="fixed" initial="exact"><Real unit="N.m" min="0" start="1"/></ScalarVariable>
    <!-- 23 -->
    <ScalarVariable name="b_disc" valueReference="22" description="Viscous friction of the disc at the rope (not in the paper)" causality="parameter" variability="fixed" initial="exact"><Real unit="N.s/m" min="0" start="0.1"/></ScalarVariable>
    <!-- 24 -->
    <ScalarVariable name="f_coulomb" valueReference="23" description="Coulomb friction of the disc at the rope, f tanh(v / v_coulomb) (not in the paper: about 2 mN.m per motor)" causality="parameter" variability="fixed" initial="exact"><Real unit="N" min="0" start="0.08"/></ScalarVariable>
    <!-- 25 -->
    <ScalarVariable name="v_coulomb" valueReference="24" description="Velocity scale of the smoothed Coulomb friction" causality="parameter" variability="fixed" initial="exact"><Real unit="m/s" min="0" start="0.001"/></ScalarVariable>
    <!-- 26 -->
    <ScalarVariable name="k_SE" valueReference="25" description="SE spring stiffness (paper)" causality="parameter" variability="fixed" initial="exact"><Real unit="N/m" min="0" start="2401"/></ScalarVariable>
    <!-- 27 -->
    <ScalarVariable name="l_SE0" valueReference="26" description="Unstretched SE length" causality="parameter" variability="fixed" initial="exact"><Real unit="m" min="0" start="0.1"/></ScalarVariable>
    <!-- 28 -->
    <ScalarVariable name="l_CE_start" valueReference="27" description="CE length at the start, SE unstretched" causality="parameter" variability="fixed" initial="exact"><Real unit="m" min="0" start="0.5"/></ScalarVariable>
    <!-- 29 -->
    <ScalarVariable name="m_load" valueReference="28" description="Mass moved with the CE end after release (clamp, magnet anchor, load-motor rotor and pulley at the rope); 0 = massless end" causality="parameter" variability="fixed" initial="exact"><Real unit="kg" min="0" start="0.02"/></ScalarVariable>
    <!-- 30 -->
    <ScalarVariable name="c_load" valueReference="29" description="Viscous damping of the load path to the frame (load motor, rope); ignored with a massless end" causality="parameter" variability="fixed" initial="exact"><Real unit="N.s/m" min="0" start="2"/></ScalarVariable>
    <!-- 31 -->
    <ScalarVariable name="r_load" valueReference="30" description="Pulley radius of the load motor that carries the y2 encoder (not in the paper)" causality="parameter" variability="fixed" initial="exact"><Real unit="m" min="0" start="0.05"/></ScalarVariable>
    <!-- 32 -->
    <ScalarVariable name="dt_sample" valueReference="31" description="Sampling period of the controller and the data acquisition (paper: 1 kHz)" causality="parameter" variability="fixed" initial="exact"><Real unit="s" displayUnit="ms" min="0" start="0.001"/></ScalarVariable>
    <!-- 33 -->
    <ScalarVariable name="sigma_cell" valueReference="32" description="Load-cell noise, standard deviation per sample (not in the paper)" causality="parameter" variability="fixed" initial="exact"><Real unit="N" min="0" start="0.03"/></ScalarVariable>
    <!-- 34 -->
    <ScalarVariable name="sigma_torque_gain" valueReference="33" description="Trial-to-trial relative error of the AE/PDE motor torque" causality="parameter" variability="fixed" initial="exact"><Real unit="1" min="0" start="0.01"/></ScalarVariable>
    <!-- 35 -->
    <ScalarVariable name="sigma_friction" valueReference="34" description="Trial-to-trial relative spread of the disc friction" causality="parameter" variability="fixed" initial="exact"><Real unit="1" min="0" start="0.2"/></ScalarVariable>
    <!-- 36 -->
    <ScalarVariable name="sigma_load_gain" valueReference="35" description="Trial-to-trial relative error of the load motor force" causality="parameter" variability="fixed" initial="exact"><Real unit="1" min="0" start="0.01"/></ScalarVariable>
    <!-- 37 -->
    <ScalarVariable name="sigma_load_offset" valueReference="36" description="Trial-to-trial offset of the load motor force" causality="parameter" variability="fixed" initial="exact"><Real unit="N" min="0" start="0.02"/></ScalarVariable>
    <!-- 38 -->
    <ScalarVariable name="sigma_cell_offset" valueReference="37" description="Trial-to-trial load-cell offset (tare drift)" causality="parameter" variability="fixed" initial="exact"><Real unit="N" min="0" start="0.02"/></ScalarVariable>
    <!-- 39 -->
    <ScalarVariable name="t_QR" valueReference="38" description="Release time of the electromagnet (paper: 3 s); must not lie before the start time" causality="parameter" variability="fixed" initial="exact"><Real unit="s" start="3"/></ScalarVariable>
    <!-- 40 -->
    <ScalarVariable name="encoder_ppr" valueReference="39" description="Encoder pulses per revolution (paper: 5000); 0 = no quantization" causality="parameter" variability="fixed" initial="exact"><Integer min="0" max="1000000" start="5000"/></ScalarVariable>
    <!-- 41 -->
    <ScalarVariable name="quadrature" valueReference="40" description="Quadrature decoding factor (counts per pulse: 1, 2 or 4)" causality="parameter" variability="fixed" initial="exact"><Integer min="1" max="4" start="4"/></ScalarVariable>
    <!-- 42 -->
    <ScalarVariable name="n_diff_ctrl" valueReference="41" description="The controller's v_AE: backward difference of y1 over this many samples" causality="parameter" variability="fixed" initial="exact"><Integer min="1" max="1000" start="2"/></ScalarVariable>
    <!-- 43 -->
    <ScalarVariable name="n_slope" valueReference="42" description="Samples in the least-squares slope that gives the reported v_CE and v_AE" causality="parameter" variability="fixed" initial="exact"><Integer min="2" max="100000" start="20"/></ScalarVariable>
    <!-- 44 -->
    <ScalarVariable name="seed" valueReference="43" description="Seed of the trial-to-trial variation and of the load-cell noise (SplitMix64)" causality="parameter" variability="fixed" initial="exact"><Integer min="-2147483648" max="2147483647" start="1"/></ScalarVariable>
    <!-- 45 -->
    <ScalarVariable name="saturated_samples" valueReference="44" description="Number of samples so far at which a torque command was limited to T_max" causality="output" variability="discrete" initial="calculated"><Integer min="0" max="2147483647"/></ScalarVariable>
    <!-- 46 -->
    <ScalarVariable name="ideal" valueReference="45" description="Theory check: no inertia, massless end, no friction, no quantization, no noise, no variation" causality="parameter" variability="fixed" initial="exact"><Boolean start="false"/></ScalarVariable>
    <!-- 47 -->
    <ScalarVariable name="saturated" valueReference="46" description="A torque command was limited to T_max at the last sample" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 48 -->
    <ScalarVariable name="released" valueReference="47" description="The electromagnet has released the CE end" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="" dependenciesKind=""/>
      <Unknown index="4" dependencies="" dependenciesKind=""/>
      <Unknown index="5" dependencies="" dependenciesKind=""/>
      <Unknown index="6" dependencies="" dependenciesKind=""/>
      <Unknown index="7" dependencies="" dependenciesKind=""/>
      <Unknown index="8" dependencies="" dependenciesKind=""/>
      <Unknown index="9" dependencies="" dependenciesKind=""/>
      <Unknown index="10" dependencies="" dependenciesKind=""/>
      <Unknown index="11" dependencies="" dependenciesKind=""/>
      <Unknown index="12" dependencies="" dependenciesKind=""/>
      <Unknown index="13" dependencies="" dependenciesKind=""/>
      <Unknown index="14" dependencies="" dependenciesKind=""/>
      <Unknown index="15" dependencies="" dependenciesKind=""/>
      <Unknown index="16" dependencies="" dependenciesKind=""/>
      <Unknown index="45" dependencies="" dependenciesKind=""/>
      <Unknown index="47" dependencies="" dependenciesKind=""/>
      <Unknown index="48" dependencies="" dependenciesKind=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3" dependencies="1 2 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 46" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="4" dependencies="1 2 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 46" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="5" dependencies="1 2 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 46" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="6" dependencies="1 2 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 46" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="7" dependencies="1 2 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 46" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="8" dependencies="1 2 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 46" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="9" dependencies="1 2 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 46" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="10" dependencies="1 2 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 46" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="11" dependencies="1 2 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 46" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="12" dependencies="1 2 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 46" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="13" dependencies="1 2 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 46" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="14" dependencies="1 2 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 46" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="15" dependencies="1 2 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 46" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="16" dependencies="1 2 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 46" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="45" dependencies="1 2 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 46" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="47" dependencies="1 2 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 46" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="48" dependencies="1 2 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 46" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
