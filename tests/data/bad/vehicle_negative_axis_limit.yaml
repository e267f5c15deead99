# A negative per-axis saturation limit.
# REMUS 100 as modelled by T. Prestero, "Verification of a six-degree of freedom simulation
# model for the REMUS autonomous underwater vehicle", MIT/WHOI MS thesis, 2001.
# Sources (values compared across all four, docs/paper.md item 15):
#   [S1] ArizaWilmerUTAS/Path-Following REMUS.m
#   [S2] Psarhadi/AUV-Autonomous-Underwater-Vehicle-Six-DOF-Simulation AUV_model.py
#   [S3] public REMUS.M vehicle simulator, labelled with Prestero tables A.3-A.4, C.1-C.10
#   [S4] public transcription of the DSTO REMUS 100 set (Sgarioto 2006)
# Body origin at the centre of buoyancy; x forward, y starboard, z down.
# Prestero sign convention: the force on the vehicle is X = Xuu u|u| + ...
name: remus100
weight_n: 299.0            # W; S1, S2, S3. mass = W/g = 30.48 kg
buoyancy_n: 308.0          # B; S2, S3 "measured vehicle buoyancy". Net +9 N upward
gravity_mps2: 9.81         # S1, S4
r_g_m: [0.0, 0.0, 0.0196]  # CG w.r.t. origin at CB; Prestero Table A.4 (S1-S4)
r_b_m: [0.0, 0.0, 0.0]     # origin at CB (S1, S2)
inertia_kgm2: [0.177, 3.45, 3.45]  # Ixx Iyy Izz about the origin (S1-S4), no parallel-axis shift

added_mass:                # Prestero Table C.5 (all sources); M_A = -[these]
  Xudot: -0.930            # kg
  Yvdot: -35.5             # kg
  Yrdot: 1.93              # kg m/rad
  Zwdot: -35.5             # kg
  Zqdot: -1.93             # kg m/rad
  Kpdot: -0.0704           # kg m^2/rad
  Mwdot: -1.93             # kg m
  Mqdot: -4.88             # kg m^2/rad
  Nvdot: 1.93              # kg m
  Nrdot: -4.88             # kg m^2/rad

drag:                      # quadratic drag, Prestero Tables C.1-C.3
  Xuu: -1.62               # kg/m; S1, S3 (axial drag)
  Yvv: -1310.0             # kg/m; all sources print -1.31e3 (likely a thesis typo for -131;
                           # -131 moves the Section IV results by under 0.3 %)
  Yrr: 0.632               # kg m/rad^2
  Zww: -131.0              # kg/m; S1, S2, S3 (S4: -1310)
  Zqq: -0.632              # kg m/rad^2
  Kpp: -0.130              # kg m^2/rad^2; S1, S3 Table C.3, S4 (S2 uses -1.30)
  Mww: 3.18                # kg
  Mqq: -188.0              # kg m^2/rad^2
  Nvv: -3.18               # kg
  Nrr: -94.0               # kg m^2/rad^2

lift:                      # speed-linear lift: Prestero's total minus the added-mass (Munk)
                           # part that C_A(nu) already produces
  Yuv: -28.6               # kg/m;    total -28.6, Munk 0
  Yur: 6.15                # kg/rad;  total 5.22, Munk Xudot = -0.93 (S3 Yurf)
  Zuw: -28.6               # kg/m;    total -28.6, Munk 0
  Zuq: -6.15               # kg/rad;  total -5.22, Munk +0.93 (S3 Zuqf)
  Muw: -10.57              # kg;      total 24.0, Munk 34.57 (S3 Muwb + Muwf)
  Muq: -3.93               # kg m/rad; total -2.00, Munk 1.93 (S3 Muqf)
  Nuv: 10.57               # kg;      total -24.0, Munk -34.57
  Nur: -3.93               # kg m/rad; total -2.00, Munk 1.93 (S3 Nurf)

# Actuators (used only by scenarios with `actuators: {model: saturation | propeller_fins}`;
# the paper applies tau directly). Prestero's values where he gives them; the rest are marked
# as assumptions (and swept in docs/realism/).
actuators:
  propeller:
    max_thrust_n: 10.0     # assumption: a top speed of sqrt(10 / 1.62) = 2.5 m/s against Xuu;
                           # Prestero Table C.9: Xprop = 3.86 N at the 1.5 m/s cruise
    min_thrust_n: -5.0     # assumption: reverse thrust half the forward limit
    time_constant_s: 0.5   # assumption: first-order thrust response
    roll_torque_per_thrust_m: -0.1407  # Prestero Table C.9: Kprop / Xprop = -0.543 N m / 3.86 N
    max_torque_nm: 1.5     # assumption: just above 10 N x 0.1407 m (the thrust limit binds)
  fins:
    deflection_limit_deg: 13.6  # Prestero 2001 (fin angle limit of the REMUS simulation)
    rate_limit_dps: 20.0        # assumption: a small servo; not given by Prestero
    Yuudr: 9.64                 # kg/(m rad); Prestero Appendix C fin lift (S3)
    Zuuds: -9.64                # kg/(m rad)
    Muuds: -6.15                # kg/rad
    Nuudr: -6.15                # kg/rad
  axis_limits:             # for `model: saturation` (clip each of tauX, tauM, tauN)
    tauX_n: 10.0           # the propeller's limit above
    tauM_nm: -3.28         # |Muuds| u^2 delta_max at 1.5 m/s: 6.15 x 2.25 x 0.2374 rad
    tauN_nm: 3.28          # |Nuudr| u^2 delta_max at 1.5 m/s
