<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated from the variable table of muscle by fmi_export; do not edit by hand. -->
<fmiModelDescription fmiVersion="3.0" modelName="muscle" instantiationToken="{6a1c3f0e-2b7d-4c55-9f0e-56dfc8d93725}" description="Muscle-tendon unit of Haeufle et al. 2014 (CE, PEE, SEE, SDE, eccentric branch) with Hatze activation; Table 2 of Schmitt et al. 2013" author="The hill_cosim authors" version="0.1.0" copyright="Copyright 2026 The hill_cosim authors" license="MIT OR Apache-2.0" generationTool="hill_cosim fmi_export 0.1.0" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="muscle" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="muscle" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="1"><BaseUnit /></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="l/mol"><BaseUnit mol="-1" m="3" factor="0.001"/></Unit>
    <Unit name="m"><BaseUnit m="1"/><DisplayUnit name="mm" factor="1000"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="mol/l"><BaseUnit mol="1" m="-3" factor="1000"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="Dimensionless_1" unit="1"/>
    <Float64Type name="Rate_1/s" unit="1/s"/>
    <Float64Type name="Force_N" unit="N"/>
    <Float64Type name="InverseConcentration_l/mol" unit="l/mol"/>
    <Float64Type name="Length_m" unit="m"/>
    <Float64Type name="Length_m_mm" unit="m" displayUnit="mm"/>
    <Float64Type name="Length_m_mm_nominal0.1" unit="m" displayUnit="mm" nominal="0.1"/>
    <Float64Type name="Velocity_m/s" unit="m/s"/>
    <Float64Type name="Acceleration_m/s2" unit="m/s2"/>
    <Float64Type name="Concentration_mol/l" unit="mol/l"/>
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
    <Float64 name="time" valueReference="49" description="Simulation time (the independent variable)" causality="independent" variability="continuous"/>
    <Float64 name="u" valueReference="0" description="Neural stimulation u in [0, 1] (input of Hatze's activation dynamics dgamma/dt = m (u - gamma)); default 1 against the resting gamma_start: an isometric contraction" causality="input" variability="continuous" declaredType="Dimensionless_1" min="0" max="1" start="1"/>
    <Float64 name="l_MTC" valueReference="1" description="Muscle-tendon unit length; between communication points it moves with v_MTC (first-order hold)" causality="input" variability="continuous" declaredType="Length_m_mm" min="0" start="0.34"/>
    <Float64 name="v_MTC" valueReference="2" description="Muscle-tendon unit velocity dl_MTC/dt (negative = shortening)" causality="input" variability="continuous" declaredType="Velocity_m/s" start="0"/>
    <Float64 name="F_MTC" valueReference="3" description="MTC force F_MTC = F_SEE + F_SDE" causality="output" variability="continuous" initial="calculated" declaredType="Force_N"/>
    <Float64 name="l_CE" valueReference="4" description="Contractile element length (state)" causality="output" variability="continuous" initial="calculated" declaredType="Length_m_mm_nominal0.1"/>
    <Float64 name="v_CE" valueReference="5" description="CE velocity from the force balance F_SEE + F_SDE = F_CE + F_PEE (negative = shortening)" causality="output" variability="continuous" initial="calculated" declaredType="Velocity_m/s" derivative="4"/>
    <Float64 name="q" valueReference="6" description="Activation q = (q0 + (rho gamma)^nu) / (1 + (rho gamma)^nu) (Hatze)" causality="output" variability="continuous" initial="calculated" declaredType="Dimensionless_1"/>
    <Float64 name="gamma" valueReference="7" description="Hatze activation state (normalised Ca2+ concentration, state)" causality="output" variability="continuous" initial="calculated" declaredType="Dimensionless_1"/>
    <Float64 name="F_SEE" valueReference="8" description="Serial elastic element (tendon) force" causality="output" variability="continuous" initial="calculated" declaredType="Force_N"/>
    <Float64 name="F_PEE" valueReference="9" description="Parallel elastic element force" causality="output" variability="continuous" initial="calculated" declaredType="Force_N"/>
    <Float64 name="F_CE" valueReference="10" description="Contractile element force (concentric or eccentric Hill relation)" causality="output" variability="continuous" initial="calculated" declaredType="Force_N"/>
    <Float64 name="F_SDE" valueReference="11" description="Serial damping element force" causality="output" variability="continuous" initial="calculated" declaredType="Force_N"/>
    <Float64 name="F_isom" valueReference="12" description="Force-length relation F_isom(l_CE)" causality="output" variability="continuous" initial="calculated" declaredType="Dimensionless_1"/>
    <Float64 name="l_SEE" valueReference="13" description="SEE length |l_MTC - l_CE|" causality="output" variability="continuous" initial="calculated" declaredType="Length_m_mm"/>
    <Float64 name="l_CE_opt" valueReference="14" description="Optimal CE length l_CE,opt (Table 2)" causality="parameter" variability="fixed" initial="exact" declaredType="Length_m" min="0" start="0.1"/>
    <Float64 name="F_max" valueReference="15" description="Maximum isometric CE force F_max (Table 2)" causality="parameter" variability="fixed" initial="exact" declaredType="Force_N" min="0" start="10000"/>
    <Float64 name="dW_asc" valueReference="16" description="Width of the ascending limb of F_isom (Table 2: dW)" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" start="0.57"/>
    <Float64 name="dW_des" valueReference="17" description="Width of the descending limb of F_isom (Table 2: dW)" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" start="0.57"/>
    <Float64 name="nu_asc" valueReference="18" description="Exponent of the ascending limb of F_isom (Table 2: nu_CE)" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" start="4"/>
    <Float64 name="nu_des" valueReference="19" description="Exponent of the descending limb of F_isom (Table 2: nu_CE)" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" start="4"/>
    <Float64 name="A_rel0" valueReference="20" description="Hill parameter A_rel,0 relative to F_max (Table 2)" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" start="0.25"/>
    <Float64 name="B_rel0" valueReference="21" description="Hill parameter B_rel,0 relative to l_CE,opt (Table 2)" causality="parameter" variability="fixed" initial="exact" declaredType="Rate_1/s" min="0" start="2.25"/>
    <Float64 name="l_SEE0" valueReference="22" description="SEE slack length l_SEE,0 (Table 2)" causality="parameter" variability="fixed" initial="exact" declaredType="Length_m" min="0" start="0.23"/>
    <Float64 name="dU_SEE_nll" valueReference="23" description="Relative SEE stretch at the end of its non-linear part (Table 2: dU_SEE,nll)" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" start="0.1825"/>
    <Float64 name="dU_SEE_l" valueReference="24" description="Relative SEE stretch of the linear part per dF_SEE0 (Table 2: dU_SEE,l)" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" start="0.073"/>
    <Float64 name="dF_SEE0" valueReference="25" description="SEE force at the end of its non-linear part (Table 2: dF_SEE,0)" causality="parameter" variability="fixed" initial="exact" declaredType="Force_N" min="0" start="10000"/>
    <Float64 name="D_SE" valueReference="26" description="Dimensionless SDE damping D_SE (Table 2); d_SE,max = D_SE F_max A_rel0 / (l_CE_opt B_rel0)" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" start="0.3"/>
    <Float64 name="R_SE" valueReference="27" description="Force-independent fraction R_SE of the SDE damping (Table 2)" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" max="1" start="0.01"/>
    <Float64 name="F_ecc" valueReference="28" description="Eccentric force limit relative to q F_isom F_max (Haeufle 2014); &gt; 1" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="1" start="1.5"/>
    <Float64 name="S_ecc" valueReference="29" description="Ratio of eccentric to concentric slope of F_CE(v_CE) at v_CE = 0 (Haeufle 2014)" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" start="2"/>
    <Float64 name="L_PEE0" valueReference="30" description="PEE slack length relative to l_CE_opt (Haeufle 2014)" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" start="0.9"/>
    <Float64 name="nu_PEE" valueReference="31" description="Exponent of the PEE force-length relation (Haeufle 2014)" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" start="2.5"/>
    <Float64 name="F_PEE_rel" valueReference="32" description="F_PEE of Haeufle 2014: PEE force at l_CE = (1 + dW_des) l_CE_opt relative to F_max" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" start="2"/>
    <Float64 name="hatze_m" valueReference="33" description="Hatze activation rate constant m (Haeufle 2014)" causality="parameter" variability="fixed" initial="exact" declaredType="Rate_1/s" min="0" start="11.3"/>
    <Float64 name="hatze_c" valueReference="34" description="Hatze constant c (Haeufle 2014)" causality="parameter" variability="fixed" initial="exact" declaredType="Concentration_mol/l" min="0" start="0.000137"/>
    <Float64 name="hatze_eta" valueReference="35" description="Hatze constant eta (Haeufle 2014)" causality="parameter" variability="fixed" initial="exact" declaredType="InverseConcentration_l/mol" min="0" start="52700"/>
    <Float64 name="hatze_k" valueReference="36" description="Hatze length constant k (Haeufle 2014); l_CE must stay below k l_CE_opt" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="1" start="2.9"/>
    <Float64 name="hatze_q0" valueReference="37" description="Hatze minimum activation q0 (Haeufle 2014)" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" max="1" start="0.005"/>
    <Float64 name="hatze_nu" valueReference="38" description="Hatze exponent nu (Haeufle 2014)" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" start="3"/>
    <Float64 name="l_CE_start" valueReference="39" description="Initial l_CE when init_equilibrium = false (ignored otherwise); must lie in (0, min(l_MTC, hatze_k l_CE_opt))" causality="parameter" variability="fixed" initial="exact" declaredType="Length_m_mm" min="0" start="0.1"/>
    <Float64 name="rtol" valueReference="40" description="Relative tolerance of the internal Dormand-Prince 5(4) substeps" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="1e-14" max="0.001" start="1e-10"/>
    <Float64 name="atol" valueReference="41" description="Absolute tolerance of the internal substeps (m for l_CE, 1 for gamma)" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="1e-16" max="0.001" start="1e-12"/>
    <Float64 name="a_MTC" valueReference="42" description="Muscle-tendon unit acceleration dv_MTC/dt at the communication point; over a step l_MTC and v_MTC then move with it (second-order hold of l_MTC, first-order of v_MTC; 0: v_MTC held, l_MTC linear)" causality="input" variability="continuous" declaredType="Acceleration_m/s2" start="0"/>
    <Float64 name="gamma_start" valueReference="43" description="Activation state gamma at the start time (with init_equilibrium the static equilibrium is solved at it), unless gamma_start_is_u; default 0.01, a resting muscle" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" max="1" start="0.01"/>
    <Int32 name="numerical_events" valueReference="44" description="Numerical events so far (negative discriminant, degenerate or branch-mismatch v_CE solutions); each step that meets one returns a warning status" causality="output" variability="discrete" initial="calculated" min="0" max="2147483647"/>
    <Boolean name="init_equilibrium" valueReference="45" description="true: the initial l_CE is calculated from the static equilibrium F_SEE = q F_max F_isom + F_PEE at the initial l_MTC and gamma (gamma_start, or u with gamma_start_is_u); false: l_CE = l_CE_start" causality="parameter" variability="fixed" initial="exact" start="true"/>
    <Boolean name="interpolate_u" valueReference="46" description="false: u held over each step; true: u set before a step is its value at the end of the step and moves linearly from the previous step's value (for a Gauss-Seidel master that steps the controller first)" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Boolean name="gamma_start_is_u" valueReference="47" description="true: gamma starts at the input u at initialization instead of gamma_start (a muscle in equilibrium with its stimulation; the experiments use it)" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Float64 name="der(gamma)" valueReference="48" description="Hatze dgamma/dt = m (u - gamma) for the stimulation as set (the derivative of the Model Exchange state gamma)" causality="local" variability="continuous" initial="calculated" declaredType="Rate_1/s" derivative="7"/>
    <Float64 name="z_slack" valueReference="50" description="Event indicator l_SEE - l_SEE0: the slack tendon (F_SEE = 0 below)" causality="local" variability="continuous"/>
    <Float64 name="z_nll" valueReference="51" description="Event indicator l_SEE - l_nll: the end of the SEE's non-linear part" causality="local" variability="continuous"/>
    <Float64 name="z_opt" valueReference="52" description="Event indicator l_CE - l_CE_opt: the limbs of F_isom (and L_A of A_rel)" causality="local" variability="continuous"/>
    <Float64 name="z_pee" valueReference="53" description="Event indicator l_CE - L_PEE0 l_CE_opt: the PEE slack length" causality="local" variability="continuous"/>
    <Float64 name="z_v_CE" valueReference="54" description="Event indicator v_CE: the switch between the concentric and the eccentric Hill relation" causality="local" variability="continuous"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies="1 2 4 7 14 15 22" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="4" dependencies="4" dependenciesKind="dependent"/>
    <Output valueReference="5" dependencies="1 2 4 7 14 15 22" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="6" dependencies="4 7 14" dependenciesKind="dependent dependent dependent"/>
    <Output valueReference="7" dependencies="7" dependenciesKind="dependent"/>
    <Output valueReference="8" dependencies="1 4 22" dependenciesKind="dependent dependent dependent"/>
    <Output valueReference="9" dependencies="4 14 15" dependenciesKind="dependent dependent dependent"/>
    <Output valueReference="10" dependencies="1 2 4 7 14 15 22" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="11" dependencies="1 2 4 7 14 15 22" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="12" dependencies="4 14" dependenciesKind="dependent dependent"/>
    <Output valueReference="13" dependencies="1 4" dependenciesKind="dependent dependent"/>
    <Output valueReference="44" dependencies="4 7" dependenciesKind="dependent dependent"/>
    <ContinuousStateDerivative valueReference="5" dependencies="1 2 4 7 14 15 22" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="48" dependencies="0 7" dependenciesKind="dependent dependent"/>
    <InitialUnknown valueReference="3" dependencies="0 1 2 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 43 45 46 47" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="4" dependencies="0 1 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 43 45 46 47" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="5" dependencies="0 1 2 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 43 45 46 47" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="6" dependencies="0 1 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 43 45 46 47" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="7" dependencies="0 1 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 43 45 46 47" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="8" dependencies="0 1 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 43 45 46 47" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="9" dependencies="0 1 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 43 45 46 47" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="10" dependencies="0 1 2 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 43 45 46 47" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="11" dependencies="0 1 2 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 43 45 46 47" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="12" dependencies="0 1 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 43 45 46 47" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="13" dependencies="0 1 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 43 45 46 47" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="44" dependencies="0 1 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 43 45 46 47" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="48" dependencies="0 1 2 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 45 46 47" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <EventIndicator valueReference="50" dependencies="1 2 4 7" dependenciesKind="dependent dependent dependent dependent"/>
    <EventIndicator valueReference="51" dependencies="1 2 4 7" dependenciesKind="dependent dependent dependent dependent"/>
    <EventIndicator valueReference="52" dependencies="1 2 4 7" dependenciesKind="dependent dependent dependent dependent"/>
    <EventIndicator valueReference="53" dependencies="1 2 4 7" dependenciesKind="dependent dependent dependent dependent"/>
    <EventIndicator valueReference="54" dependencies="1 2 4 7" dependenciesKind="dependent dependent dependent dependent"/>
  </ModelStructure>
</fmiModelDescription>
