"""One declaration per setting: every CLI flag, TOML key and documentation row comes from
the declarations; every documented key round-trips; unknown keys and wrong types are
rejected by name; every command answers bad input with one line and exit status 2."""

import math
from pathlib import Path

import pytest

import jaxrotor as jr
from jaxrotor._settings import Setting
from jaxrotor.cli import COMMANDS, build_parser, main, settings_markdown
from jaxrotor.system import Case, case_settings, read_case

README = Path(__file__).resolve().parents[2] / "README.md"


def _other_value(s: Setting):
    """A valid value of ``s`` different from its default."""
    if s.type is bool:
        return not s.default
    if s.choices:
        return next(c for c in s.choices if c != s.default)
    if s.type is tuple:
        return tuple(float(i + 1) for i in range(s.length))
    if s.type is str:
        return "x"
    lo = s.minimum if s.minimum is not None else 0.0
    hi = s.maximum if s.maximum is not None else lo + 10.0
    v = lo + 0.25 * (min(hi, lo + 10.0) - lo)
    if s.type is int:
        v = int(math.ceil(v)) if math.ceil(v) != s.default else int(math.ceil(v)) + 1
    return v


def _toml(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, tuple):
        return "[" + ", ".join(repr(x) for x in v) + "]"
    return repr(v)


def _names(s: Setting):
    """Every TOML spelling of ``s``: (table or None, key)."""
    out = [(None, s.toml_key)]
    if s.table:
        out.append((s.table, s.toml_key))
    for alias in s.key_aliases:
        table, _, key = alias.rpartition(".")
        out.append((table or None, key))
    return out


CASE_SETTINGS = case_settings()


@pytest.mark.parametrize("setting", CASE_SETTINGS, ids=[s.name for s in CASE_SETTINGS])
def test_every_toml_key_round_trips(tmp_path, setting):
    v = _other_value(setting)
    extra = {}
    if setting.name in ("bts", "fst", "discon"):
        (tmp_path / "x").write_text("")
    if setting.name == "turbulence_intensity":
        extra["turbulence_seed"] = 1
    if setting.name == "dt_save":
        v = 0.5
    if setting.name == "noise":
        v = "RotSpeed=0.02"
    if setting.name == "noise_seed":
        extra["noise"] = "default"
    if setting.name in ("discon", "region3", "region2", "peak_shaving", "wind_estimator"):
        extra["controller"] = "baseline"
    if setting.name == "wind_estimator":
        extra["region2"] = "tsr-wind"
    if setting.name in ("gdw_swirl", "gdw_min_wind"):
        extra["inflow_model"] = "gdw"
    for table, key in _names(setting):
        head = "".join(f"{k} = {_toml(x)}\n" for k, x in extra.items())  # top-level keys before any table
        body = f"[{table}]\n{key} = {_toml(v)}\n" if table else f"{key} = {_toml(v)}\n"
        path = tmp_path / "case.toml"
        path.write_text(head + body)
        case = read_case(path)
        got = getattr(case, setting.name)
        if setting.name in ("bts", "fst", "discon"):
            assert Path(got) == (tmp_path / "x").resolve()
        else:
            assert got == v, (table, key)
        assert case.source(setting.name).startswith(f"{path}:")


@pytest.mark.parametrize("setting", CASE_SETTINGS, ids=[s.name for s in CASE_SETTINGS])
def test_a_wrong_toml_type_is_rejected_by_name(tmp_path, setting):
    wrong = '"1.0"' if setting.type is not str else "1.0"
    path = tmp_path / "case.toml"
    path.write_text(f"{setting.toml_key} = {wrong}\n")
    with pytest.raises(jr.InputError, match=rf"case.toml:1: {setting.toml_key}: must be"):
        read_case(path)


def test_unknown_keys_and_tables_are_rejected_by_name(tmp_path):
    path = tmp_path / "case.toml"
    for text, match in [("pitchh = 3\n", r"case.toml:1: pitchh: unknown key"),
                        ("[switches]\ngravityy = true\n", r"case.toml:2: \[switches\] gravityy: unknown key"),
                        ("[nosuch]\na = 1\n", r"case.toml:2: \[nosuch\] a: unknown key \(no table \[nosuch\]\)"),
                        ('[[faults]]\nkind = "ice"\nblade = 1\nelement = 2\nmass_factor = 3.0\n',
                         r"case.toml:1: \[\[faults\]\] number 1: unknown key 'mass_factor' for kind = 'ice'"),
                        ('[[faults]]\nkind = "snow"\nblade = 1\nelement = 2\n', r"kind: must be one of"),
                        ('[switches]\ngravity = "false"\n',
                         r"case.toml:2: \[switches\] gravity: must be true or false, got the string 'false'"),
                        ("wind = 12.0\nwind_speed = 13.0\n", r"wind_speed is given twice")]:
        path.write_text(text)
        with pytest.raises(jr.InputError, match=match):
            read_case(path)


def test_faults_are_one_based_and_checked_against_the_turbine(windpact, tmp_path):
    from jaxrotor.system import model_faults

    path = tmp_path / "case.toml"
    path.write_text('[[faults]]\nkind = "ice"\nblade = 3\nelement = 6\nfactor = 3.0\n')
    case = read_case(path)
    (fault,) = model_faults(case, windpact)
    assert fault.blade == 2 and fault.elements == (5,) and float(fault.mass_factor) == 3.0  # 0-based in the model
    path.write_text('[[faults]]\nkind = "ice"\nblade = 4\nelement = 6\n')
    with pytest.raises(jr.InputError, match=r"case.toml:1: \[\[faults\]\] number 1: blade 4 does not exist"):
        model_faults(read_case(path), windpact)


def test_imbalance_faults_from_toml(windpact, tmp_path):
    """``pitch_offset`` (deg) and ``point_mass`` (m from the rotor apex, kg) tables become the
    model's 0-based PitchOffset (rad) and PointMass; their keys are required and checked."""
    from jaxrotor.control import PitchOffset
    from jaxrotor.structure import PointMass
    from jaxrotor.system import model_faults

    path = tmp_path / "case.toml"
    path.write_text('[[faults]]\nkind = "pitch_offset"\nblade = 2\noffset = 1.5\n'
                    '[[faults]]\nkind = "point_mass"\nblade = 1\nradius = 30.0\nmass = 20.0\n')
    po, pm = model_faults(read_case(path), windpact)
    assert isinstance(po, PitchOffset) and po.blade == 1 and float(po.offset) == pytest.approx(math.radians(1.5))
    assert isinstance(pm, PointMass) and pm.blade == 0 and float(pm.radius) == 30.0 and float(pm.mass) == 20.0
    for text, match in [('[[faults]]\nkind = "point_mass"\nblade = 1\nmass = 20.0\n', r"missing key 'radius'"),
                        ('[[faults]]\nkind = "pitch_offset"\nblade = 1\noffset = -45.0\n',
                         r"case.toml:1: \[\[faults\]\] number 1: offset: must be in \[-30, 30\] deg, got -45 deg"),
                        ('[[faults]]\nkind = "pitch_offset"\nblade = 1\noffset = 1\nelement = 2\n',
                         r"unknown key 'element' for kind = 'pitch_offset'")]:
        path.write_text(text)
        with pytest.raises(jr.InputError, match=match):
            read_case(path)


def test_every_flag_comes_from_a_declaration():
    """The parser's options are exactly the declared flags (and their aliases, and the
    --no- forms of switches), plus -h and the fault flags."""
    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    for name, module in COMMANDS.items():
        declared = {"-h", "--help"}
        for s in module.SETTINGS:
            declared |= {s.cli_flag, *s.flag_aliases}
            if s.type is bool:
                declared.add("--no-" + s.cli_flag[2:])
        if name == "simulate":
            declared |= {"--ice", "--stiffness-loss", "--pitch-offset", "--point-mass", "--break"}
        options = {o for a in sub.choices[name]._actions for o in a.option_strings}
        assert options == declared, name


def test_readme_settings_tables_are_the_generated_ones():
    text = README.read_text()
    start, end = "<!-- settings:start -->", "<!-- settings:end -->"
    assert start in text and end in text
    assert text.split(start)[1].split(end)[0].strip() == settings_markdown().strip()


BAD = [
    ("simulate", ["--controller", "rosco"], "--controller: must be one of 'none', 'baseline', got the string 'rosco'"),
    ("simulate", ["--controller", "baseline", "--pitch-step", "5:10:12"],
     "--pitch-step: a prescribed pitch step is not used with --controller = 'baseline'"),
    ("bem", ["--pitch", "200"], "--pitch: must be in [-90, 90] deg, got 200 deg"),
    ("bem", ["--rpm", "fast"], "--rpm: must be a number, got 'fast'"),
    ("bem", ["--wind", "-1"], "--wind: must be in [0, 100] m/s, got -1 m/s"),
    ("bem", ["--wind", "nan"], "--wind: must be finite, got nan"),
    ("bem", ["--end-nodes", "both"], "--end-nodes: must be one of 'ccblade', 'aerodyn', got the string 'both'"),
    ("bem", ["--solver", "newton"], "--solver: must be one of 'bracket', 'fixed-point'"),
    ("bem", ["--fst", "/missing/deck.fst"], "--fst: file not found: /missing/deck.fst"),
    ("bem", ["--no-such-flag"], "unrecognized arguments: --no-such-flag"),
    ("modes", ["--rpm", "-5"], "--rpm: must be in [0, 1000] rpm, got -5 rpm"),
    ("modes", ["--modes", "0"], "--modes: must be in [1, 20], got 0"),
    ("modes", ["--elements", "1"], "--elements: must be in [2, 200], got 1"),
    ("modes", ["--elements", "2.5"], "--elements: must be an integer, got '2.5'"),
    ("cp-surface", ["--tsr", "14:2:0"], "--tsr: the count of start:stop:count must be >= 1, got '14:2:0'"),
    ("cp-surface", ["--tsr", "a:b:c"], "--tsr: must be start:stop:count or a comma list of numbers"),
    ("cp-surface", ["--pitch", "0,10,200"], "--pitch: each value must be in [-90, 90] deg, got 200 deg"),
    ("cp-surface", ["--wind", "0"], "--wind: must be in (0, 100] m/s, got 0 m/s"),
    ("cp-surface", ["--format", "xls"], "--format: must be one of 'csv', 'netcdf'"),
    ("simulate", ["--pitch", "200"], "--pitch: must be in [-90, 90] deg, got 200 deg"),
    ("simulate", ["--gdw-swirl", "momentum"], "--gdw-swirl applies to --inflow-model gdw only (got 'bemt')"),
    ("sweep", ["--inflow", "dbemt"], "--inflow: must be one of 'bemt', 'gdw', got the string 'dbemt'"),
    ("simulate", ["--gdw-min-wind", "11"], "--gdw-min-wind applies to --inflow-model gdw only (got 'bemt')"),
    ("sweep", ["--gdw-min-wind", "11"], "--gdw-min-wind applies to sweep.inflow_model gdw only (got 'bemt')"),
    ("sweep", ["--inflow", "gdw", "--gdw-min-wind", "-1"], "--gdw-min-wind: must be >= 0 m/s, got -1 m/s"),
    ("simulate", ["--bts", "/missing.bts"], "--bts: file not found: /missing.bts"),
    ("simulate", ["--ice", "9:99:2"], "--ice 9:99:2: blade 9 does not exist (blades 1..3)"),
    ("simulate", ["--ice", "1:99:2"], "--ice 1:99:2: element 99 does not exist (elements 1..15 from the root"),
    ("simulate", ["--ice", "1:2"], "--ice 1:2: must be BLADE:ELEMENT:FACTOR"),
    ("simulate", ["--ice", "1:2:-1"], "--ice 1:2:-1: factor: must be in [0, 100], got -1"),
    ("simulate", ["--stiffness-loss", "0:2:0.5"], "--stiffness-loss 0:2:0.5: blade: must be >= 1, got 0"),
    ("simulate", ["--pitch-offset", "1:90"], "--pitch-offset 1:90: offset: must be in [-30, 30] deg, got 90 deg"),
    ("simulate", ["--pitch-offset", "4:2"], "--pitch-offset 4:2: blade 4 does not exist (blades 1..3)"),
    ("simulate", ["--pitch-offset", "1:2:3"], "--pitch-offset 1:2:3: must be BLADE:DEG (an integer and a number"),
    ("simulate", ["--point-mass", "1:20:-5"], "--point-mass 1:20:-5: mass: must be >= 0 kg, got -5 kg"),
    ("simulate", ["--point-mass", "1:40:5"],
     "--point-mass 1:40:5: radius 40 m is not on the blade (1.75..35 m from the rotor apex)"),
    ("simulate", ["--point-mass", "4:20:5"], "--point-mass 4:20:5: blade 4 does not exist (blades 1..3)"),
    ("simulate", ["--point-mass", "1:20"], "--point-mass 1:20: must be BLADE:RADIUS_M:KG (an integer and two numbers"),
    ("simulate", ["--break", "3:15:5"], "--break 3:15:5: node 15 is not inside the blade (break nodes 1..14"),
    ("simulate", ["--break", "3:3:500"], "--break 3:3:500: the break time 500 s is not before the end of the run"),
    ("simulate", ["--break", "3:3"], "--break 3:3: must be BLADE:NODE:TIME (two integers and a number"),
    ("simulate", ["--noise", "RotSpeed=-1"], "--noise: RotSpeed: the standard deviation must be finite and >= 0"),
    ("simulate", ["--noise", "RotSped=0.1"], "--noise: no channel 'RotSped' in the output (channels: Azimuth, "),
    ("simulate", ["--tmax", "0"], "--tmax: must be in (0, 1e+06] s, got 0 s"),
    ("simulate", ["--t-final", "-3"], "--t-final: must be in (0, 1e+06] s, got -3 s"),
    ("simulate", ["--dt-save", "0"], "--dt-save: must be > 0 s, got 0 s"),
    ("simulate", ["--dt-save", "10", "--tmax", "5"], "--dt-save: must be <= t_final = 5 s, got 10 s"),
    ("simulate", ["--model", "beam"], "--model: must be one of 'reduced', 'fem', 'elastodyn'"),
    ("simulate", ["--rpm", "inf"], "--rpm: must be finite, got inf"),
    ("simulate", ["--n-flap", "3", "--model", "fem"], "--n-flap applies to the reduced model only"),
    ("simulate", ["--n-flap", "0", "--n-edge", "0"], "keep at least one mode"),
    ("simulate", ["--ti", "0.1"], "--ti applies to --turbulence-seed only"),
    ("simulate", ["--wind", "12", "--wind-step", "1:10:12"], "--wind is not used with --wind-step"),
    ("simulate", ["--wind-step", "1:10"], "--wind-step: must be 3 numbers separated by ':' (T:BEFORE:AFTER)"),
    ("simulate", ["--wind-step", "1:10:12", "--turbulence-seed", "3"], "give at most one wind input"),
    ("simulate", ["--pitch", "10", "--pitch-step", "5:10:12"], "--pitch is not used with --pitch-step"),
    ("simulate", ["--turbulence-seed", "-1"], "--turbulence-seed: must be in [0, 2147483647], got -1"),
    ("simulate", ["--inflow", "gdw", "--end-nodes", "aerodyn"], "the GDW inflow supports 'ccblade' only"),
    ("simulate", ["--case", "/missing/case.toml"], "/missing/case.toml: file not found"),
]


@pytest.mark.parametrize("command,argv,message", BAD, ids=[f"{c} {' '.join(a)}" for c, a, _ in BAD])
def test_bad_input_gives_one_line_and_status_2(capsys, command, argv, message):
    try:
        rc = main([command, *argv])
    except SystemExit as err:
        rc = err.code
    err = capsys.readouterr().err
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"jaxrotor {command}: error: ")
    assert message in lines[0], lines[0]
    assert "Traceback" not in err


def test_a_toml_error_through_the_cli_names_file_and_line(tmp_path, capsys):
    path = tmp_path / "case.toml"
    path.write_text('pitch = 10\n[switches]\ngravity = "false"\n')
    assert main(["simulate", "--case", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"jaxrotor simulate: error: {path}:3: [switches] gravity: must be true or false, got the "
                   "string 'false'")


def test_flags_override_the_file_and_are_named_in_messages(tmp_path):
    from jaxrotor.cli.simulate import case_from_args

    path = tmp_path / "case.toml"
    path.write_text("tmax = 30\npitch = 10\n")
    args = build_parser().parse_args(["simulate", "--case", str(path), "--pitch", "12"])
    case = case_from_args(args)
    assert case.t_final == 30.0 and case.pitch == 12.0
    assert case.source("pitch") == "--pitch" and case.source("t_final") == f"{path}:1: tmax"
    assert case == Case(t_final=30.0, pitch=12.0)
