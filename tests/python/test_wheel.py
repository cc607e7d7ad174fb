"""The wheel of `cargo xtask wheel` (xtask/src/wheel.rs), target/wheels/hill_fmus-<version>-py3-none-any.whl:
its metadata (name and version from Cargo.toml, license, classifiers, Requires-Python, the wheel
tag), its RECORD checked against the bytes of every entry (the wheel spec, PEP 427/376), the ten
FMUs byte-identical to target/fmu and target/fmu/fmi3, the experiment files identical to
experiments/; and the wheel installed with pip (offline, --no-index) into a fresh venv, whose
hill_fmus module gives the paths from which fmpy runs the README's example: the contractile
element clamped at full activation for 3 s, then released against 5 N, shortens at Hill's
hyperbola (A.5) with the rat gastrocnemius of Table 1 (A = 2.68 N, B = 0.042 m/s, F_max = 13.4 N)."""
import base64
import email.parser
import hashlib
import json
import pathlib
import re
import subprocess
import sys
import sysconfig
import zipfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU_DIR = ROOT / "target" / "fmu"


def cargo_version():
    text = (ROOT / "Cargo.toml").read_text()
    block = text.split("[workspace.package]", 1)[1]
    return re.search(r'^version\s*=\s*"([^"]+)"', block, re.M).group(1)


VERSION = cargo_version()
WHEEL = ROOT / "target" / "wheels" / f"hill_fmus-{VERSION}-py3-none-any.whl"
IDS = sorted(p.stem for p in FMU_DIR.glob("*.fmu"))


@pytest.fixture(scope="module")
def wheel():
    if not WHEEL.exists():
        pytest.fail(f"{WHEEL} is missing: run `cargo xtask package` and `cargo xtask wheel` first")
    with zipfile.ZipFile(WHEEL) as z:
        yield z


def dist_info(z, name):
    return z.read(f"hill_fmus-{VERSION}.dist-info/{name}").decode()


def test_wheel_metadata(wheel):
    meta = email.parser.Parser().parsestr(dist_info(wheel, "METADATA"))
    assert meta["Name"] == "hill_fmus"
    assert meta["Version"] == VERSION
    assert meta["License-Expression"] == "MIT OR Apache-2.0"
    assert sorted(meta.get_all("License-File")) == ["LICENSE-APACHE", "LICENSE-MIT"]
    assert meta["Requires-Python"] == ">=3.9"
    classifiers = meta.get_all("Classifier")
    for c in ["Programming Language :: Python :: 3", "Typing :: Typed",
              "Intended Audience :: Science/Research", "Topic :: Scientific/Engineering",
              "Operating System :: POSIX :: Linux", "Operating System :: Microsoft :: Windows",
              "Operating System :: MacOS"]:
        assert c in classifiers
    # No dependency is required: the package is files; fmpy is the optional extra.
    assert all("extra ==" in r for r in meta.get_all("Requires-Dist") or [])
    assert meta["Summary"] and "FMU" in meta["Summary"]
    whl = email.parser.Parser().parsestr(dist_info(wheel, "WHEEL"))
    assert whl["Wheel-Version"] == "1.0"
    assert whl["Root-Is-Purelib"] == "true"
    assert whl.get_all("Tag") == ["py3-none-any"]


def test_wheel_record_lists_every_entry_with_its_hash(wheel):
    record = dist_info(wheel, "RECORD").splitlines()
    rows = dict((line.split(",")[0], line.split(",")[1]) for line in record if line)
    names = set(wheel.namelist())
    assert set(rows) == names
    for name, digest in rows.items():
        if name.endswith("/RECORD"):
            assert digest == ""
            continue
        algo, value = digest.split("=", 1)
        assert algo == "sha256"
        want = base64.urlsafe_b64encode(hashlib.sha256(wheel.read(name)).digest()).rstrip(b"=")
        assert value == want.decode(), name


def test_wheel_fmus_and_experiments_are_the_packaged_files(wheel):
    assert len(IDS) == 5, IDS
    names = wheel.namelist()
    fmus = sorted(n for n in names if n.endswith(".fmu"))
    assert len(fmus) == 10, fmus
    for model in IDS:
        assert wheel.read(f"hill_fmus/fmus/fmi2/{model}.fmu") == (FMU_DIR / f"{model}.fmu").read_bytes()
        assert wheel.read(f"hill_fmus/fmus/fmi3/{model}.fmu") == (FMU_DIR / "fmi3" / f"{model}.fmu").read_bytes()
    experiments = sorted((ROOT / "experiments").glob("*.json"))
    assert sorted(n for n in names if n.startswith("hill_fmus/experiments/")) == \
        [f"hill_fmus/experiments/{p.name}" for p in experiments]
    for p in experiments:
        assert wheel.read(f"hill_fmus/experiments/{p.name}") == p.read_bytes()
    assert "hill_fmus/py.typed" in names and "hill_fmus/__init__.py" in names


EXAMPLE = r'''
import json, pathlib, sys
import numpy as np
import hill_fmus
from fmpy import simulate_fmu

inputs = np.array([(0.0, 1.0, True, 5.0), (3.0, 1.0, False, 5.0)],
                  dtype=[('time', float), ('activation', float), ('clamped', bool), ('F_ext', float)])
out = {"version": hill_fmus.__version__, "ids": list(hill_fmus.ids()), "module": hill_fmus.__file__,
       "experiments": list(hill_fmus.experiments()),
       "e5": str(hill_fmus.experiment("e5_muscles")), "typed": pathlib.Path(hill_fmus.__file__).with_name("py.typed").is_file()}
for fmi in (2, 3):
    path = hill_fmus.path('contractile_element', fmi=fmi)
    r = simulate_fmu(str(path), stop_time=3.5, output_interval=1e-3, input=inputs,
                     output=['F_CE', 'v_CE', 'l_CE'])
    out[f"fmi{fmi}"] = {"path": str(path), "F_CE": float(r['F_CE'][-1]), "v_CE": float(r['v_CE'][-1])}
for bad in [lambda: hill_fmus.path("muscle", fmi=1), lambda: hill_fmus.path("no_such_fmu")]:
    try:
        bad()
        out["refused"] = False
    except (ValueError, KeyError):
        out.setdefault("refused", True)
print(json.dumps(out))
'''


def test_wheel_installs_into_a_fresh_venv_and_runs_the_readme_example(wheel, tmp_path):
    env_dir = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(env_dir)], check=True)
    py = env_dir / "bin" / "python"
    subprocess.run([str(py), "-m", "pip", "install", "--no-index", "--disable-pip-version-check",
                    "-q", str(WHEEL)], check=True)
    # fmpy and numpy from the project's venv, after the fresh venv's own packages.
    purelib = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             capture_output=True, text=True, check=True).stdout.strip()
    pathlib.Path(purelib, "project_venv.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    r = subprocess.run([str(py), "-c", EXAMPLE], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["module"].startswith(str(env_dir)), out["module"]
    assert out["version"] == VERSION
    assert out["ids"] == IDS
    assert out["experiments"] == sorted(p.name for p in (ROOT / "experiments").glob("*.json"))
    assert out["e5"].startswith(str(env_dir)) and out["typed"] and out["refused"]
    # Hill's hyperbola (A.5) for the rat gastrocnemius at F = 5 N: v = -B (F_max - F) / (F + A).
    v_hyperbola = -0.042 * (13.4 - 5.0) / (5.0 + 2.68)
    for fmi in (2, 3):
        run = out[f"fmi{fmi}"]
        assert run["path"].startswith(str(env_dir)) and f"fmi{fmi}" in run["path"]
        assert abs(run["F_CE"] - 5.0) < 1e-6
        assert abs(run["v_CE"] - v_hyperbola) < 1e-6 * abs(v_hyperbola), run
