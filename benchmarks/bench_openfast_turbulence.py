"""jaxrotor and OpenFAST side by side on one shared turbulent ``.bts`` (issue 12, part 2).

    python benchmarks/bench_openfast_turbulence.py --openfast PATH/TO/openfast [--wind 15]
        [--tmax 150] [--seed 1] [--skew] [--ua] [--rosco] [--rotor-coupling] [--out DIR] [--json FILE]

One class A Kaimal field of jaxrotor's generator (7 x 7 points over 84 m, dt 0.05 s, the
three components u, v, w) is written as a TurbSim ``.bts`` (``jaxrotor.wind.write_bts``);
jaxrotor reads the file back (``Case(bts=...)``, so both codes see the same int16-quantised
field) and OpenFAST reads it through InflowWind (``WindType = 3``). The same is done for
the field's longitudinal component alone (``v = w = 0``), so the table shows what the
lateral and vertical components change in each code as well as how far apart the codes are.

The set-up is the steady validation's (``../shared/validation/openfast_windpact_steady.md``)
with the deck's turbulent-case files: the bundled WindPACT 1.5 MW deck
(``jaxrotor/data/windpact15/openfast``; its ``.fst``, ElastoDyn, ServoDyn, InflowWind and
``WP_Baseline_AeroDyn15.dat`` files are already in the v4/v5 input format) with

- ElastoDyn: FlapDOF1, FlapDOF2, EdgeDOF and GenDOF on, drivetrain torsion, tower, yaw and
  platform off; ShftTilt = PreCone = 0 (jaxrotor's rotor plane is vertical);
  TowerHt = hub height - Twr2Shft, so that the hub sits at the field's reference height
  (84.2876 m, the deck's InflowWind RefHt); initial rotor speed 19.8 rpm, pitch 15 deg;
- ServoDyn: PCMode = 0 (the pitch stays at 15 deg), VSContrl = 1 (the simple variable-speed
  law of the deck's VS_* fields, which jaxrotor reads);
- AeroDyn: BEMT (Wake_Mod 1), the deck's tip/hub loss and tangential induction, no drag in
  the inductions (AIDrag = TIDrag = False, the deck's), no unsteady airfoil aerodynamics
  (UA_Mod = 0) and no skewed-wake correction (Skew_Mod = 0): jaxrotor has neither, so they
  are off for a like-for-like comparison (``--skew`` and ``--ua`` turn the deck's on);
- the tower file the deck names is not in r-test's copy: a two-station placeholder is
  written (the tower's degrees of freedom are off and AeroDyn's tower influence is off, so
  its properties do not enter the rotor's response).

``--rosco`` closes the loop instead: OpenFAST drives ROSCO's compiled controller (the ``rosco``
wheel's ``libdiscon.so``, ServoDyn ``PCMode = VSContrl = 5``) and jaxrotor its baseline
controller, both from one ``DISCON.IN`` of jaxrotor's WindPACT tuning
(:func:`jaxrotor.io.write_discon` into the wheel's NREL 5-MW example), both starting from
the steady schedule's pitch and rotor speed at ``--wind``.

jaxrotor runs ``structural_model="elastodyn"``, ``end_nodes="aerodyn"``,
``drag_in_induction=False``, ``rotor_coupling=False``: OpenFAST's models, as in the steady
validation. Statistics over ``--transient``..``--tmax`` s. Without an OpenFAST executable the
script says so and stops (OpenFAST is never a dependency: build it from source, see the
README).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import equinox as eqx
import jax
import numpy as np

import jaxrotor as jr
from jaxrotor import control as ct
from jaxrotor import system as sy
from jaxrotor.io import write_discon
from jaxrotor.sweeps import damage_equivalent_load
from jaxrotor.wind import TurbulentField, write_bts

DECK = os.path.join(os.path.dirname(jr.__file__), "data", "windpact15", "openfast")
CHANNELS = ("RotSpeed", "BldPitch1", "OoPDefl1", "IPDefl1", "RootMxb1", "RootMyb1", "RootMxb2", "RootMyb2",
            "RootMxb3", "RootMyb3", "RotTorq", "RotThrust", "GenPwr",
            "Wind1VelX", "Wind1VelY", "Wind1VelZ")
TOWER_FILE = """------- ELASTODYN V1.00.* TOWER INPUT FILE -------------------------------------
Placeholder tower written by jaxrotor's benchmarks/bench_openfast_turbulence.py (tower DOFs off)
---------------------- TOWER PARAMETERS ----------------------------------------
          2   NTwInpSt    - Number of input stations to specify tower geometry
          1   TwrFADmp(1) - Tower 1st fore-aft mode structural damping ratio (%)
          1   TwrFADmp(2) - Tower 2nd fore-aft mode structural damping ratio (%)
          1   TwrSSDmp(1) - Tower 1st side-to-side mode structural damping ratio (%)
          1   TwrSSDmp(2) - Tower 2nd side-to-side mode structural damping ratio (%)
---------------------- TOWER ADJUSTMUNT FACTORS --------------------------------
          1   FAStTunr(1) - Tower fore-aft modal stiffness tuner, 1st mode (-)
          1   FAStTunr(2) - Tower fore-aft modal stiffness tuner, 2nd mode (-)
          1   SSStTunr(1) - Tower side-to-side stiffness tuner, 1st mode (-)
          1   SSStTunr(2) - Tower side-to-side stiffness tuner, 2nd mode (-)
          1   AdjTwMa     - Factor to adjust tower mass density (-)
          1   AdjFASt     - Factor to adjust tower fore-aft stiffness (-)
          1   AdjSSSt     - Factor to adjust tower side-to-side stiffness (-)
---------------------- DISTRIBUTED TOWER PROPERTIES ----------------------------
  HtFract       TMassDen         TwFAStif       TwSSStif
   (-)           (kg/m)           (Nm^2)         (Nm^2)
 0.0000000E+00  3.0000000E+03  5.0000000E+11  5.0000000E+11
 1.0000000E+00  1.5000000E+03  1.0000000E+11  1.0000000E+11
---------------------- TOWER FORE-AFT MODE SHAPES ------------------------------
     0.7004   TwFAM1Sh(2) - Mode 1, coefficient of x^2 term
     2.1963   TwFAM1Sh(3) -       , coefficient of x^3 term
    -5.6202   TwFAM1Sh(4) -       , coefficient of x^4 term
     6.2275   TwFAM1Sh(5) -       , coefficient of x^5 term
    -2.5040   TwFAM1Sh(6) -       , coefficient of x^6 term
    -70.5319  TwFAM2Sh(2) - Mode 2, coefficient of x^2 term
    -63.7623  TwFAM2Sh(3) -       , coefficient of x^3 term
    289.7369  TwFAM2Sh(4) -       , coefficient of x^4 term
   -176.5134  TwFAM2Sh(5) -       , coefficient of x^5 term
     22.0706  TwFAM2Sh(6) -       , coefficient of x^6 term
---------------------- TOWER SIDE-TO-SIDE MODE SHAPES --------------------------
     1.3850   TwSSM1Sh(2) - Mode 1, coefficient of x^2 term
    -1.7742   TwSSM1Sh(3) -       , coefficient of x^3 term
     3.7053   TwSSM1Sh(4) -       , coefficient of x^4 term
    -3.6017   TwSSM1Sh(5) -       , coefficient of x^5 term
     1.2856   TwSSM1Sh(6) -       , coefficient of x^6 term
    -121.2100 TwSSM2Sh(2) - Mode 2, coefficient of x^2 term
    184.1882  TwSSM2Sh(3) -       , coefficient of x^3 term
    -224.8863 TwSSM2Sh(4) -       , coefficient of x^4 term
    298.4724  TwSSM2Sh(5) -       , coefficient of x^5 term
    -135.5643 TwSSM2Sh(6) -       , coefficient of x^6 term
"""

FST_FILE = """------- OpenFAST v5 INPUT FILE -------------------------------------------
WindPACT 1.5 MW, written by jaxrotor's benchmarks/bench_openfast_turbulence.py
---------------------- SIMULATION CONTROL --------------------------------------
False         Echo            - Echo input data to <RootName>.ech (flag)
"FATAL"       AbortLevel      - Error level when simulation should abort (string)
{tmax:>12g}   TMax            - Total run time (s)
      0.005   DT              - Recommended module time step (s)
          1   ModCoupling     - Module coupling method (switch) {{1=loose; 2=tight with fixed Jacobian updates; 3=tight with automatic Jacobian updates}}
          2   InterpOrder     - Interpolation order for input/output time history (-) {{1=linear, 2=quadratic}}
          0   NumCrctn        - Number of correction iterations (-) {{0=explicit calculation, i.e., no corrections}}
        1.0   RhoInf          - Numerical damping parameter for tight coupling generalized-alpha integrator (-)
     1.0E-4   ConvTol         - Convergence iteration error tolerance for tight coupling generalized alpha integrator (-)
          6   MaxConvIter     - Maximum number of convergence iterations for tight coupling generalized alpha integrator (-)
      99999   DT_UJac         - Time between calls to get Jacobians (s)
    1000000   UJacSclFact     - Scaling factor used in Jacobians (-)
---------------------- FEATURE SWITCHES AND FLAGS ------------------------------
          1   NRotors         - Number of rotors in turbine
          1   CompElast       - Compute structural dynamics (switch) {{1=ElastoDyn}}
          1   CompInflow      - Compute inflow wind velocities (switch) {{1=InflowWind}}
          2   CompAero        - Compute aerodynamic loads (switch) {{2=AeroDyn}}
          1   CompServo       - Compute control and electrical-drive dynamics (switch) {{1=ServoDyn}}
          0   CompSeaSt       - Compute sea state information (switch)
          0   CompHydro       - Compute hydrodynamic loads (switch)
          0   CompSub         - Compute sub-structural dynamics (switch)
          0   CompMooring     - Compute mooring system (switch)
          0   CompIce         - Compute ice loads (switch)
          0   CompSoil        - Compute soil-structural dynamics (switch)
          0   MHK             - MHK turbine type (switch)
False         MirrorRotor     - List of rotor rotation directions [1 to NRotors] {{F=Normal, T=Mirror}}
---------------------- ENVIRONMENTAL CONDITIONS --------------------------------
    9.80665   Gravity         - Gravitational acceleration (m/s^2)
      1.225   AirDens         - Air density (kg/m^3)
          0   WtrDens         - Water density (kg/m^3)
 1.4639E-05   KinVisc         - Kinematic viscosity of working fluid (m^2/s)
        335   SpdSound        - Speed of sound in working fluid (m/s)
     103500   Patm            - Atmospheric pressure (Pa)
       1700   Pvap            - Vapour pressure of working fluid (Pa)
          0   WtrDpth         - Water depth (m)
          0   MSL2SWL         - Offset between still-water level and mean sea level (m)
---------------------- INPUT FILES ---------------------------------------------
"WP_VSP_WTurb_ElastoDyn.dat"    EDFile          - Name of file containing ElastoDyn input parameters (quoted string)
"unused"      BDBldFile(1)    - Name of file containing BeamDyn input parameters for blade 1 (quoted string)
"unused"      BDBldFile(2)    - Name of file containing BeamDyn input parameters for blade 2 (quoted string)
"unused"      BDBldFile(3)    - Name of file containing BeamDyn input parameters for blade 3 (quoted string)
"WP_Baseline_InflowWind_12mps.dat"    InflowFile      - Name of file containing inflow wind input parameters (quoted string)
"WP_Baseline_AeroDyn15.dat"    AeroFile        - Name of file containing aerodynamic input parameters (quoted string)
"WP_VSP_WTurb_ServoDyn.dat"    ServoFile       - Name of file containing control and electrical-drive input parameters (quoted string)
"unused"      SeaStFile       - Name of file containing sea state input parameters (quoted string)
"unused"      HydroFile       - Name of file containing hydrodynamic input parameters (quoted string)
"unused"      SubFile         - Name of file containing sub-structural input parameters (quoted string)
"unused"      MooringFile     - Name of file containing mooring system input parameters (quoted string)
"unused"      IceFile         - Name of file containing ice input parameters (quoted string)
"unused"      SoilFile        - Name of file containing soil input parameters (quoted string)
---------------------- OUTPUT --------------------------------------------------
False         SumPrint        - Print summary data to "<RootName>.sum" (flag)
         10   SttsTime        - Amount of time between screen status messages (s)
      99999   ChkptTime       - Amount of time between creating checkpoint files for potential restart (s)
{dt_out:>12g}   DT_Out          - Time step for tabular output (s) (or "default")
          0   TStart          - Time to begin tabular output (s)
          1   OutFileFmt      - Format for tabular (time-marching) output file (switch) {{1: text file [<RootName>.out]}}
True          TabDelim        - Use tab delimiters in text tabular output file? (flag)
"ES15.7E2"    OutFmt          - Format used for text tabular output, excluding the time channel (quoted string)
---------------------- LINEARIZATION -------------------------------------------
False         Linearize       - Linearization analysis (flag)
False         CalcSteady      - Calculate a steady-state periodic operating point before linearization? (flag)
          3   TrimCase        - Controller parameter to be trimmed {{1:yaw; 2:torque; 3:pitch}} (-)
      0.001   TrimTol         - Tolerance for the rotational speed convergence (-)
       0.01   TrimGain        - Proportional gain for the rotational speed error (>0)
          0   Twr_Kdmp        - Damping factor for the tower (N/(m/s))
          0   Bld_Kdmp        - Damping factor for the blades (N/(m/s))
          2   NLinTimes       - Number of times to linearize (-) [>=1]
         30,         60    LinTimes        - List of times at which to linearize (s) [1 to NLinTimes]
          1   LinInputs       - Inputs included in linearization (switch)
          1   LinOutputs      - Outputs included in linearization (switch)
False         LinOutJac       - Include full Jacobians in linearization output (for debug) (flag)
False         LinOutMod       - Write module-level linearization output files in addition to output for full system? (flag)
---------------------- VISUALIZATION ------------------------------------------
          0   WrVTK           - VTK visualization data output: (switch) {{0=none}}
          2   VTK_type        - Type of VTK visualization data: (switch)
false         VTK_fields      - Write mesh fields to VTK data files? (flag)
         15   VTK_fps         - Frame rate for VTK output (frames per second)
"""


def _set(path: str, values: dict[str, str]) -> None:
    """Set ``KEY`` lines (``value KEY - description``) of an OpenFAST input file in place;
    every key must be found once."""
    with open(path, newline="") as f:
        lines = f.read().splitlines()
    seen = set()
    for i, line in enumerate(lines):
        key = _key_of(line)
        if key in values:
            if key in seen:
                raise RuntimeError(f"{path}: {key} appears twice")
            lines[i] = f"{values[key]:>20s}   {key}" + line.split(key, 1)[1]
            seen.add(key)
    missing = set(values) - seen
    if missing:
        raise RuntimeError(f"{path}: no line for {sorted(missing)}")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def _insert_after(path: str, key: str, new: list[str]) -> None:
    """Insert ``new`` lines after the ``KEY`` line of an OpenFAST input file."""
    def edit(lines):
        i = _key_line(lines, key) + 1
        return lines[:i] + new + lines[i:]
    _edit_lines(path, edit)


def _edit_lines(path: str, edit) -> None:
    """Rewrite an OpenFAST input file's lines with ``edit(lines) -> lines``."""
    with open(path) as f:
        lines = f.read().splitlines()
    with open(path, "w") as f:
        f.write("\n".join(edit(lines)) + "\n")


def _key_of(line: str) -> str | None:
    """The key of a ``value(s) KEY - description`` line: its first word that is not a value
    (a number, a flag, a quoted string or "default"; values may be comma separated)."""
    for word in line.replace(",", " ").split()[:8]:
        w = word.strip()
        if w.startswith('"') or w.lower() in ("true", "false", "default", "t", "f"):
            continue
        try:
            float(w)
        except ValueError:
            return w
    return None


def _key_line(lines: list[str], key: str) -> int:
    return next(i for i, s in enumerate(lines) if _key_of(s) == key)


def _outlist(path: str, names: list[str]) -> None:
    """Replace the first OutList of an OpenFAST input file by ``names``."""
    with open(path) as f:
        lines = f.read().splitlines()
    start = next(i for i, s in enumerate(lines) if s.split()[:1] == ["OutList"] or " OutList " in f" {s} ")
    end = next(i for i in range(start + 1, len(lines)) if lines[i].lstrip().upper().startswith("END"))
    lines[start + 1:end] = [f'"{n}"' for n in names]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def write_deck(folder: str, bts: str, *, tmax: float, dt_out: float, hub_height: float, rpm: float,
               pitch: float, skew: bool, ua: bool, rosco: tuple[str, str] | None = None) -> str:
    """Copy the bundled deck to ``folder`` and set it up as the module docstring says;
    ``rosco``: (``libdiscon.so``, ``DISCON.IN``) for ServoDyn's Bladed-style DLL control of
    pitch and torque (``PCMode = VSContrl = 5``) instead of the fixed pitch and the deck's
    torque law. Returns the ``.fst`` path."""
    shutil.copytree(DECK, folder, dirs_exist_ok=True)
    case = os.path.join(folder, "WP_VSP_WTurb")
    with open(os.path.join(folder, "WP_Baseline", "Baseline_Tower.dat"), "w") as f:
        f.write(TOWER_FILE)
    fst = os.path.join(case, "WP_VSP_WTurb.fst")  # r-test's .fst predates v5's: rewritten whole
    with open(fst, "w") as f:
        f.write(FST_FILE.format(tmax=tmax, dt_out=dt_out))
    ed = os.path.join(case, "WP_VSP_WTurb_ElastoDyn.dat")
    _set(ed, {"DrTrDOF": "False", **{k: "False" for k in ("TwFADOF1", "TwFADOF2", "TwSSDOF1", "TwSSDOF2")},
              "ShftTilt": "0", **{f"PreCone({j})": "0" for j in (1, 2, 3)},
              **{f"BlPitch({j})": f"{pitch:g}" for j in (1, 2, 3)}, "RotSpeed": f"{rpm:g}",
              "TowerHt": f"{hub_height - 1.61:.6f}", "SumPrint": "False"})
    # v5's ElastoDyn reads a pitch DOF, pitch-bearing and blade pitch inertias and a teeter inertia
    _insert_after(ed, "EdgeDOF", ["False         PitchDOF    - Blade pitch DOF (flag)"])
    _insert_after(ed, "TipMass(3)", [f"          0   PBrIner({j})  - Pitch bearing inertia, blade {j} (kg m^2)"
                                     for j in (1, 2, 3)]
                  + [f"          0   BlPIner({j})  - Blade inertia about the pitch axis, blade {j} (kg m^2)"
                     for j in (1, 2, 3)])
    _insert_after(ed, "HubIner", ["          0   HubIner_Teeter - Hub inertia about the teeter axis (kg m^2)"])
    _outlist(ed, ["RotSpeed", "Azimuth", "BldPitch1", "OoPDefl1", "IPDefl1", "RootMxb1", "RootMyb1", "RootMxb2",
                  "RootMyb2", "RootMxb3", "RootMyb3", "RotTorq", "RotThrust"])  # (ElastoDyn's RotTorq, RotThrust: the shaft's, not compared)
    srv = os.path.join(case, "WP_VSP_WTurb_ServoDyn.dat")
    # v5's ServoDyn: pitch actuator springs and dampers, a cable-control section, and no
    # extended-avrSWAP section (always on)
    # (with PCMode 0 the pitch command is PitNeut: the fixed pitch)
    _insert_after(srv, "TPCOn", [f"{v:>11g}   {k}({j})  - (v5) {k}, blade {j}"
                                 for k, v in (("PitNeut", pitch), ("PitSpr", 0), ("PitDamp", 0)) for j in (1, 2, 3)])

    def srv_v5(lines):
        i = _key_line(lines, "EXavrSWAP_Enable")
        del lines[i - 1:i + 1]
        i = _key_line(lines, "SStCfiles") + 1
        return lines[:i] + ["---------------------- CABLE CONTROL -------------------------------------------",
                            "          0   CCmode       - Cable control mode {0: none} (switch)"] + lines[i:]
    _edit_lines(srv, srv_v5)
    if rosco is None:
        _set(srv, {"PCMode": "0"})
    else:
        _set(srv, {"PCMode": "5", "TPCOn": "0", "VSContrl": "5", "DLL_FileName": f'"{os.path.abspath(rosco[0])}"',
                   "DLL_InFile": f'"{os.path.abspath(rosco[1])}"'})
    _outlist(srv, ["GenPwr", "GenTq"])
    ad = os.path.join(case, "WP_Baseline_AeroDyn15.dat")
    # v5's AeroDyn: nacelle drag instead of the buoyancy flag (MHK only now), the UA
    # integration method, nacelle drag areas, and 7 tower columns (+ TwrCp, TwrCa)

    def ad_v5(lines):
        lines[_key_line(lines, "Buoyancy")] = "False                  NacelleDrag - Include Nacelle Drag effects? (flag)"
        i = _key_line(lines, "NumTwrNds")
        n = int(lines[i].split()[0])
        lines[i + 3:i + 3 + n] = [row + "  0.0000000E+00  0.0000000E+00" for row in lines[i + 3:i + 3 + n]]
        return lines
    _edit_lines(ad, ad_v5)
    _insert_after(ad, "FLookup", ["3                      IntegrationMethod - UA integration method (1=RK4, 2=AB4, 3=ABM4, 4=BDF2)"])
    _insert_after(ad, "NacCenB", [f"0, 0, 0                {k}" for k in ("NacArea", "NacCd", "NacDragAC")])
    _set(ad, {"Skew_Mod": "1" if skew else "0", "UA_Mod": "3" if ua else "0", "SumPrint": "False"})
    _outlist(ad, ["RtAeroMxh", "RtAeroFxh", "RtSkew"])  # the rotor's aerodynamic torque and thrust
    ifw = os.path.join(case, "WP_Baseline_InflowWind_12mps.dat")
    _insert_after(ifw, "XOffset", [  # v5's InflowWind reads a lidar section
        "================== LIDAR Parameters ============================================",
        "          0   SensorType          - Switch for lidar configuration (0 = None)",
        "          0   NumPulseGate        - Number of lidar measurement gates (used when SensorType = 3)",
        "         30   PulseSpacing        - Distance between range gates (m) (used when SensorType = 3)",
        "          0   NumBeam             - Number of lidar measurement beams (0-5) (used when SensorType = 1)",
        "       -200   FocalDistanceX      - Focal distance co-ordinates of the lidar beam in the x direction (m)",
        "          0   FocalDistanceY      - Focal distance co-ordinates of the lidar beam in the y direction (m)",
        "          0   FocalDistanceZ      - Focal distance co-ordinates of the lidar beam in the z direction (m)",
        "0.0 0.0 0.0   RotorApexOffsetPos  - Offset of the lidar from hub height (m)",
        "         17   URefLid             - Reference average wind speed for the lidar (m/s)",
        "       0.25   MeasurementInterval - Time between each measurement (s)",
        "      False   LidRadialVel        - TRUE => return radial component, FALSE => return 'x' direction estimate",
        "          1   ConsiderHubMotion   - Flag whether to consider the hub motion's impact on Lidar measurements"])
    _set(ifw, {"WindType": "3", "FileName_BTS": f'"{os.path.abspath(bts)}"', "WindVziList": f"{hub_height:.6f}"})
    return fst


def read_out(path: str) -> dict[str, np.ndarray]:
    """Channels of an OpenFAST text output file (``OutFileFmt = 1``), with ``RotTorq`` (kN m)
    and ``RotThrust`` (kN) taken from AeroDyn's rotor aerodynamic torque and thrust
    (``RtAeroMxh``, ``RtAeroFxh``, N m and N), what jaxrotor's channels of these names are;
    ElastoDyn's of the same names are the low-speed shaft's (``LSShftMxa``, ``LSShftFxa``),
    which include the rotor's inertial loads."""
    with open(path) as f:
        lines = f.read().splitlines()
    head = next(i for i, s in enumerate(lines) if s.split()[:1] == ["Time"])
    names = lines[head].split()
    data = np.array([[float(v) for v in s.split()] for s in lines[head + 2:] if s.strip()])
    out = {n: data[:, k] for k, n in enumerate(names)}
    out["ShaftTorq"], out["ShaftThrust"] = out["RotTorq"], out["RotThrust"]
    out["RotTorq"], out["RotThrust"] = out["RtAeroMxh"] / 1e3, out["RtAeroFxh"] / 1e3
    return out


def _stats(ch: dict[str, np.ndarray], t0: float) -> dict[str, float]:
    keep = ch["Time"] >= t0 - 1e-9
    dur = float(ch["Time"][keep][-1] - ch["Time"][keep][0])
    s = {n: np.asarray(ch[n])[keep] for n in CHANNELS}
    out = {}
    for n, label in (("RotSpeed", "RotSpeed (rpm)"), ("BldPitch1", "BldPitch1 (deg)"), ("OoPDefl1", "OoPDefl1 (m)"), ("IPDefl1", "IPDefl1 (m)"),
                     ("RootMxb1", "RootMxb1 (kN m)"), ("RootMyb1", "RootMyb1 (kN m)"),
                     ("RotTorq", "RotTorq (kN m)"), ("RotThrust", "RotThrust (kN)"), ("GenPwr", "GenPwr (kW)")):
        out[f"{label} mean"] = float(s[n].mean())
        out[f"{label} std"] = float(s[n].std())
    for n in ("RootMxb", "RootMyb"):
        dels = [float(damage_equivalent_load(s[f"{n}{j}"], dur, 10.0)) for j in (1, 2, 3)]
        out[f"{n}1 DEL m=10 (kN m)"] = dels[0]
        out[f"{n}1-3 DEL mean (kN m)"] = float(np.mean(dels))  # less of the blades' azimuths
    for n in ("Wind1VelX", "Wind1VelY", "Wind1VelZ"):
        out[f"hub {n} std (m/s)"] = float(s[n].std())
    return out


def _jaxrotor_channels(ds) -> dict[str, np.ndarray]:
    return {"Time": ds.Time.values, **{n: ds[n].values for n in (*CHANNELS, "Azimuth")}}


def azimuth_lag(t, of, jx) -> np.ndarray:
    """jaxrotor's rotor azimuth minus OpenFAST's at OpenFAST's times ``t``, deg, wrapped to
    (-180, 180]: how far apart the two rotors have turned."""
    a_of = np.interp(t, of["Time"], np.unwrap(np.radians(of["Azimuth"])))
    a_jx = np.interp(t, jx["Time"], np.unwrap(np.radians(jx["Azimuth"])))
    return np.degrees(np.angle(np.exp(1j * (a_jx - a_of))))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--openfast", default=shutil.which("openfast"), help="the OpenFAST executable")
    ap.add_argument("--wind", type=float, default=15.0, help="mean wind at hub height, m/s")
    ap.add_argument("--tmax", type=float, default=150.0, help="run length, s")
    ap.add_argument("--transient", type=float, default=30.0, help="left out of the statistics, s")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--pitch", type=float, default=15.0, help="fixed blade pitch, deg")
    ap.add_argument("--rpm", type=float, default=19.8, help="initial rotor speed, rpm")
    ap.add_argument("--skew", action="store_true", help="OpenFAST with the deck's skewed-wake model")
    ap.add_argument("--ua", action="store_true", help="OpenFAST with the deck's unsteady aerodynamics (UA_Mod 3)")
    ap.add_argument("--rosco", action="store_true",
                    help="closed loop: OpenFAST driving ROSCO's compiled controller (the rosco wheel's libdiscon.so), "
                         "jaxrotor its baseline controller, both on one DISCON.IN of jaxrotor's WindPACT tuning")
    ap.add_argument("--rotor-coupling", action="store_true",
                    help="jaxrotor with its rotor-elastic coupling terms (ElastoDyn's multibody equations couple the "
                         "rotor's rotation and the blades' deflection too; off: the thesis' comparison with FAST)")
    ap.add_argument("--out", default="/tmp/jaxrotor-openfast-turbulence", help="work folder")
    ap.add_argument("--json", default=os.path.join(os.path.dirname(__file__), "results", "openfast_turbulence.json"))
    args = ap.parse_args()
    if not args.openfast or not os.path.exists(args.openfast):
        print("no OpenFAST executable (--openfast PATH or openfast on PATH): nothing to compare. Build it from "
              "source (README, Benchmarks).")
        sys.exit(0)
    os.makedirs(args.out, exist_ok=True)
    common = dict(pitch=args.pitch, rpm=args.rpm, t_final=args.tmax, structural_model="elastodyn",
                  end_nodes="aerodyn", drag_in_induction=False, rotor_coupling=args.rotor_coupling)
    turbine = jr.windpact15()
    rosco = None
    if args.rosco:
        rosco = rosco_discon(turbine, args.out, wind=args.wind)
        common.update(controller="baseline", discon=rosco[1], pitch=rosco[2], rpm=rosco[3])
        args.pitch, args.rpm = rosco[2], rosco[3]
    generated, _, _ = sy.system_from_case(sy.Case(wind_speed=args.wind, turbulence_seed=args.seed, **common), turbine)
    field: TurbulentField = generated.wind
    hub = float(turbine.rotor.hub_height)
    fields = {"u, v, w": field, "u only": _u_only(field)}
    rows, series, walls = {}, {}, {}
    for name, fld in fields.items():
        tag = "uvw" if name == "u, v, w" else "u"
        bts = os.path.join(args.out, f"wind_{tag}.bts")
        write_bts(bts, fld, description=f"jaxrotor class A Kaimal, seed {args.seed}, {name}")
        # jaxrotor on the file it wrote
        case = sy.Case(bts=bts, **common)
        system, y0, solver = sy.system_from_case(case, turbine)
        jax.block_until_ready(sy.simulate(system, args.tmax, y0, solver=solver).ts)  # compile (the same shapes)
        t = time.perf_counter()
        sim = sy.simulate(system, args.tmax, y0, solver=solver)
        walls[f"jaxrotor, {name}"] = time.perf_counter() - t
        ds = sy.to_dataset(system, sim)
        dt_out = float(ds.Time.values[1] - ds.Time.values[0])
        jx = _jaxrotor_channels(ds)
        # OpenFAST on the same file
        folder = os.path.join(args.out, f"deck_{tag}")
        fst = write_deck(folder, bts, tmax=args.tmax, dt_out=dt_out, hub_height=hub, rpm=args.rpm,
                         pitch=args.pitch, skew=args.skew, ua=args.ua, rosco=rosco[:2] if rosco else None)
        t = time.perf_counter()
        log = os.path.join(folder, "openfast.log")
        with open(log, "w") as f:
            rc = subprocess.run([args.openfast, os.path.basename(fst)], cwd=os.path.dirname(fst), stdout=f,
                                stderr=subprocess.STDOUT).returncode
        walls[f"OpenFAST, {name}"] = time.perf_counter() - t
        if rc != 0:
            with open(log) as f:
                print(f.read()[-3000:])
            sys.exit(f"OpenFAST failed (rc {rc}); its log: {log}")
        of = read_out(fst[:-4] + ".out")
        rows[f"OpenFAST, {name}"] = _stats(of, args.transient)
        rows[f"jaxrotor, {name}"] = _stats(jx, args.transient)
        # correlation on the common time grid
        keep = of["Time"] >= args.transient - 1e-9
        tt = of["Time"][keep]
        series[name] = {n: float(np.corrcoef(np.interp(tt, jx["Time"], jx[n]), of[n][keep])[0, 1])
                        for n in ("RotSpeed", "BldPitch1", "OoPDefl1", "IPDefl1", "RootMyb1", "RootMxb1", "RotTorq")
                        if np.std(of[n][keep]) > 1e-9}
        lag = azimuth_lag(tt, of, jx)
        series[name]["azimuth lag rms (deg)"] = float(np.sqrt(np.mean(lag**2)))
        series[name]["azimuth lag at the end (deg)"] = float(lag[-1])
    control = ("closed loop, OpenFAST with ROSCO's compiled controller, jaxrotor with its baseline controller, one "
               "DISCON.IN" if args.rosco else f"pitch {args.pitch:g} deg")
    print(f"\n{args.tmax:g} s at {args.wind:g} m/s, class A, seed {args.seed}, {control}; statistics "
          f"over {args.transient:g}-{args.tmax:g} s; OpenFAST {'with' if args.skew else 'without'} the skew model, "
          f"{'with' if args.ua else 'without'} unsteady aerodynamics")
    print(f"{'quantity':30s} {'OpenFAST uvw':>13s} {'jaxrotor uvw':>13s} {'diff':>8s} {'OpenFAST u':>11s} "
          f"{'jaxrotor u':>11s} {'diff':>8s}")

    def diff(a, b):
        return f"{100 * (b / a - 1):+.1f} %" if abs(a) > 1e-9 else "-"

    for key in rows["OpenFAST, u, v, w"]:
        a, b = rows["OpenFAST, u, v, w"][key], rows["jaxrotor, u, v, w"][key]
        c, d = rows["OpenFAST, u only"][key], rows["jaxrotor, u only"][key]
        print(f"{key:30s} {a:13.4g} {b:13.4g} {diff(a, b):>8s} {c:11.4g} {d:11.4g} {diff(c, d):>8s}")
    for n in series["u, v, w"]:
        print(f"{n if 'azimuth' in n else 'correlation ' + n:30s} {series['u, v, w'][n]:27.4f} {'':8s} {series['u only'][n]:23.4f}")
    print("wall (s): " + ", ".join(f"{k} {v:.1f}" for k, v in walls.items()) + " (jaxrotor warm)")
    os.makedirs(os.path.dirname(args.json), exist_ok=True)
    with open(args.json, "w") as f:
        json.dump({"settings": {k: v for k, v in vars(args).items() if k != "json"}, "rows": rows,
                   "correlation": series, "wall_s": walls}, f, indent=1)
    print(f"written {args.json}")


def rosco_discon(turbine, folder: str, *, wind: float) -> tuple[str, str, float, float]:
    """ROSCO's compiled controller and a ``DISCON.IN`` of jaxrotor's WindPACT tuning
    (``jaxrotor.io.write_discon`` into the rosco wheel's NREL 5-MW example: the ``k w^2`` law,
    region 3 at constant torque, the gain-scheduled pitch PI, a first-order actuator; ROSCO's
    PI transitions with the TSR-tracking PI's tuning, as its toolbox does), and the initial
    pitch (deg) and rotor speed (rpm) of the steady schedule at ``wind``."""
    spec = importlib.util.find_spec("rosco")
    if spec is None or not spec.submodule_search_locations:
        sys.exit("--rosco needs ROSCO's compiled controller: pip install --no-deps rosco")
    root = Path(list(spec.submodule_search_locations)[0])
    lib, template = root / "lib" / "libdiscon.so", root.parent / "Examples" / "Test_Cases" / "NREL-5MW" / "DISCON.IN"
    system, _, _ = sy.system_from_case(sy.Case(wind_speed=wind, controller="baseline", t_final=1.0,
                                               structural_model="elastodyn", end_nodes="aerodyn",
                                               drag_in_induction=False, rotor_coupling=False), turbine)
    tuned, schedule = sy.tune_baseline_controller(system, region2="tsr-wind")
    t = system.controller.torque
    transitions = ct.TorqueTransitions(kp=tuned.tracking.kp, ki=tuned.tracking.ki,
                                       min_speed=0.3 * t.rated_generator_speed, min_torque=0.0,
                                       saturation_torque=t.rated_generator_torque)
    path = write_discon(Path(folder) / "DISCON.IN", system.controller, template, transitions=transitions,
                        fields={"LoggingLevel": 0})
    rated = float(t.rated_generator_speed) / float(turbine.drivetrain.gearbox_ratio)
    rpm = min(rated, float(schedule.tsr_opt) * wind / float(turbine.rotor.tip_radius)) * 30 / np.pi
    return str(lib), str(path), float(np.degrees(schedule.pitch_at(wind))), rpm


def _u_only(field: TurbulentField) -> TurbulentField:
    """The field's longitudinal component alone (``write_bts`` writes ``v = w = 0``)."""
    return eqx.tree_at(lambda f: f.data, field, field.data[:1])


if __name__ == "__main__":
    main()
