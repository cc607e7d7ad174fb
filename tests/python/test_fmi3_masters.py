"""The fmpy master of scripts/cosim.py with the FMI 3.0 FMUs (target/fmu/fmi3, fmpy's FMU3Slave):
the experiment files `hill reproduce` runs (E5 torque and muscles, E4, the CE and rig releases, one
E6 point) give traces bit-identical to those with the FMI 2.0 FMUs, also with the versions mixed
per instance; a bad version is refused naming the instance, the FMU and the value; and the FMI 3.0
runs of both masters write the same files byte for byte."""
import json
import os
import pathlib
import struct
import subprocess
import sys

import pytest
from fmpy import read_model_description

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import cosim  # noqa: E402

EXP = ROOT / "experiments"


@pytest.fixture(autouse=True)
def fmi3_fmus():
    if not (ROOT / "target" / "fmu" / "fmi3" / "pendulum.fmu").exists():
        pytest.fail("target/fmu/fmi3 is missing: run `cargo xtask package` first")


def bits(r):
    """Times, values and the end of a run as bit patterns (terminated or discarded, not the text)."""
    b = lambda x: struct.pack("<d", x)  # noqa: E731
    end = None
    if r.ended_early:
        end = (b(r.ended_early[0]), "terminat" in r.ended_early[1])
    return [b(t) for t in r.times], [[b(x) for x in row] for row in r.rows], end


def run_all(exp, fmi_version, pick=None):
    with cosim.Prepared(exp, fmi_version=fmi_version) as prep:
        pts = prep.points()
        idx = range(len(pts)) if pick is None else pick
        return [bits(prep.run(pts[k][1])) for k in idx]


def same(file, pick=None):
    two = run_all(EXP / file, "2.0", pick)
    three = run_all(EXP / file, "3.0", pick)
    assert len(two) == len(three) > 0
    for k, (a, b) in enumerate(zip(two, three)):
        assert a[0], f"{file}: point {k} has no rows"
        assert a == b, f"{file}: point {k} differs between FMI 2.0 and FMI 3.0"
    return len(two)


@pytest.mark.parametrize("file", ["ce_clamp_release.json", "ce_isotonic_load_mass.json",
                                  "rig_quick_release.json"])
def test_releases_are_bit_identical_with_fmi3(file):
    assert same(file) == 1


def test_e5_torque_is_bit_identical_with_fmi3():
    assert same("e5_torque.json") == 9


def test_e5_muscles_is_bit_identical_with_fmi3():
    assert same("e5_muscles.json") == 9


def test_e4_is_bit_identical_with_fmi3():
    assert same("e4_fv_six_muscles.json", pick=range(0, 60, 7)) == 9


def test_one_e6_point_is_bit_identical_with_fmi3():
    exp = cosim.load_experiment(EXP / "e6_gains_muscles.json")
    n = len(cosim.points(exp))
    assert same("e6_gains_muscles.json", pick=[0, n // 2]) == 2


def test_mixed_versions_are_bit_identical():
    exp = json.loads((EXP / "e5_muscles.json").read_text())
    exp["fmus"]["pendulum"] = {"fmu": "pendulum", "fmi_version": "3.0"}
    mixed = cosim.normalize(exp, EXP / "e5_muscles.json")
    assert mixed["_fmi_versions"] == {"pendulum": "3.0"}
    with cosim.Prepared(mixed, fmi_version="2.0") as prep:
        assert [u.version for u in prep.units if u.name == "pendulum"] == ["3.0"]
        assert {u.version for u in prep.units if u.name != "pendulum"} == {"2.0"}
    assert run_all(mixed, "2.0") == run_all(EXP / "e5_muscles.json", "2.0")


def test_a_bad_version_is_refused_by_name(tmp_path):
    exp = json.loads((EXP / "ce_clamp_release.json").read_text())
    exp["fmus"]["ce"] = {"fmu": "contractile_element", "fmi_version": "4.0"}
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(exp))
    with pytest.raises(cosim.CosimError) as e:
        cosim.load_experiment(p)
    for needle in ['"ce"', "contractile_element", '"4.0"', '"3.0"']:
        assert needle in str(e.value)
    with pytest.raises(cosim.CosimError, match='fmi_version "x"'):
        cosim.Prepared(EXP / "ce_clamp_release.json", fmi_version="x")


def test_a_file_of_the_other_version_is_refused(tmp_path):
    exp = json.loads((EXP / "ce_clamp_release.json").read_text())
    exp["fmus"]["ce"] = str(ROOT / "target" / "fmu" / "fmi3" / "contractile_element.fmu")
    p = tmp_path / "mismatch.json"
    p.write_text(json.dumps(exp))
    with pytest.raises(cosim.CosimError, match="is an FMI 3.0 FMU, but the instance is run with FMI 2.0"):
        cosim.Prepared(p, fmi_version="2.0")


def test_both_masters_write_the_same_fmi3_files(tmp_path):
    exe = os.environ.get("HILL_BIN")
    if exe:
        hill = pathlib.Path(exe)
    else:
        subprocess.run(["cargo", "build", "--release", "--quiet", "--bin", "hill"], cwd=ROOT, check=True)
        hill = ROOT / "target" / "release" / "hill"
    file = EXP / "e5_torque.json"
    rs, py = tmp_path / "rust", tmp_path / "fmpy"
    subprocess.run([str(hill), "--fmi", "3", "run", str(file), "--out", str(rs)], check=True,
                   capture_output=True)
    assert cosim.main(["run", str(file), "--out", str(py), "--fmi", "3"]) == 0
    names = sorted(p.name for p in rs.glob("*.csv"))
    assert names == sorted(p.name for p in py.glob("*.csv"))
    assert any("ENDED_EARLY" in n for n in names)
    for n in names:
        assert (rs / n).read_bytes() == (py / n).read_bytes(), n


def test_fmi3_units_come_from_the_declared_types_like_fmi2():
    """The FMI 3.0 XML gives a Float64's unit by its declaredType; the master's variables carry the
    same units as with the FMI 2.0 FMU (the connection unit check uses them)."""
    fmu = ROOT / "target" / "fmu"
    for path in sorted(fmu.glob("*.fmu")):
        two = cosim._Unit("a", path, [], "2.0")
        try:
            three = cosim._Unit("b", fmu / "fmi3" / path.name, [], "3.0")
        except Exception:
            two.close()
            raise
        # FMI 3.0 has `time` and, with Model Exchange, the event indicators as variables too.
        md = read_model_description(str(fmu / "fmi3" / path.name))
        only3 = {"time"} | {u.variable.name for u in md.eventIndicators}
        try:
            assert {n: v.unit for n, v in two.vars.items()} == \
                {n: v.unit for n, v in three.vars.items() if n not in only3}, path.name
            assert any(v.unit for v in three.vars.values()), path.name
        finally:
            two.close()
            three.close()
