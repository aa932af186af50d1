"""OpenFAST deck validation: corruptions of the bundled WindPACT deck are rejected (or
warned about) with one-line messages that name the file, the line, the deck field and the
value as written; the bundled deck itself loads without any warning."""

import math
import re
import shutil
import warnings

import jax
import numpy as np
import pytest

import jaxrotor as jr
from jaxrotor.errors import PlausibilityWarning
from jaxrotor.turbine import plausibility, windpact15_path

FST = "WP_VSP_WTurb/WP_VSP_WTurb.fst"
ED = "WP_VSP_WTurb/WP_VSP_WTurb_ElastoDyn.dat"
SD = "WP_VSP_WTurb/WP_VSP_WTurb_ServoDyn.dat"
AD = "WP_VSP_WTurb/WP_Baseline_AeroDyn15_Dynin.dat"
EDB = "WP_Baseline/Baseline_Blade.dat"
ADB = "WP_Baseline/WP_Baseline_AeroDyn_blade.dat"
S818 = "WP_Baseline/Airfoils/s818_2703.dat"

# first table row (1-based line) of the tables the edits touch
ADB_ROW1, EDB_ROW1, S818_ROW1 = 7, 17, 55
ADB_COL = {"BlSpn": 0, "BlTwist": 4, "BlChord": 5, "BlAFID": 6}
EDB_COL = {"BlFract": 0, "StrcTwst": 1, "BMassDen": 2, "FlpStff": 3, "EdgStff": 4}
S818_COL = {"Alpha": 0, "Cl": 1, "Cd": 2}


# --- edits: each takes and returns the file's lines (no line endings) ----------------------------
def _set_token(line, j, value):
    a, b = [m.span() for m in re.finditer(r"\S+", line)][j]
    return line[:a] + value + line[b:]


def field(label, value):
    """Set the value of the field ``label``."""
    def edit(lines):
        n = next(i for i, s in enumerate(lines) if s.split()[1:2] == [label])
        lines[n] = _set_token(lines[n], 0, value)
        return lines
    return edit


def cell(first, cols, row, col, value):
    """Set table cell (1-based ``row``, column ``col``) of the table starting at line ``first``."""
    def edit(lines):
        n = first + row - 2
        lines[n] = _set_token(lines[n], cols[col], value)
        return lines
    return edit


def swap(first, cols, n_rows, a, b):
    """Swap two columns of a table."""
    def edit(lines):
        for n in range(first - 1, first - 1 + n_rows):
            tok = lines[n].split()
            line = _set_token(lines[n], cols[a], tok[cols[b]])
            lines[n] = _set_token(line, cols[b], tok[cols[a]])
        return lines
    return edit


def insert(after, text):
    """Insert a line after 1-based line ``after``."""
    def edit(lines):
        return lines[:after] + [text] + lines[after:]
    return edit


def delete(line):
    def edit(lines):
        return lines[: line - 1] + lines[line:]
    return edit


def both(*edits):
    def edit(lines):
        for e in edits:
            lines = e(lines)
        return lines
    return edit


def adb_cell(row, col, value):
    return cell(ADB_ROW1, ADB_COL, row, col, value)


def edb_cell(row, col, value):
    return cell(EDB_ROW1, EDB_COL, row, col, value)


def polar_cell(row, col, value):
    return cell(S818_ROW1, S818_COL, row, col, value)


E, W = jr.InputError, PlausibilityWarning

# (name, file, edit, expected class, regex the message must match). Line numbers are the
# file's own (1-based, as an editor shows them), values as written in the edit.
CASES = [
    # 1. a count of zero: was a bare IndexError
    ("NumAlf 0", S818, field("NumAlf", "0"), E,
     r"s818_2703\.dat:52: NumAlf = 0 is impossible: expected NumAlf >= 2"),
    # 2. absurd values, negative drag
    ("chord 1e300", ADB, adb_cell(5, "BlChord", "1e300"), E,
     r"WP_Baseline_AeroDyn_blade\.dat:11: BlChord \(row 5\) = 1e300 m is impossible: expected 0 < BlChord <= 33\.25 m"),
    ("Cl 1e300", S818, polar_cell(26, "Cl", "1e300"), E,
     r"s818_2703\.dat:80: Cl \(row 26\) = 1e300 is impossible: expected -6 <= Cl <= 6"),
    ("BMassDen 1e300", EDB, edb_cell(3, "BMassDen", "1e300"), E,
     r"Baseline_Blade\.dat:19: BMassDen \(row 3\) = 1e300 kg/m is impossible: "
     r"expected 0 < BMassDen <= 5\.906e\+04 kg/m"),
    ("FlpStff 1e300", EDB, edb_cell(3, "FlpStff", "1e300"), E,
     r"Baseline_Blade\.dat:19: FlpStff \(row 3\) = 1e300 N m\^2 is impossible: expected 0 < FlpStff <= 9\.9\d*e\+11"),
    ("EdgStff 1e300", EDB, edb_cell(20, "EdgStff", "1e300"), E,
     r"Baseline_Blade\.dat:36: EdgStff \(row 20\) = 1e300 N m\^2 is impossible"),
    ("TipRad 1e300", ED, field("TipRad", "1e300"), E,
     r"ElastoDyn\.dat:45: TipRad = 1e300 m is impossible: the AeroDyn blade ends at HubRad \+ BlSpn \(row 17\) "
     r"= 1\.75 \+ 3\.3250000E\+01 = 35 m \(.*AeroDyn_blade\.dat:23\), 1e\+300 m short of the tip"),
    ("Cd negative", S818, polar_cell(26, "Cd", "-0.0087"), E,
     r"s818_2703\.dat:80: Cd \(row 26\) = -0\.0087 is impossible: expected 0 <= Cd <= 6"),
    # 3. plausible but wrong
    ("BlTwist/BlChord columns swapped", ADB, swap(ADB_ROW1, ADB_COL, 17, "BlTwist", "BlChord"), W,
     r"AeroDyn_blade\.dat:7: BlChord \(row 1\) = 1\.1100000E\+01 m is unusual: expected BlChord <= 7 m "
     r"\(NumBl x BlChord / TipRad <= 0\.6.*\(and 5 more rows\)"),
    ("BMassDen/FlpStff columns swapped", EDB, swap(EDB_ROW1, EDB_COL, 21, "BMassDen", "FlpStff"), E,
     r"Baseline_Blade\.dat:17: BMassDen \(row 1\) = 7\.681460000000000E\+09 kg/m is impossible"),
    ("NumBlNds one short", ADB, field("NumBlNds", "16"), E,
     r"AeroDyn_blade\.dat:4: NumBlNds = 16 but the table lists 17 rows \(lines 7-23\): the last 1 would be ignored"),
    ("NBlInpSt one short", EDB, field("NBlInpSt", "20"), E,
     r"Baseline_Blade\.dat:4: NBlInpSt = 20 but the table lists 21 rows \(lines 17-37\)"),
    ("NumAlf one short", S818, field("NumAlf", "56"), E,
     r"s818_2703\.dat:52: NumAlf = 56 but the table lists 57 rows \(lines 55-111\)"),
    ("tip node dropped (row and count)", ADB, both(delete(23), field("NumBlNds", "16")), W,
     r"ElastoDyn\.dat:45: TipRad = 35 m is unusual: the AeroDyn blade ends at HubRad \+ BlSpn \(row 16\) = "
     r"1\.75 \+ 3\.2141670E\+01 = 33\.8917 m .*1\.108 m short of the tip; expected a gap <= 0\.5% of the blade length"),
    ("extra row below a comment", ADB, both(insert(23, "! old tip node"), insert(24, "3.3250000E+01   0.0 "
                                                   "0.0 0.0 8.0E-02 9.8E-01 4 0.0 0.0 0.0 0.0 0.0 0.0")), W,
     r"AeroDyn_blade\.dat:4: NumBlNds = 17 is unusual: 1 more table row follows after a blank or comment line "
     r"\(lines 25-25\); OpenFAST ignores them"),
    ("NumBlNds one long", ADB, field("NumBlNds", "18"), E,
     r"AeroDyn_blade\.dat:4: NumBlNds = 18 but the table has only 17 rows \(lines 7-23\)"),
    ("NBlInpSt one long", EDB, field("NBlInpSt", "22"), E,
     r"Baseline_Blade\.dat:4: NBlInpSt = 22 but the table has only 21 rows \(lines 17-37\); "
     r"line 38 is not a table row"),
    ("duplicated key (ElastoDyn)", ED, insert(46, "        2.0   HubRad      - duplicate"), E,
     r"ElastoDyn\.dat:47: field 'HubRad' is given twice, at line 46 \(1\.75\) and at line 47 \(2\.0\)"),
    ("duplicated key (blade file)", EDB, insert(5, "        1.0   BldFlDmp(1) - duplicate"), E,
     r"Baseline_Blade\.dat:6: field 'BldFlDmp\(1\)' is given twice, at line 5 \(3\.882\) and at line 6 \(1\.0\)"),
    ("duplicated key (.fst)", FST, insert(25, "      1.000   AirDens         - duplicate"), E,
     r"WP_VSP_WTurb\.fst:26: field 'AirDens' is given twice, at line 25 \(1\.225\) and at line 26 \(1\.000\)"),
    ("BldFl1Sh sum 1.1", EDB, field("BldFl1Sh(6)", "-0.7628"), E,
     r"Baseline_Blade\.dat:39: BldFl1Sh\(2\.\.6\) = 0\.0838, 1\.6525, -1\.5682, 1\.6947, -0\.7628 \(lines 39-43\) "
     r"sum to 1\.1, impossible: expected a sum of 1 within 0\.0015"),
    ("BldEdgSh sum 0.9899", EDB, field("BldEdgSh(6)", "-2.2246"), E,
     r"Baseline_Blade\.dat:49: BldEdgSh\(2\.\.6\) = 0\.3165, 3\.2618, -6\.4005, 6\.0367, -2\.2246 \(lines 49-53\) "
     r"sum to 0\.9899"),
    # 4. messages in the deck's language
    ("VS_Rgn2K negative", SD, field("VS_Rgn2K", "-0.002585"), E,
     r"ServoDyn\.dat:30: VS_Rgn2K = -0\.002585 N m/rpm\^2 is impossible: expected VS_Rgn2K >= 0"),
    ("VS_Rgn2K x VS_RtGnSp^2 above VS_RtTq", SD, field("VS_Rgn2K", "0.02585"), E,
     r"ServoDyn\.dat:30: VS_Rgn2K = 0\.02585 N m/rpm\^2 is impossible: expected VS_Rgn2K x VS_RtGnSp\^2 <= "
     r"VS_RtTq = 8376\.58 N m \(line 29; ServoDyn\)"),
    ("damping 388.2 %", EDB, field("BldFlDmp(1)", "388.2"), E,
     r"Baseline_Blade\.dat:5: BldFlDmp\(1\) = 388\.2 % is impossible: expected 0 <= BldFlDmp\(1\) <= 100 %"),
    ("damping negative", EDB, field("BldEdDmp(1)", "-5.9"), E,
     r"Baseline_Blade\.dat:7: BldEdDmp\(1\) = -5\.9 % is impossible: expected 0 <= BldEdDmp\(1\) <= 100 %"),
    ("damping 30 %", EDB, field("BldEdDmp(1)", "30"), W,
     r"Baseline_Blade\.dat:7: BldEdDmp\(1\) = 30 % is unusual: expected BldEdDmp\(1\) <= 20 %"),
    ("NumAFfiles too large", AD, field("NumAFfiles", "5"), E,
     r"Dynin\.dat:46: NumAFfiles = 5 but only 4 airfoil file names are listed \(lines 47-50\)"),
    ("NumAFfiles too small", AD, field("NumAFfiles", "3"), E,
     r"Dynin\.dat:46: NumAFfiles = 3 but 4 airfoil file names are listed \(lines 47-50\)"),
    ("EDFile missing", FST, field("EDFile", '"WP_VSP_WTurb_ElastoDyn_missing.dat"'), E,
     r"WP_VSP_WTurb\.fst:34: EDFile = \"WP_VSP_WTurb_ElastoDyn_missing\.dat\": file not found \(.*missing\.dat\)"),
    ("BldFile(1) missing", ED, field("BldFile(1)", '"../WP_Baseline/missing.dat"'), E,
     r"ElastoDyn\.dat:91: BldFile\(1\) = \"\.\./WP_Baseline/missing\.dat\": file not found"),
    ("AFNames entry missing", AD, lambda lines: [s.replace("s825_2103", "s825_missing") for s in lines], E,
     r"Dynin\.dat:49: AFNames entry \"\.\./WP_Baseline/Airfoils/s825_missing\.dat\": file not found"),
    ("\\r\\r\\n endings, bad HubRad", ED, field("HubRad", "-1.75"), E,
     r"ElastoDyn\.dat:46: HubRad = -1\.75 m is impossible: expected HubRad >= 0 m"),
    ("\\r\\r\\n endings, bad chord", ADB, adb_cell(17, "BlChord", "-9.8000000E-01"), E,
     r"AeroDyn_blade\.dat:23: BlChord \(row 17\) = -9\.8000000E-01 m is impossible: expected 0 < BlChord"),
    ("Cl not a number", S818, polar_cell(26, "Cl", "0.5x70"), E,
     r"s818_2703\.dat:80: Cl \(row 26\) = '0\.5x70' is not a number"),
    ("BMassDen nan", EDB, edb_cell(4, "BMassDen", "nan"), E,
     r"Baseline_Blade\.dat:20: BMassDen \(row 4\) = nan is not a finite number"),
    ("InCol_Cl beyond the table", AD, field("InCol_Cl", "5"), E,
     r"cylinder\.dat:55: polar row 1 has 4 columns, but InCol_Cl = 5 \(.*Dynin\.dat:42\) reads column 5"),
    # 5. physical ranges
    ("chord longer than the blade", ADB, adb_cell(5, "BlChord", "40.0"), E,
     r"AeroDyn_blade\.dat:11: BlChord \(row 5\) = 40\.0 m is impossible: expected 0 < BlChord <= 33\.25 m"),
    ("chord 8 m", ADB, adb_cell(5, "BlChord", "8.0"), W,
     r"AeroDyn_blade\.dat:11: BlChord \(row 5\) = 8\.0 m is unusual: expected BlChord <= 7 m"),
    ("BlTwist 111 deg", ADB, adb_cell(1, "BlTwist", "111.0"), E,
     r"AeroDyn_blade\.dat:7: BlTwist \(row 1\) = 111\.0 deg is impossible: expected -90 <= BlTwist <= 90 deg"),
    ("BlTwist 60 deg", ADB, adb_cell(1, "BlTwist", "60.0"), W,
     r"AeroDyn_blade\.dat:7: BlTwist \(row 1\) = 60\.0 deg is unusual: expected -45 <= BlTwist <= 45 deg"),
    ("BlSpn not increasing", ADB, adb_cell(5, "BlSpn", "5.0"), E,
     r"AeroDyn_blade\.dat:11: BlSpn \(row 5\) = 5\.0 m is impossible: expected BlSpn above BlSpn \(row 4\) = "
     r"5\.5416700E\+00 m \(line 10\)"),
    ("BlSpn not starting at 0", ADB, adb_cell(1, "BlSpn", "0.5"), E,
     r"AeroDyn_blade\.dat:7: BlSpn \(row 1\) = 0\.5 m is impossible: expected BlSpn = 0 in the first row"),
    ("BlAFID beyond NumAFfiles", ADB, adb_cell(17, "BlAFID", "5"), E,
     r"AeroDyn_blade\.dat:23: BlAFID \(row 17\) = 5 is impossible: expected BlAFID <= NumAFfiles = 4 "
     r"\(.*Dynin\.dat:46\)"),
    ("Cl 7", S818, polar_cell(26, "Cl", "7.0"), E,
     r"s818_2703\.dat:80: Cl \(row 26\) = 7\.0 is impossible: expected -6 <= Cl <= 6"),
    ("Cl 3.5", S818, polar_cell(26, "Cl", "3.5"), W,
     r"s818_2703\.dat:80: Cl \(row 26\) = 3\.5 is unusual: expected -3 <= Cl <= 3"),
    ("Cd 4", S818, polar_cell(10, "Cd", "4.0"), W,
     r"s818_2703\.dat:64: Cd \(row 10\) = 4\.0 is unusual: expected Cd <= 3"),
    ("RelThickness negative", S818, insert(6, "       -0.2   RelThickness      ! relative thickness"), E,
     r"s818_2703\.dat:7: RelThickness = -0\.2 is impossible: expected RelThickness >= 0"),
    ("Alpha not from -180", S818, polar_cell(1, "Alpha", "-170.00"), E,
     r"s818_2703\.dat:55: Alpha \(row 1\) = -170\.00 deg is impossible: expected -180 deg in the first row"),
    ("Alpha not increasing", S818, polar_cell(20, "Alpha", "-9.00"), E,
     r"s818_2703\.dat:74: Alpha \(row 20\) = -9\.00 deg is impossible: expected Alpha above Alpha \(row 19\) = "
     r"-8\.00 deg \(line 73\)"),
    ("BMassDen 2e4 kg/m", EDB, edb_cell(1, "BMassDen", "2.0E+04"), W,
     r"Baseline_Blade\.dat:17: BMassDen \(row 1\) = 2\.0E\+04 kg/m is unusual: expected BMassDen <= 1\.505e\+04 kg/m"),
    ("BMassDen negative", EDB, edb_cell(4, "BMassDen", "-1.839050000000000E+02"), E,
     r"Baseline_Blade\.dat:20: BMassDen \(row 4\) = -1\.839050000000000E\+02 kg/m is impossible: "
     r"expected BMassDen > 0"),
    ("FlpStff 5e11", EDB, edb_cell(1, "FlpStff", "5.0E+11"), W,
     r"Baseline_Blade\.dat:17: FlpStff \(row 1\) = 5\.0E\+11 N m\^2 is unusual: "
     r"expected FlpStff <= 1\.887e\+11 N m\^2"),
    ("EdgStff per mass below 1 m^2/s^2", EDB, edb_cell(10, "EdgStff", "1.0E+02"), E,
     r"Baseline_Blade\.dat:26: EdgStff \(row 10\) / BMassDen \(row 10\) = 1\.0E\+02 / 1\.481720000000000E\+02 = "
     r"0\.6749 m\^2/s\^2 is impossible: expected 1 <= EdgStff/BMassDen"),
    ("BlFract not ending at 1", EDB, edb_cell(21, "BlFract", "0.99"), E,
     r"Baseline_Blade\.dat:37: BlFract \(row 21\) = 0\.99 is impossible: expected BlFract = 1 in the last row"),
    ("StrcTwst 190 deg", EDB, edb_cell(1, "StrcTwst", "190.0"), E,
     r"Baseline_Blade\.dat:17: StrcTwst \(row 1\) = 190\.0 deg is impossible: expected -180 < StrcTwst <= 180 deg"),
    ("AdjBlMs 0", EDB, field("AdjBlMs", "0"), E,
     r"Baseline_Blade\.dat:11: AdjBlMs = 0 is impossible: expected AdjBlMs > 0"),
    ("HubRad = TipRad", ED, field("HubRad", "35"), E,
     r"ElastoDyn\.dat:46: HubRad = 35 m is impossible: expected HubRad < TipRad = 35 m \(line 45\)"),
    ("HubRad 12 m of 45.25 m", ED, both(field("HubRad", "12"), field("TipRad", "45.25")), W,
     r"ElastoDyn\.dat:46: HubRad = 12 m is unusual: expected HubRad <= 11\.31 m \(0\.25 x TipRad"),
    ("hub height below the tip", ED, field("TowerHt", "20"), E,
     r"ElastoDyn\.dat:64: the hub height TowerHt \+ Twr2Shft \+ OverHang x sin\(ShftTilt\) = 20 \+ 1\.61 \+ "
     r"-3\.3 x sin\(-5 deg\) \(lines 54-64\) = 21\.8976 m is impossible: expected a hub height above TipRad = 35 m"),
    ("hub height 1e300", ED, field("Twr2Shft", "1e300"), W,
     r"ElastoDyn\.dat:64: the hub height TowerHt \+ Twr2Shft \+ OverHang x sin\(ShftTilt\) = 82\.39 \+ 1e300 \+ "
     r"-3\.3 x sin\(-5 deg\) \(lines 54-64\) = 1e\+300 m is unusual: expected a hub height <= 300 m"),
    ("HubMass 1e300", ED, field("HubMass", "1e300"), W,
     r"ElastoDyn\.dat:76: HubMass = 1e300 kg is unusual: expected HubMass <= 1\.307e\+05 kg \(10 x the blades' mass"),
    ("GenIner 1e300", ED, field("GenIner", "1e300"), W,
     r"ElastoDyn\.dat:78: GenIner = 1e300 kg m\^2 is unusual: expected GenIner <= 3775 kg m\^2"),
    ("GBRatio 1e300", ED, field("GBRatio", "1e300"), W,
     r"ElastoDyn\.dat:116: GBRatio = 1e300 is unusual: expected GBRatio <= 200"),
    ("DTTorSpr 1e300", ED, field("DTTorSpr", "1e300"), W,
     r"ElastoDyn\.dat:117: DTTorSpr = 1e300 N m/rad, a torsional frequency of 2\.651e\+146 Hz is unusual: "
     r"expected frequency <= 300 Hz"),
    ("VS_RtGnSp 1e300", SD, field("VS_RtGnSp", "1e300"), E,
     r"ServoDyn\.dat:28: VS_RtGnSp = 1e300 rpm is impossible: expected 0 < VS_RtGnSp <= 8160 rpm \(a tip speed"),
    ("VS_RtTq 1e300", SD, field("VS_RtTq", "1e300"), W,
     r"ServoDyn\.dat:29: VS_RtTq = 1e300 N m is unusual: expected VS_RtTq <= 2\.001e\+05 N m \(a rated power"),
    ("Gravity 1e300", FST, field("Gravity", "1e300"), W,
     r"WP_VSP_WTurb\.fst:24: Gravity = 1e300 m/s\^2 is unusual: expected 9\.7 <= Gravity <= 9\.9 m/s\^2"),
    ("ShftTilt 95 deg", ED, field("ShftTilt", "95"), E,
     r"ElastoDyn\.dat:56: ShftTilt = 95 deg is impossible: expected -90 <= ShftTilt <= 90 deg"),
    ("PreCone 20 deg", ED, field("PreCone(1)", "20"), W,
     r"ElastoDyn\.dat:47: PreCone\(1\) = 20 deg is unusual: expected -15 <= PreCone\(1\) <= 15 deg"),
    ("NumBl 0", ED, field("NumBl", "0"), E,
     r"ElastoDyn\.dat:44: NumBl = 0 is impossible: expected NumBl >= 1"),
    ("GBoxEff as a fraction", ED, field("GBoxEff", "1.0"), W,
     r"ElastoDyn\.dat:\d+: GBoxEff = 1\.0 % is unusual: expected 80 <= GBoxEff <= 100 %"),
    ("GenEff 950 %", SD, field("GenEff", "950"), E,
     r"ServoDyn\.dat:21: GenEff = 950 % is impossible: expected 0 < GenEff <= 100 %"),
    ("AirDens 12.25", FST, field("AirDens", "12.25"), W,
     r"WP_VSP_WTurb\.fst:25: AirDens = 12\.25 kg/m\^3 is unusual: expected 0\.7 <= AirDens <= 1\.6 kg/m\^3"),
]

_MODEL_NAMES = re.compile(r"\b(AeroBlade|StructuralBlade|Rotor|Drivetrain|TorqueController|Environment|Airfoil|"
                          r"PolarTable|Turbine)\b")


@pytest.fixture()
def deck_copy(tmp_path):
    """A writable copy of the bundled OpenFAST deck."""
    shutil.copytree(windpact15_path() / "openfast", tmp_path / "openfast")
    return tmp_path / "openfast"


def _corrupt(deck, rel, edit, eol="\r\n"):
    path = deck / rel
    with open(path, newline="") as fh:
        lines = fh.read().split("\r\n")
    text = eol.join(edit(lines))
    with open(path, "w", newline="") as fh:
        fh.write(text)


def _check_message(message, regex):
    assert "\n" not in message and "\r" not in message, f"not one line: {message!r}"
    assert re.search(regex, message), f"{message!r} does not match {regex!r}"
    assert re.search(r"\.(dat|fst):\d+: ", message), f"no file:line: {message!r}"
    assert not _MODEL_NAMES.search(message), f"names a model field: {message!r}"


@pytest.mark.parametrize("name, rel, edit, expected, regex", CASES, ids=[c[0] for c in CASES])
def test_corruption_is_reported(deck_copy, name, rel, edit, expected, regex):
    _corrupt(deck_copy, rel, edit, eol="\r\r\n" if "\\r\\r\\n" in name else "\r\n")
    fst = deck_copy / FST
    if expected is PlausibilityWarning:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            jr.load_openfast(fst)
        messages = [str(w.message) for w in caught if issubclass(w.category, PlausibilityWarning)]
        assert messages, "no PlausibilityWarning"
        for m in messages:
            assert "\n" not in m
        matching = [m for m in messages if re.search(regex, m)]
        assert matching, f"no warning matches {regex!r}: {messages}"
        _check_message(matching[0], regex)
    else:
        with pytest.raises(expected) as info:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", PlausibilityWarning)
                jr.load_openfast(fst)
        _check_message(str(info.value), regex)


def test_enough_corruptions():
    assert len(CASES) >= 25
    assert {c[3] for c in CASES} == {jr.InputError, PlausibilityWarning}


def test_bundled_deck_loads_without_any_warning():
    fst = windpact15_path() / "openfast" / FST
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        t = jr.load_openfast(fst, name="WindPACT-1.5MW")
        jr.load_openfast(elastodyn=fst.parent / "WP_VSP_WTurb_ElastoDyn.dat",
                         aerodyn=fst.parent / "WP_Baseline_AeroDyn15.dat",
                         servodyn=fst.parent / "WP_VSP_WTurb_ServoDyn.dat")
    leaves = jax.tree_util.tree_leaves(t)
    for a, b in zip(leaves, jax.tree_util.tree_leaves(jr.windpact15())):
        np.testing.assert_array_equal(a, b)


def test_bundled_deck_values_unchanged(windpact, windpact_ccblade):
    """Values recorded before the deck validation was added, bit for bit (math.fsum of
    each array, printed with repr)."""
    recorded = [
        (windpact, "aero_blade.polars.alpha", 1.064650843716541),
        (windpact, "aero_blade.polars.cl", 303.21),
        (windpact, "aero_blade.polars.cd", 601.6659),
        (windpact, "aero_blade.twist", 1.4446090218757066),
        (windpact, "structural_blade.mass_density", 3779.379),
        (windpact, "structural_blade.flap_stiffness", 12424680000.0),
        (windpact, "structural_blade.edge_stiffness", 15485500000.0),
        (windpact, "structural_blade.structural_twist", 1.8727382873899157),
        (windpact, "controller.region2_gain", 0.23572373374389885),
        (windpact, "rotor.hub_height", 84.28761395106727),
        (windpact_ccblade, "aero_blade.polars.cl", 6368.007500329125),
    ]
    for turbine, path, total in recorded:
        value = turbine
        for attr in path.split("."):
            value = getattr(value, attr)
        assert math.fsum(np.ravel(np.asarray(value))) == total, path
    assert windpact.aero_blade.polars.cl.shape == (17, 57)


@pytest.mark.parametrize("variant", ["LF", "CRCRLF", "mode shape sum 1.001", "Fortran D exponent"])
def test_valid_variants_load_without_warning(deck_copy, windpact, variant):
    if variant == "LF":
        for rel in (ED, EDB, ADB, S818):
            _corrupt(deck_copy, rel, lambda lines: lines, eol="\n")
    elif variant == "CRCRLF":
        for rel in (FST, ED, SD, AD, EDB, ADB, S818):
            _corrupt(deck_copy, rel, lambda lines: lines, eol="\r\r\n")
    elif variant == "mode shape sum 1.001":  # ElastoDyn accepts |sum - 1| <= 0.0015
        _corrupt(deck_copy, EDB, field("BldFl2Sh(6)", "-9.0111"))
    else:
        _corrupt(deck_copy, EDB, edb_cell(1, "BMassDen", "1.447607000000000D+03"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        t = jr.load_openfast(deck_copy / FST)
    np.testing.assert_array_equal(t.aero_blade.chord, windpact.aero_blade.chord)
    np.testing.assert_array_equal(t.structural_blade.mass_density, windpact.structural_blade.mass_density)


def test_component_readers_check_their_file(deck_copy):
    """The standalone readers apply the checks that need their file only."""
    _corrupt(deck_copy, S818, field("NumAlf", "0"))
    with pytest.raises(jr.InputError, match=r"s818_2703\.dat:52: NumAlf = 0 is impossible"):
        jr.turbine.read_airfoil(deck_copy / S818)
    _corrupt(deck_copy, EDB, swap(EDB_ROW1, EDB_COL, 21, "BMassDen", "FlpStff"))
    with pytest.raises(jr.InputError, match=r"Baseline_Blade\.dat:17: FlpStff \(row 1\) / BMassDen \(row 1\) = "
                                            r"1\.447607000000000E\+03 / 7\.681460000000000E\+09 = 1\.885e-07"):
        jr.turbine.read_elastodyn_blade(deck_copy / EDB)
    _corrupt(deck_copy, ADB, adb_cell(3, "BlTwist", "100"))
    with pytest.raises(jr.InputError, match=r"AeroDyn_blade\.dat:9: BlTwist \(row 3\) = 100 deg is impossible"):
        jr.turbine.read_aerodyn_blade(deck_copy / ADB)


def test_bounds_pass_the_bundled_deck_with_margin(windpact):
    """The scaled bounds sit well away from the bundled turbine's values."""
    c = float(np.max(windpact.aero_blade.chord))
    s = windpact.structural_blade
    assert float(np.max(s.mass_density)) < plausibility.mass_density(c).warn_hi / 10
    assert float(np.max(s.flap_stiffness)) < plausibility.bending_stiffness(c).warn_hi / 10
    ratio = np.concatenate([np.asarray(s.flap_stiffness / s.mass_density),
                            np.asarray(s.edge_stiffness / s.mass_density)])
    bounds = plausibility.stiffness_per_mass(c)
    assert ratio.min() > 1e4 * bounds.lo and ratio.max() < bounds.warn_hi / 10
    assert 3 * c / 35.0 < plausibility.SOLIDITY_CHORD_MAX / 2


def test_warnings_point_at_the_caller(deck_copy):
    _corrupt(deck_copy, EDB, field("BldEdDmp(1)", "30"))
    with pytest.warns(PlausibilityWarning, match=r"BldEdDmp\(1\) = 30 % is unusual") as caught:
        jr.load_openfast(deck_copy / FST)
    assert [w.filename for w in caught] == [__file__]
