<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated from src/fmi/variables.rs by the gen-model-description binary. Do not edit. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="InstrumentInTube"
  guid="{5f6a8c49-3608-4c07-a762-c80762f6a8c4}"
  description="A thin flexible wire (surgical instrument) in the curved rigid access channel of an endoscope: 3-D beam with contact and regularised Coulomb friction, driven at its proximal end (after J.P. Khatait, Univ. Twente, 2013)"
  version="0.1.0"
  license="MIT OR Apache-2.0"
  generationTool="instrument_in_tube gen-model-description 0.1.0"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="InstrumentInTube"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="true"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="s/m">
      <BaseUnit m="-1" s="1"/>
    </Unit>
    <Unit name="N/m2">
      <BaseUnit kg="1" m="-1" s="-2"/>
    </Unit>
    <Unit name="N.s/m2">
      <BaseUnit kg="1" m="-1" s="-1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Fidelity" description="Switch of a model reduction: auto decides from what the FMU knows, on forces it (an error at initialisation when it cannot apply), off never uses it">
      <Enumeration>
        <Item name="auto" value="1" description="Decided by the FMU (see the parameter&apos;s description)"/>
        <Item name="on" value="2" description="Always; an error at fmi2ExitInitializationMode when the reduction cannot apply"/>
        <Item name="off" value="3" description="Never: the full model"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="InputInterpolation" description="What the value set before fmi2DoStep(t, h) means over the step">
      <Enumeration>
        <Item name="hold" value="1" description="Zero-order hold: the value holds over the step, or follows the input derivatives when the master sets them"/>
        <Item name="extrapolate" value="2" description="Smooth ramp: without input derivatives, the value is extrapolated with the slope and curvature of the last set values"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Model" description="The model behind the variables: the full beam model, or the transfer block identified from it">
      <Enumeration>
        <Item name="full" value="1" description="The flexible multibody model of the wire in the tube"/>
        <Item name="transfer_block" value="2" description="The reduced model of a tube of bends, a chain of capstan blocks with presliding friction and compliance (docs/transfer_block.md)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Friction" description="The friction law of the wall contact (Eq. 4.17)">
      <Enumeration>
        <Item name="regularised" value="1" description="The thesis law mu F_n tanh(c_v v) with the parameter c_v"/>
        <Item name="coulomb" value="2" description="Coulomb friction to the velocity tolerance: the same law with c_v = 3/atol_velocity; dynamic runs only (docs/engine.md)"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Lifecycle events: instantiation, initialization, reset, termination, state handling"/>
    <Category name="logStatusWarning" description="Calls that return fmi2Warning, with the reason"/>
    <Category name="logStatusDiscard" description="Calls that return fmi2Discard, with the reason (sent also with logging off)"/>
    <Category name="logStatusError" description="Calls that return fmi2Error, with the reason (sent also with logging off)"/>
    <Category name="logStatusFatal" description="Calls that return fmi2Fatal, with the reason (sent also with logging off)"/>
    <Category name="logAll" description="Every message"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="2" tolerance="1e-4" stepSize="0.001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="x_in" valueReference="1" description="Proximal translation along the entry axis (+X), relative to the initial placement" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="theta_in" valueReference="2" description="Proximal rotation about the entry axis (+X), relative to the initial placement" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="x_out" valueReference="10" description="Tip displacement along the exit tangent since t = 0" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="theta_out" valueReference="11" description="Tip rotation about the exit tangent since t = 0 (unwrapped)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="v_out" valueReference="12" description="Tip velocity along the exit tangent" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="omega_out" valueReference="13" description="Tip angular velocity about the exit tangent" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="tip_x" valueReference="14" description="Tip position, x (tube frame)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="tip_y" valueReference="15" description="Tip position, y (tube frame)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="tip_z" valueReference="16" description="Tip position, z (tube frame)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="F_in" valueReference="17" description="Proximal axial force applied by the actuator, tension positive" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="M_in" valueReference="18" description="Proximal axial torque applied by the actuator about +X" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="F_prox_x" valueReference="19" description="Force applied by the actuator at the proximal end, x" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="F_prox_y" valueReference="20" description="Force applied by the actuator at the proximal end, y" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="F_prox_z" valueReference="21" description="Force applied by the actuator at the proximal end, z" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="M_prox_x" valueReference="22" description="Moment applied by the actuator at the proximal end, x" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="M_prox_y" valueReference="23" description="Moment applied by the actuator at the proximal end, y" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="M_prox_z" valueReference="24" description="Moment applied by the actuator at the proximal end, z" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="F_out" valueReference="25" description="Distal axial force: tip spring force, or axial force in the last element without a spring" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="F_platform_x" valueReference="26" description="Force of the wire on the tube, x" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="F_platform_y" valueReference="27" description="Force of the wire on the tube, y" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="F_platform_z" valueReference="28" description="Force of the wire on the tube, z" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="M_platform_x" valueReference="29" description="Moment of the wire on the tube about the platform origin, x" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="M_platform_y" valueReference="30" description="Moment of the wire on the tube about the platform origin, y" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="M_platform_z" valueReference="31" description="Moment of the wire on the tube about the platform origin, z" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="F_cell_1" valueReference="32" description="Load cell 1 force, F_n = A^-1 F_x (Eq. 3.2)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="F_cell_2" valueReference="33" description="Load cell 2 force (Eq. 3.2)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="F_cell_3" valueReference="34" description="Load cell 3 force (Eq. 3.2)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="F_cell_4" valueReference="35" description="Load cell 4 force (Eq. 3.2)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="F_cell_5" valueReference="36" description="Load cell 5 force (Eq. 3.2)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="F_cell_6" valueReference="37" description="Load cell 6 force (Eq. 3.2)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="contact_count" valueReference="41" description="Number of contact points in contact with the wall" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="max_contact_force" valueReference="38" description="Largest contact force at one integration point" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="max_bending_stress" valueReference="39" description="Largest bending stress in the wire" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="friction_energy" valueReference="40" description="Energy dissipated by friction since t = 0" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="whip_flag" valueReference="42" description="model transfer_block: 1 from the step on where the tip&apos;s torsional equilibrium folded, i.e. where the full model would whip (its outputs are then no prediction); 0 otherwise and with the full model" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="stability_index" valueReference="43" description="Stability index beta = (2 T_p + T_c)/k_t of the tip&apos;s torsion: whipping is possible only for beta &gt; 1 (anisotropy and pre-curvature torques over the torsional stiffness)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="scene_file" valueReference="200" description="Scene file (JSON); empty: the default scene in resources/, a relative path is looked up in resources/" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="mu" valueReference="100" description="Coefficient of friction (Eq. 4.17)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.2"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="c_v" valueReference="101" description="Velocity coefficient of the friction law (Eq. 4.17)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s/m" start="1000"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="friction" valueReference="139" description="Friction law: regularised (Eq. 4.17 with c_v) or coulomb (the same law with c_v = 3/atol_velocity, so a point slides with mu F_n as soon as it slides faster than the velocity tolerance and sticks below it; dynamic runs only, c_v has no effect; docs/engine.md); unset, the scene file&apos;s contact.friction applies" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Friction" start="1"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="wall_stiffness" valueReference="102" description="Wall stiffness k per unit length (Eq. 4.16)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m2" start="20000"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="wall_damping" valueReference="103" description="Wall damping c_w per unit length (Eq. 4.16)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m2" start="10"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="tube_inner_radius" valueReference="104" description="Tube inner radius r_a" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.002"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="wire_diameter" valueReference="105" description="Wire diameter" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="5e-4"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="wire_length" valueReference="106" description="Wire length" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.571238898038469"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="E" valueReference="107" description="Young&apos;s modulus" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" start="2e11"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="G" valueReference="108" description="Shear modulus" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" start="7.9e10"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="density" valueReference="109" description="Wire density" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m3" start="7800"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="anisotropy_p" valueReference="110" description="Bending anisotropy p: EI_y = (1+p)EI, EI_z = (1-p)EI" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="precurvature_radius" valueReference="111" description="Radius of the stress-free pre-curvature (0: straight wire)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="bend_radius" valueReference="112" description="Radius of the single bend of the default tube" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.3"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="bend_angle" valueReference="113" description="Angle of the single bend of the default tube" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="1.5707963267948966"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="entry_length" valueReference="114" description="Straight entry length of the default tube" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.05"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="exit_length" valueReference="115" description="Straight exit length of the default tube" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.1"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="spring_stiffness" valueReference="116" description="Tip spring stiffness k_sp (0: no spring)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="120"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="spring_extension" valueReference="117" description="Tip spring initial extension" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.06"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="tip_mass" valueReference="118" description="Lumped tip mass" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="0"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="tip_Jx" valueReference="119" description="Lumped tip inertia about the wire axis" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="tip_Jy" valueReference="120" description="Lumped tip inertia about the section y axis" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="tip_Jz" valueReference="121" description="Lumped tip inertia about the section z axis" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="platform_a" valueReference="122" description="Platform dimension a of Eq. 3.2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.1"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="platform_b" valueReference="123" description="Platform dimension b of Eq. 3.2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.1"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="rtol" valueReference="124" description="Relative tolerance of the integrator; the absolute tolerances the scene leaves absent follow it (rtol x 1 mm, rtol x 0.1 m/s); unset, the master&apos;s fmi2SetupExperiment tolerance sets it" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1e-4"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="quasi_static" valueReference="130" description="Quasi-static mode (no inertia, for inputs far below the lowest natural frequency f1). auto: quasi-static when input_bandwidth &gt; 0 is at most f1/10 and the inertia of input_speed is below 1 % of the tip preload (docs/quasi_static.md), else dynamic; unset, the scene file&apos;s fidelity.quasi_static applies" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Fidelity" start="1"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="planar" valueReference="131" description="Planar model (3 DOF per node while the motion stays in the tube&apos;s plane). auto: on when the scene is planar, 3-D from the first proximal rotation on; on: an error when the scene is not planar" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Fidelity" start="1"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="broad_phase" valueReference="132" description="Contact broad phase (exact). auto = on" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Fidelity" start="1"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="jacobian_reuse" valueReference="133" description="Newton iteration matrix kept across steps while Newton converges (error-controlled). auto = on" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Fidelity" start="1"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="input_interpolation" valueReference="134" description="What x_in, theta_in set before fmi2DoStep(t, h) mean over the step: hold (a held value stays held; the input derivatives, when set, are followed) or extrapolate (without derivatives, slope and curvature of the last set values)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="InputInterpolation" start="1"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="input_smoothing" valueReference="135" description="Shortest time constant of the critically damped blend that joins the proximal path to a new input value (&gt; 0; the blend uses max(input_smoothing, h) for a value set before a step of h): no force spike from a jump or a tiny step" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.001"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="input_bandwidth" valueReference="136" description="Highest frequency the master&apos;s inputs will contain (0: not declared, quasi_static auto means dynamic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" start="0"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="input_speed" valueReference="137" description="Peak translation speed the master&apos;s x_in will have (for the quasi-static auto criterion&apos;s inertia test)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="model" valueReference="138" description="Which model runs: full (the beam model) or transfer_block (the reduced model of a tube of bends, a chain of arcs, identified from the full model; docs/transfer_block.md)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Model" start="1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="35" dependencies=""/>
      <Unknown index="36" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="4" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="5" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="6" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="7" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="8" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="9" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="10" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="11" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="12" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="13" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="14" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="15" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="16" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="17" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="18" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="19" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="20" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="21" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="22" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="23" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="24" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="25" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="26" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="27" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="28" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="29" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="30" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="31" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="32" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="33" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="34" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="35" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="36" dependencies="37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
