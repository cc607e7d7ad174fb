<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated from the variable table of contractile_element by fmi_export; do not edit by hand. -->
<fmiModelDescription fmiVersion="3.0" modelName="contractile_element" instantiationToken="{6a1c3f0e-2b7d-4c55-9f0e-e5e2d3077a7f}" description="Contractile element of Schmitt et al. 2013 (appendix A): active element, force-dependent parallel damper, serial element" author="The hill_cosim authors" version="0.1.0" copyright="Copyright 2026 The hill_cosim authors" license="MIT OR Apache-2.0" generationTool="hill_cosim fmi_export 0.1.0" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="contractile_element" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="contractile_element" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="1"><BaseUnit /></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/><DisplayUnit name="mm" factor="1000"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="Dimensionless_1" unit="1"/>
    <Float64Type name="Force_N" unit="N"/>
    <Float64Type name="Damping_N.s/m" unit="N.s/m"/>
    <Float64Type name="Stiffness_N/m" unit="N/m"/>
    <Float64Type name="Mass_kg" unit="kg"/>
    <Float64Type name="Length_m" unit="m"/>
    <Float64Type name="Length_m_mm_nominal0.1" unit="m" displayUnit="mm" nominal="0.1"/>
    <Float64Type name="Velocity_m/s" unit="m/s"/>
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
    <Float64 name="activation" valueReference="0" description="AE activation q in [0, 1]; F_AE = q F_AE_max (A.4)" causality="input" variability="continuous" declaredType="Dimensionless_1" min="0" max="1" start="1"/>
    <Float64 name="F_ext" valueReference="1" description="External force on the CE end after release (pulls the CE longer)" causality="input" variability="continuous" declaredType="Force_N" min="0" start="5"/>
    <Float64 name="F_CE" valueReference="2" description="CE force F_CE = F_SE = F_AE + F_PDE (2)" causality="output" variability="continuous" initial="calculated" declaredType="Force_N"/>
    <Float64 name="v_CE" valueReference="3" description="CE velocity dl_CE/dt (negative = shortening)" causality="output" variability="continuous" initial="calculated" declaredType="Velocity_m/s" derivative="4"/>
    <Float64 name="l_CE" valueReference="4" description="CE length y2" causality="output" variability="continuous" initial="calculated" declaredType="Length_m_mm_nominal0.1"/>
    <Float64 name="l_AE" valueReference="5" description="AE/PDE length y1 = l_CE - l_SE (3)" causality="output" variability="continuous" initial="calculated" declaredType="Length_m_mm_nominal0.1"/>
    <Float64 name="F_AE" valueReference="6" description="AE force q F_AE_max (A.4)" causality="output" variability="continuous" initial="calculated" declaredType="Force_N"/>
    <Float64 name="F_PDE" valueReference="7" description="PDE force d_PDE dl_AE/dt (A.1)" causality="output" variability="continuous" initial="calculated" declaredType="Force_N"/>
    <Float64 name="v_AE" valueReference="8" description="AE/PDE velocity dl_AE/dt" causality="output" variability="continuous" initial="calculated" declaredType="Velocity_m/s" derivative="5"/>
    <Float64 name="d_PDE" valueReference="9" description="PDE damping coefficient d_PDE(F_CE) (A.2)" causality="output" variability="continuous" initial="calculated" declaredType="Damping_N.s/m"/>
    <Float64 name="F_AE_max" valueReference="10" description="Maximum AE force F_AE,max (rat gastrocnemius, Table 1)" causality="parameter" variability="fixed" initial="exact" declaredType="Force_N" min="0" start="13.4"/>
    <Float64 name="D_PDE_max" valueReference="11" description="Maximum PDE damping D_PDE,max (A.2), from (A.6) with B = 0.042 m/s" causality="parameter" variability="fixed" initial="exact" declaredType="Damping_N.s/m" min="0" start="382.85714285714283"/>
    <Float64 name="R_PDE" valueReference="12" description="Force-independent fraction R_PDE of the PDE damping (A.2), from (A.6) with A = 2.68 N" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" max="1" start="0.16666666666666666"/>
    <Float64 name="kappa_v" valueReference="13" description="Velocity ratio kappa_v = dl_SE/dl_CE (A.3), gearing mode only" causality="parameter" variability="fixed" initial="exact" declaredType="Dimensionless_1" min="0" max="1" start="0"/>
    <Float64 name="k_SE" valueReference="14" description="SE spring stiffness (spring mode)" causality="parameter" variability="fixed" initial="exact" declaredType="Stiffness_N/m" min="0" start="2401"/>
    <Float64 name="l_SE0" valueReference="15" description="Unstretched SE length (spring mode)" causality="parameter" variability="fixed" initial="exact" declaredType="Length_m" min="0" start="0.1"/>
    <Float64 name="l_CE_start" valueReference="16" description="CE length at the start, SE unstretched" causality="parameter" variability="fixed" initial="exact" declaredType="Length_m" min="0" start="0.2"/>
    <Float64 name="m_load" valueReference="17" description="Mass moved with the CE end after release (0 = massless end; spring mode)" causality="parameter" variability="fixed" initial="exact" declaredType="Mass_kg" min="0" start="0"/>
    <Int32 name="se_mode" valueReference="18" description="Serial element: 0 = kinematic gearing kappa_v (theory), 1 = linear spring k_SE (hardware)" causality="parameter" variability="fixed" initial="exact" min="0" max="1" start="1"/>
    <Boolean name="clamped" valueReference="19" description="true: the CE end is held by the electromagnet (isometric); false: released, loaded by F_ext" causality="input" variability="discrete" start="false"/>
    <Float64 name="z_SE" valueReference="21" description="Event indicator: with the spring clamped, the SE extension l_CE - l_AE - l_SE0 (the rope goes slack at 0); 1 otherwise" causality="local" variability="continuous"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2" dependencies="0 1 4 5 19" dependenciesKind="dependent dependent dependent dependent dependent"/>
    <Output valueReference="3" dependencies="0 1 19" dependenciesKind="dependent dependent dependent"/>
    <Output valueReference="4" dependencies="4" dependenciesKind="dependent"/>
    <Output valueReference="5" dependencies="5" dependenciesKind="dependent"/>
    <Output valueReference="6" dependencies="0" dependenciesKind="fixed"/>
    <Output valueReference="7" dependencies="0 1 4 5 19" dependenciesKind="dependent dependent dependent dependent dependent"/>
    <Output valueReference="8" dependencies="0 1 4 5 19" dependenciesKind="dependent dependent dependent dependent dependent"/>
    <Output valueReference="9" dependencies="0 1 4 5 19" dependenciesKind="dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="8" dependencies="0 1 4 5 19" dependenciesKind="dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="3" dependencies="0 1 19" dependenciesKind="dependent dependent dependent"/>
    <InitialUnknown valueReference="2" dependencies="0 1 10 11 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="3" dependencies="0 1 10 11 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="4" dependencies="0 1 10 11 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="5" dependencies="0 1 10 11 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="6" dependencies="0 1 10 11 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="7" dependencies="0 1 10 11 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="8" dependencies="0 1 10 11 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="9" dependencies="0 1 10 11 12 13 14 15 16 17 18 19" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <EventIndicator valueReference="21" dependencies="0 1 4 5 19" dependenciesKind="dependent dependent dependent dependent dependent"/>
  </ModelStructure>
</fmiModelDescription>
