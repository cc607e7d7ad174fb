#!/usr/bin/env python3
"""Run the FMI conformance checkers on the built FMUs.

Usage:
    python3 scripts/check_fmus.py [--venv DIR] [--allow-warnings] [--no-extra] [FMU ...]

Without FMU arguments every target/fmu/*.fmu and target/fmu/fmi3/*.fmu (FMI 3.0) of
the repository is checked.
For each FMU it runs, as subprocesses from the virtualenv (default: <repo>/.venv,
or $FMU_CHECK_VENV; see requirements.txt):

  * ``fmpy validate X.fmu``          (FMPy 0.3.x)
    prints "No problems found." and exits 0, or prints "N problems were found:"
    followed by one blank-line-separated message per problem and exits with
    N (so the exit code is N mod 256; an unreadable zip gives a traceback and 1).
  * ``fmutool -input X.fmu -check``  (fmu-manipulation-toolbox 2.x)
    prints "LEVEL    | message" lines on stdout; problems are logged as ERROR
    (or CRITICAL for unreadable input) and the exit code is 7 (check failed),
    4 (invalid input: not a zip, no/ill-formed modelDescription.xml) or
    3 (input unreadable).  A clean FMU logs "This FMU seems to be compliant
    with FMI-2.0." and "No semantic error against the FMI-2 standard." (for an
    FMI 3.0 FMU: FMI-3.0 and FMI-3; fmutool 2.0 checks FMI 3.0 FMUs against the
    FMI 3.0 XSD and its semantic rules too).

plus a few structural checks of its own ("extra", disable with --no-extra): the
binary binaries/linux64/<modelIdentifier>.so exists, and modelDescription.xml
uses nothing that the Rust importer (fmi crate 0.8, strict parser) rejects.

Exit status: 0 if every FMU passed every check, 1 if any problem was found,
if there is no FMU to check, or if a checker could not be run.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
TIMEOUT_S = 300
ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")
FMUTOOL_LINE = re.compile(r"^(DEBUG|INFO|WARNING|ERROR|CRITICAL)\s*\|\s?(.*)$")
FMPY_HEADER = re.compile(r"^(\d+) problems? (?:were|was) found:?$")


@dataclass
class Result:
    checker: str
    problems: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    note: str = ""


def find_tool(name: str, venv: Path) -> str | None:
    candidate = venv / "bin" / name
    if candidate.is_file() and os.access(candidate, os.X_OK):
        return str(candidate)
    return shutil.which(name)


def run(cmd: list[str]) -> tuple[int, str]:
    """Run a checker; return (exit code, combined stdout+stderr without ANSI colours)."""
    env = dict(os.environ, NO_COLOR="1", PYTHONIOENCODING="utf-8")
    try:
        proc = subprocess.run(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, env=env, timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return -1, f"timed out after {TIMEOUT_S} s"
    except OSError as e:
        return -1, f"cannot run {cmd[0]}: {e}"
    return proc.returncode, ANSI.sub("", proc.stdout.decode("utf-8", errors="replace"))


def check_fmpy(tool: str | None, fmu: Path) -> Result:
    res = Result("fmpy validate")
    if tool is None:
        res.problems.append("fmpy not found (create the venv: python3 -m venv .venv && "
                            ".venv/bin/pip install -r requirements.txt)")
        return res
    rc, out = run([tool, "validate", str(fmu)])
    lines = [l.rstrip() for l in out.splitlines()]
    nonblank = [l for l in lines if l.strip()]
    if rc == 0 and nonblank == ["No problems found."]:
        res.note = "No problems found."
        return res
    header_idx = next((i for i, l in enumerate(lines) if FMPY_HEADER.match(l.strip())), None)
    if header_idx is not None:
        announced = int(FMPY_HEADER.match(lines[header_idx].strip()).group(1))
        # messages are separated by blank lines; a message may span several lines
        block: list[str] = []
        for l in lines[header_idx + 1:] + [""]:
            if l.strip():
                block.append(l.strip())
            elif block:
                res.problems.append(" ".join(block))
                block = []
        if len(res.problems) != announced:
            res.note = f"announced {announced} problem(s), parsed {len(res.problems)}"
        if not res.problems:
            res.problems.append(f"{announced} problem(s) announced (exit code {rc})")
    else:
        # traceback (e.g. not a zip file) or unknown output
        tail = nonblank[-1] if nonblank else "(no output)"
        res.problems.append(f"unexpected output (exit code {rc}): {tail}")
    return res


def check_fmutool(tool: str | None, fmu: Path) -> Result:
    res = Result("fmutool -check")
    if tool is None:
        res.problems.append("fmutool not found (create the venv: python3 -m venv .venv && "
                            ".venv/bin/pip install -r requirements.txt)")
        return res
    rc, out = run([tool, "-input", str(fmu), "-check"])
    compliant = semantic_ok = False
    version = "?"
    unparsed: list[str] = []
    for raw in out.splitlines():
        line = raw.strip()
        if not line:
            continue
        m = FMUTOOL_LINE.match(line)
        if not m:
            unparsed.append(line)
            continue
        level, msg = m.groups()
        if level in ("ERROR", "CRITICAL"):
            if not msg.startswith("-check:"):  # the closing "-check: N error(s) found." summary
                res.problems.append(f"{level}: {msg}")
        elif level == "WARNING":
            res.warnings.append(msg)
        elif "seems to be compliant with FMI" in msg:
            compliant = True
            version = msg.rsplit("FMI-", 1)[-1].rstrip(".")
        elif msg.startswith("No semantic error against"):
            semantic_ok = True
    if rc != 0 and not res.problems:
        tail = unparsed[-1] if unparsed else "(no error line)"
        res.problems.append(f"exit code {rc}: {tail}")
    elif rc == 0 and not res.problems and not (compliant and semantic_ok):
        res.problems.append("exit code 0 but the compliance lines were missing: "
                            + (" / ".join(unparsed[-3:]) or "(no output)"))
    if rc == 0 and unparsed and not res.problems:
        res.warnings.extend(f"unparsed output: {l}" for l in unparsed)
    if not res.problems:
        res.note = f"compliant with FMI-{version}, no semantic error"
    return res


# Attributes/elements legal in FMI 2.0 that fmi-schema 0.8 (strict parser of the
# Rust `fmi` crate) rejects with "unknown field ... in element ...".
RUST_FMI_REJECTS = {
    ("ScalarVariable", "attr"): {"canHandleMultipleSetPerTimeInstant"},
    ("ScalarVariable", "child"): {"Annotations"},
}


def check_extra(fmu: Path) -> Result:
    res = Result("structure")
    try:
        with zipfile.ZipFile(fmu) as zf:
            names = set(zf.namelist())
            bad = [n for n in names if "\\" in n]
            res.problems += [f'path "{n}" contains a backslash' for n in bad]
            if "modelDescription.xml" not in names:
                res.problems.append("no modelDescription.xml at the archive root")
                return res
            root = ET.fromstring(zf.read("modelDescription.xml"))
    except (zipfile.BadZipFile, OSError) as e:
        res.problems.append(f"cannot read archive: {e}")
        return res
    except ET.ParseError as e:
        res.problems.append(f"modelDescription.xml is not well-formed: {e}")
        return res
    # The FMI 3.0 FMUs are target/fmu/fmi3/<id>.fmu, with the FMI 3.0 platform tuples.
    v3 = fmu.parent.name == "fmi3"
    expected = "3.0" if v3 else "2.0"
    if root.get("fmiVersion") != expected:
        res.problems.append(f'fmiVersion="{root.get("fmiVersion")}", expected "{expected}"')
    cs = root.find("CoSimulation")
    if cs is None:
        res.problems.append("no <CoSimulation> element")
    else:
        mid = cs.get("modelIdentifier", "")
        folders = (["x86_64-linux", "aarch64-linux", "x86_64-windows", "x86_64-darwin",
                    "aarch64-darwin"]
                   if v3 else ["linux64"])
        for folder in folders:
            ext = {"x86_64-windows": "dll", "x86_64-darwin": "dylib",
                   "aarch64-darwin": "dylib"}.get(folder, "so")
            so = f"binaries/{folder}/{mid}.{ext}"
            if so not in names and (v3 or folder == "linux64"):
                res.problems.append(f"missing {so}")
    if v3:
        mv = root.find("ModelVariables")
        vrs = [v.get("valueReference") for v in (list(mv) if mv is not None else [])]
        if len(vrs) != len(set(vrs)):
            res.problems.append("value references are not unique (FMI 3.0 requires it)")
    for sv in root.iter("ScalarVariable"):
        for a in RUST_FMI_REJECTS[("ScalarVariable", "attr")] & set(sv.attrib):
            res.problems.append(f'variable "{sv.get("name")}": attribute {a} is rejected by the '
                                "Rust fmi 0.8 importer")
        for child in sv:
            if child.tag in RUST_FMI_REJECTS[("ScalarVariable", "child")]:
                res.problems.append(f'variable "{sv.get("name")}": <{child.tag}> is rejected by the '
                                    "Rust fmi 0.8 importer")
    if not res.problems:
        res.note = "zip layout and binary OK"
    return res


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("fmus", nargs="*", type=Path, help="FMU files (default: target/fmu/*.fmu)")
    ap.add_argument("--venv", type=Path,
                    default=Path(os.environ.get("FMU_CHECK_VENV", REPO / ".venv")))
    ap.add_argument("--allow-warnings", action="store_true",
                    help="do not fail on WARNING lines of fmutool")
    ap.add_argument("--no-extra", action="store_true", help="skip the structural checks")
    args = ap.parse_args(argv)

    fmus = args.fmus or (sorted((REPO / "target" / "fmu").glob("*.fmu"))
                         + sorted((REPO / "target" / "fmu" / "fmi3").glob("*.fmu")))
    if not fmus:
        print(f"check_fmus: no FMU found (looked in {REPO / 'target' / 'fmu'})", file=sys.stderr)
        return 1

    fmpy_tool = find_tool("fmpy", args.venv)
    fmutool_tool = find_tool("fmutool", args.venv)
    failed: list[str] = []
    for fmu in fmus:
        results = [check_fmpy(fmpy_tool, fmu), check_fmutool(fmutool_tool, fmu)]
        if not args.no_extra:
            results.append(check_extra(fmu))
        ok = True
        lines = []
        for r in results:
            bad = bool(r.problems) or (bool(r.warnings) and not args.allow_warnings)
            ok &= not bad
            status = "FAIL" if bad else "ok"
            lines.append(f"  {r.checker:<15} {status}" + (f"  ({r.note})" if r.note else ""))
            lines += [f"      problem: {p}" for p in r.problems]
            lines += [f"      warning: {w}" for w in r.warnings]
        print(f"{'PASS' if ok else 'FAIL'} {fmu}")
        print("\n".join(lines))
        if not ok:
            failed.append(str(fmu))

    if failed:
        print(f"\nfailed FMU(s): {', '.join(failed)}")
    print(f"\ncheck_fmus: {len(fmus) - len(failed)} passed, {len(failed)} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
