<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated from the variable table of contractile_element by fmi_export; do not edit by hand. -->
<fmiModelDescription fmiVersion="2.0" modelName="contractile_element" guid="{6a1c3f0e-2b7d-4c55-9f0e-c7f612a32fe1}" description="Contractile element of Schmitt et al. 2013 (appendix A): active element, force-dependent parallel damper, serial element" author="The hill_cosim authors" version="0.1.0" copyright="Copyright 2026 The hill_cosim authors" license="MIT OR Apache-2.0" generationTool="hill_cosim fmi_export 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="contractile_element" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="contractile_element" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="1"><BaseUnit /></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/><DisplayUnit name="mm" factor="1000"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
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
    <ScalarVariable name="activation" valueReference="0" description="AE activation q in [0, 1]; F_AE = q F_AE_max (A.4)" causality="input" variability="continuous"><Real unit="1" min="0" max="1" start="1"/></ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="F_ext" valueReference="1" description="External force on the CE end after release (pulls the CE longer)" causality="input" variability="continuous"><Real unit="N" min="0" start="5"/></ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="F_CE" valueReference="2" description="CE force F_CE = F_SE = F_AE + F_PDE (2)" causality="output" variability="continuous" initial="calculated"><Real unit="N"/></ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="v_CE" valueReference="3" description="CE velocity dl_CE/dt (negative = shortening)" causality="output" variability="continuous" initial="calculated"><Real unit="m/s" derivative="5"/></ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="l_CE" valueReference="4" description="CE length y2" causality="output" variability="continuous" initial="calculated"><Real unit="m" displayUnit="mm" nominal="0.1"/></ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="l_AE" valueReference="5" description="AE/PDE length y1 = l_CE - l_SE (3)" causality="output" variability="continuous" initial="calculated"><Real unit="m" displayUnit="mm" nominal="0.1"/></ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="F_AE" valueReference="6" description="AE force q F_AE_max (A.4)" causality="output" variability="continuous" initial="calculated"><Real unit="N"/></ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="F_PDE" valueReference="7" description="PDE force d_PDE dl_AE/dt (A.1)" causality="output" variability="continuous" initial="calculated"><Real unit="N"/></ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="v_AE" valueReference="8" description="AE/PDE velocity dl_AE/dt" causality="output" variability="continuous" initial="calculated"><Real unit="m/s" derivative="6"/></ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="d_PDE" valueReference="9" description="PDE damping coefficient d_PDE(F_CE) (A.2)" causality="output" variability="continuous" initial="calculated"><Real unit="N.s/m"/></ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="F_AE_max" valueReference="10" description="Maximum AE force F_AE,max (rat gastrocnemius, Table 1)" causality="parameter" variability="fixed" initial="exact"><Real unit="N" min="0" start="13.4"/></ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="D_PDE_max" valueReference="11" description="Maximum PDE damping D_PDE,max (A.2), from (A.6) with B = 0.042 m/s" causality="parameter" variability="fixed" initial="exact"><Real unit="N.s/m" min="0" start="382.85714285714283"/></ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="R_PDE" valueReference="12" description="Force-independent fraction R_PDE of the PDE damping (A.2), from (A.6) with A = 2.68 N" causality="parameter" variability="fixed" initial="exact"><Real unit="1" min="0" max="1" start="0.16666666666666666"/></ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="kappa_v" valueReference="13" description="Velocity ratio kappa_v = dl_SE/dl_CE (A.3), gearing mode only" causality="parameter" variability="fixed" initial="exact"><Real unit="1" min="0" max="1" start="0"/></ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="k_SE" valueReference="14" description="SE spring stiffness (spring mode)" causality="parameter" variability="fixed" initial="exact"><Real unit="N/m" min="0" start="2401"/></ScalarVariable>
    <!-- 16 -->
    <ScalarVariable name="l_SE0" valueReference="15" description="Unstretched SE length (spring mode)" causality="parameter" variability="fixed" initial="exact"><Real unit="m" min="0" start="0.1"/></ScalarVariable>
    <!-- 17 -->
    <ScalarVariable name="l_CE_start" valueReference="16" description="CE length at the start, SE unstretched" causality="parameter" variability="fixed" initial="exact"><Real unit="m" min="0" start="0.2"/></ScalarVariable>
    <!-- 18 -->
    <ScalarVariable name="m_load" valueReference="17" description="Mass moved with the CE end after release (0 = massless end; spring mode)" causality="parameter" variability="fixed" initial="exact"><Real unit="kg" min="0" start="0"/></ScalarVariable>
    <!-- 19 -->
    <ScalarVariable name="se_mode" valueReference="18" description="Serial element: 0 = kinematic gearing kappa_v (theory), 1 = linear spring k_SE (hardware)" causality="parameter" variability="fixed" initial="exact"><Integer min="0" max="1" start="1"/></ScalarVariable>
    <!-- 20 -->
    <ScalarVariable name="clamped" valueReference="19" description="true: the CE end is held by the electromagnet (isometric); false: released, loaded by F_ext" causality="input" variability="discrete"><Boolean start="false"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="1 2 5 6 20" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="4" dependencies="1 2 20" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="5" dependencies="5" dependenciesKind="dependent"/>
      <Unknown index="6" dependencies="6" dependenciesKind="dependent"/>
      <Unknown index="7" dependencies="1" dependenciesKind="fixed"/>
      <Unknown index="8" dependencies="1 2 5 6 20" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="9" dependencies="1 2 5 6 20" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="10" dependencies="1 2 5 6 20" dependenciesKind="dependent dependent dependent dependent dependent"/>
    </Outputs>
    <Derivatives>
      <Unknown index="9" dependencies="1 2 5 6 20" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="4" dependencies="1 2 20" dependenciesKind="dependent dependent dependent"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="3" dependencies="1 2 11 12 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="4" dependencies="1 2 11 12 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="5" dependencies="1 2 11 12 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="6" dependencies="1 2 11 12 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="7" dependencies="1 2 11 12 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="8" dependencies="1 2 11 12 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="9" dependencies="1 2 11 12 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="10" dependencies="1 2 11 12 13 14 15 16 17 18 19 20" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
