#!/usr/bin/env python3
"""A fixed-step co-simulation master on fmpy's FMU2Slave / FMU3Slave that reads the experiment files
of `experiments/*.json` and follows exactly the semantics of the Rust master (`src/master/sim/`,
`Prepared::run`), so that both give the same traces for the same file:

- FMI version per instance: an entry of "fmus" is a model identifier / .fmu path (the default
  version: FMI 2.0, or --fmi / HILL_FMI_VERSION) or {"fmu": ..., "fmi_version": "2.0" | "3.0"};
  a model identifier of an FMI 3.0 instance is looked up in <fmu dir>/fmi3/. FMI 3.0 calls the
  same functions in the same order (fmi3EnterInitializationMode with start and stop time instead
  of fmi2SetupExperiment + fmi2EnterInitializationMode; Float64 / Int32 / Boolean);

- instances: the explicit "order" (then the remaining keys sorted), or the keys of "fmus" sorted;
  stepping order by Kahn's algorithm on the connection graph, the earliest-declared remaining
  instance when a cycle blocks it;
- every run: fresh instances, fmi2SetupExperiment(start, stop), init mode, the file's start values,
  then the case / sweep values (each set one by one in sorted order of "instance.variable");
- init propagation: get all connected outputs; then in stepping order set inputs + get outputs;
  then set all inputs; exit init; get all outputs;
- per instance and type one batched get / set call (Real, Integer, Boolean, in connection order);
- record at the start and after every step; events are applied before the step that starts at or
  after their time (within 1e-9 step);
- Gauss-Seidel (set the inputs of instance k from the buffer, step it, get its outputs) or Jacobi
  (all inputs, all steps, all outputs); ceil((stop - start)/step - 1e-9) steps, the last one
  shortened to end at stop;
- fmi2Discard from a step: with fmi2Terminated the run stops after recording the row the step
  reached and is marked ended early at its end; otherwise it is marked ended early at the step's
  start (no row). FMI 3.0: terminateSimulation after an fmi3OK step is the first case, fmi3Discard
  the second.

Use:  .venv/bin/python scripts/cosim.py run experiments/ce_clamp_release.json --out results/fmpy
(one CSV per run, named and formatted like `hill run`).
"""
from __future__ import annotations

import argparse
import ctypes
import json
import math
import os
import pathlib
import shutil
import sys
from dataclasses import dataclass, field

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2StepFinishedTYPE,
                       fmi2Boolean, fmi2Integer, fmi2Real, fmi2Terminated, fmi2ValueReference,
                       calloc, free)
from fmpy.fmi3 import FMU3Slave, fmi3Boolean, fmi3Float64, fmi3Int32, fmi3ValueReference

ROOT = pathlib.Path(__file__).resolve().parents[1]
DEFAULT_FMU_DIR = ROOT / "target" / "fmu"
DISCARD = 2

KNOWN_KEYS = {"name", "description", "fmus", "order", "start_values", "connections", "algorithm", "start",
              "stop", "step", "record", "events", "cases", "sweep", "evaluate_at"}


class CosimError(Exception):
    """A run or an experiment file failed (the message says where and why)."""


FMI_VERSIONS = {"2.0": "2.0", "2": "2.0", "3.0": "3.0", "3": "3.0"}


def parse_fmi_version(v, what: str) -> str:
    """"2.0" or "3.0" (also "2", "3"), else a CosimError naming `what` and the value."""
    if isinstance(v, str) and v.strip() in FMI_VERSIONS:
        return FMI_VERSIONS[v.strip()]
    raise CosimError(f"{what}: fmi_version {json.dumps(v)} is not an FMI version this master imports; "
                     "give \"2.0\" or \"3.0\"")


def default_fmi_version() -> str:
    """The version of the instances whose entry names none: HILL_FMI_VERSION, else 2.0."""
    v = os.environ.get("HILL_FMI_VERSION", "")
    return parse_fmi_version(v, "HILL_FMI_VERSION") if v else "2.0"


def fmu_entry(spec, inst: str, path) -> tuple[str, str | None]:
    """An entry of "fmus": (model identifier or .fmu path, fmi_version or None)."""
    if isinstance(spec, str):
        return spec, None
    if isinstance(spec, dict) and isinstance(spec.get("fmu"), str) and set(spec) <= {"fmu", "fmi_version"}:
        v = spec.get("fmi_version")
        if v is None:
            return spec["fmu"], None
        return spec["fmu"], parse_fmi_version(v, f"{path}: instance \"{inst}\" (FMU {spec['fmu']})")
    raise CosimError(f"{path}: instance \"{inst}\": an FMU entry is a model identifier or .fmu path, "
                     "or {\"fmu\": ..., \"fmi_version\": \"2.0\" or \"3.0\"}")


def fmt(x: float) -> str:
    """Shortest round-trip text of a float, as Rust's `{}` prints an f64 (no exponent)."""
    if math.isnan(x):
        return "NaN"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if x == int(x) and abs(x) < 1e16:
        return str(int(x)) if not (x == 0 and math.copysign(1, x) < 0) else "-0"
    r = repr(x)
    if "e" not in r:
        return r
    from decimal import Decimal
    return format(Decimal(r), "f")


def load_experiment(path) -> dict:
    """Read an experiment file with the defaults of `src/master/experiment.rs`."""
    path = pathlib.Path(path)
    try:
        exp = json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise CosimError(f"{path}:{e.lineno}:{e.colno}: {e.msg}") from None
    return normalize(exp, path)


def normalize(exp: dict, path=pathlib.Path("<experiment>")) -> dict:
    if exp.get("variable_step") is not None:
        raise CosimError(f"{path}: \"variable_step\" is not supported by the fmpy master (fixed steps only; "
                         "the Rust master's variable-step mode has no counterpart here)")
    exp = {k: v for k, v in exp.items() if k != "variable_step"}
    unknown = set(exp) - KNOWN_KEYS
    if unknown:
        raise CosimError(f"{path}: unknown field(s) {sorted(unknown)}")
    e = {
        "name": exp["name"], "description": exp.get("description", ""), "fmus": dict(exp["fmus"]),
        "order": list(exp.get("order", [])), "start_values": dict(exp.get("start_values", {})),
        "connections": list(exp.get("connections", [])), "algorithm": exp.get("algorithm", "gauss-seidel"),
        "start": float(exp.get("start", 0.0)), "stop": float(exp["stop"]), "step": float(exp["step"]),
        "record": list(exp.get("record", [])), "events": list(exp.get("events", [])),
        "cases": list(exp.get("cases", [])), "sweep": dict(exp.get("sweep", {})),
        "evaluate_at": exp.get("evaluate_at"), "_path": str(path),
    }
    if e["algorithm"] not in ("jacobi", "gauss-seidel"):
        raise CosimError(f"{path}: unknown algorithm {e['algorithm']!r}")
    if not (math.isfinite(e["step"]) and e["step"] > 0):
        raise CosimError(f"{path}: step = {e['step']} must be finite and > 0")
    if not (math.isfinite(e["stop"]) and e["stop"] > e["start"]):
        raise CosimError(f"{path}: stop = {e['stop']} must be finite and > start = {e['start']}")
    if not e["fmus"]:
        raise CosimError(f"{path}: no FMUs")
    e["_fmi_versions"] = {}
    for inst, spec in e["fmus"].items():
        e["fmus"][inst], v = fmu_entry(spec, inst, path)
        if v is not None:
            e["_fmi_versions"][inst] = v
    return e


def points(exp: dict) -> list[tuple[str, dict]]:
    """Every run: cases (or one unnamed case) times the cartesian product of the sweep, in the order
    of `Prepared::points` (sweep variables sorted by name, the last one varying fastest)."""
    pts = [(c["name"], dict(c.get("set", {}))) for c in exp["cases"]] or [("", {})]
    for var in sorted(exp["sweep"]):
        nxt = []
        for name, s in pts:
            for v in exp["sweep"][var]:
                d = dict(s)
                d[var] = v
                nxt.append((name, d))
        pts = nxt
    return pts


def split(ref: str) -> tuple[str, str]:
    if "." not in ref:
        raise CosimError(f"\"{ref}\" is not of the form instance.variable")
    i, v = ref.split(".", 1)
    return i, v


@dataclass
class RunResult:
    names: list
    times: list = field(default_factory=list)
    rows: list = field(default_factory=list)
    ended_early: tuple | None = None  # (time, reason)

    def column(self, name):
        j = self.names.index(name)
        return [r[j] for r in self.rows]

    def to_csv(self) -> str:
        lines = [",".join(["time"] + self.names)]
        for t, r in zip(self.times, self.rows):
            lines.append(",".join([fmt(t)] + [fmt(v) for v in r]))
        return "\n".join(lines) + "\n"


class _Typed:
    """Value references and buffer slots of one type, with preallocated ctypes arrays."""

    def __init__(self, ctype, vr_type):
        self.ctype, self.vr_type, self.vrs, self.slots = ctype, vr_type, [], []
        self.vr_arr = self.val_arr = None

    def finish(self):
        n = len(self.vrs)
        self.vr_arr = (self.vr_type * n)(*self.vrs)
        self.val_arr = (self.ctype * n)()


class _Api3:
    """The FMI 3.0 calls under the FMI 2.0 names `_Batch` uses (the same argument lists but for
    the count of values FMI 3.0 adds)."""

    def __init__(self, s: FMU3Slave):
        self.component = s.component
        self.fmi2GetReal = lambda c, vr, n, v: s.fmi3GetFloat64(c, vr, n, v, n)
        self.fmi2GetInteger = lambda c, vr, n, v: s.fmi3GetInt32(c, vr, n, v, n)
        self.fmi2GetBoolean = lambda c, vr, n, v: s.fmi3GetBoolean(c, vr, n, v, n)
        self.fmi2SetReal = lambda c, vr, n, v: s.fmi3SetFloat64(c, vr, n, v, n)
        self.fmi2SetInteger = lambda c, vr, n, v: s.fmi3SetInt32(c, vr, n, v, n)
        self.fmi2SetBoolean = lambda c, vr, n, v: s.fmi3SetBoolean(c, vr, n, v, n)


class _Batch:
    """The values one instance moves to or from a buffer: one call per type (Real, Integer,
    Boolean; FMI 3.0: Float64, Int32, Boolean), like `Batch` in src/master/sim/batch.rs."""

    def __init__(self, version="2.0"):
        if version == "3.0":
            vt = fmi3ValueReference
            self.real, self.int, self.bool = _Typed(fmi3Float64, vt), _Typed(fmi3Int32, vt), _Typed(fmi3Boolean, vt)
        else:
            vt = fmi2ValueReference
            self.real, self.int, self.bool = _Typed(fmi2Real, vt), _Typed(fmi2Integer, vt), _Typed(fmi2Boolean, vt)

    def push(self, ty, vr, slot):
        b = {"Real": self.real, "Integer": self.int, "Boolean": self.bool}.get(ty, self.bool)
        b.vrs.append(vr)
        b.slots.append(slot)

    def finish(self):
        for b in (self.real, self.int, self.bool):
            b.finish()

    def get(self, s, buf):
        for b, fn in ((self.real, s.fmi2GetReal), (self.int, s.fmi2GetInteger), (self.bool, s.fmi2GetBoolean)):
            if b.vrs:
                fn(s.component, b.vr_arr, len(b.vrs), b.val_arr)
                vals = b.val_arr
                for k, slot in enumerate(b.slots):
                    buf[slot] = float(vals[k])

    def set(self, s, buf):
        if self.real.vrs:
            b = self.real
            for k, slot in enumerate(b.slots):
                b.val_arr[k] = buf[slot]
            s.fmi2SetReal(s.component, b.vr_arr, len(b.vrs), b.val_arr)
        if self.int.vrs:
            b = self.int
            for k, slot in enumerate(b.slots):
                b.val_arr[k] = _as_i32(buf[slot])
            s.fmi2SetInteger(s.component, b.vr_arr, len(b.vrs), b.val_arr)
        if self.bool.vrs:
            b = self.bool
            for k, slot in enumerate(b.slots):
                b.val_arr[k] = 1 if buf[slot] != 0.0 else 0
            s.fmi2SetBoolean(s.component, b.vr_arr, len(b.vrs), b.val_arr)


def _as_i32(x: float) -> int:
    """Rust's `x as i32`: truncation toward zero, saturating, NaN -> 0."""
    if math.isnan(x):
        return 0
    return int(max(-2**31, min(2**31 - 1, math.trunc(x)))) if math.isfinite(x) else (2**31 - 1 if x > 0 else -2**31)


@dataclass
class _Var:
    """A variable as the master sees it: FMI 3.0 Float64 / Int32 / Boolean under the FMI 2.0 type
    names Real / Integer / Boolean (like `VarType` of src/master/fmu.rs); other types are String
    (refused by name)."""
    name: str
    valueReference: int
    type: str
    causality: str
    unit: str | None


TYPES3 = {"Float64": "Real", "Int32": "Integer", "Boolean": "Boolean"}


class _Unit:
    """One instance: its FMU (library loaded once), variables, and an fmpy slave."""

    def __init__(self, name, path, messages, version="2.0"):
        self.name, self.path, self.version = name, pathlib.Path(path), version
        if not self.path.exists():
            raise CosimError(f"instance \"{name}\": FMU {self.path} does not exist")
        self.md = read_model_description(str(self.path))
        if self.md.fmiVersion != version:
            raise CosimError(f"instance \"{name}\": FMU {self.path} is an FMI {self.md.fmiVersion} FMU, but the "
                             f"instance is run with FMI {version}: give its entry \"fmi_version\": "
                             f"\"{self.md.fmiVersion}\" (or another file)")
        if version == "3.0":
            # A Float64's unit is on the variable or on its declaredType (where the FMUs put it).
            self.vars = {v.name: _Var(v.name, v.valueReference, TYPES3.get(v.type, "String"), v.causality,
                                      v.unit or (v.declaredType.unit if v.declaredType else None))
                         for v in self.md.modelVariables}
        else:
            self.vars = {v.name: v for v in self.md.modelVariables}
        self.unzipdir = extract(str(self.path))
        slave_type = FMU3Slave if version == "3.0" else FMU2Slave
        self.slave = slave_type(guid=self.md.guid, unzipDirectory=self.unzipdir,
                                modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.api = self.slave
        self.messages = messages

        def log(env, instance_name, status, category, message):
            self.messages.append(f"[{instance_name.decode(errors='replace')}] {message.decode(errors='replace')}")

        def log3(env, status, category, message):
            self.messages.append(f"[{name}] {message.decode(errors='replace')}")

        self._log3 = log3

        self._cb = fmi2CallbackFunctions()
        self._cb.logger = fmi2CallbackLoggerTYPE(log)
        self._cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self._cb.stepFinished = fmi2StepFinishedTYPE()
        self._cb.componentEnvironment = None
        self.live = False

    def instantiate(self):
        try:
            if self.version == "3.0":
                self.slave.instantiate(visible=False, loggingOn=False, logMessage=self._log3)
                self.api = _Api3(self.slave)
            else:
                self.slave.instantiate(visible=False, callbacks=self._cb, loggingOn=False)
        except Exception:
            self.slave.component = None
        if not self.slave.component:
            raise CosimError(f"instantiating {self.name} ({self.path}) failed")
        self.live = True

    def free(self):
        if self.live:
            if self.version == "3.0":
                self.slave.fmi3FreeInstance(self.slave.component)
            else:
                self.slave.fmi2FreeInstance(self.slave.component)
            self.live = False

    def set_values(self, ty, vr, v):
        """One value set by the FMU's setter of `ty` (Real / Integer / Boolean)."""
        s = self.slave
        if self.version == "3.0":
            {"Real": s.setFloat64, "Integer": s.setInt32}.get(ty, s.setBoolean)(vr, [v])
        else:
            {"Real": s.setReal, "Integer": s.setInteger}.get(ty, s.setBoolean)(vr, [v])

    def close(self):
        self.free()
        try:
            self.slave.freeLibrary()
        except Exception:
            pass
        shutil.rmtree(self.unzipdir, ignore_errors=True)


class Prepared:
    """An experiment resolved against its FMUs, ready to run any number of times (the Python
    counterpart of `hill_cosim::master::Prepared`)."""

    def __init__(self, experiment, fmu_dir=None, fmi_version=None):
        exp = load_experiment(experiment) if not isinstance(experiment, dict) else (
            experiment if "_path" in experiment else normalize(experiment))
        self.exp = exp
        self.fmi_default = (parse_fmi_version(fmi_version, "fmi_version argument") if fmi_version is not None
                            else default_fmi_version())
        fmu_dir = pathlib.Path(fmu_dir) if fmu_dir else DEFAULT_FMU_DIR
        base = pathlib.Path(exp["_path"]).parent
        names = list(exp["order"]) if exp["order"] else sorted(exp["fmus"])
        for n in names:
            if n not in exp["fmus"]:
                raise CosimError(f"order names an unknown instance \"{n}\"")
        for k in sorted(exp["fmus"]):
            if k not in names:
                names.append(k)
        self.messages = []
        units = []
        try:
            for n in names:
                spec = exp["fmus"][n]
                version = exp.get("_fmi_versions", {}).get(n, self.fmi_default)
                folder = fmu_dir / "fmi3" if version == "3.0" else fmu_dir
                p = pathlib.Path(spec) if spec.endswith(".fmu") else folder / f"{spec}.fmu"
                if spec.endswith(".fmu") and not p.is_absolute():
                    p = base / p
                units.append(_Unit(n, p, self.messages, version))
            self._resolve(names, units)
        except BaseException:
            for u in units:
                u.close()
            raise

    def _var(self, names, units, ref):
        i, v = split(ref)
        if i not in names:
            raise CosimError(f"unknown FMU instance \"{i}\" in \"{ref}\"")
        k = names.index(i)
        info = units[k].vars.get(v)
        if info is None:
            raise CosimError(f"FMU {units[k].md.coSimulation.modelIdentifier} (instance \"{i}\") has no variable \"{v}\"")
        if info.type == "String":
            raise CosimError(f"\"{ref}\" is a String variable; only Real, Integer and Boolean are supported")
        return k, info

    def _resolve(self, names, units):
        exp = self.exp
        n = len(names)
        graph = [[] for _ in range(n)]
        outs = [_Batch(u.version) for u in units]
        ins = [_Batch(u.version) for u in units]
        for slot, c in enumerate(exp["connections"]):
            si, sv = self._var(names, units, c["from"])
            di, dv = self._var(names, units, c["to"])
            if sv.causality != "output":
                raise CosimError(f"connection source \"{c['from']}\" has causality {sv.causality}, not output")
            if dv.causality != "input":
                raise CosimError(f"connection target \"{c['to']}\" has causality {dv.causality}, not input")
            if sv.type != dv.type:
                raise CosimError(f"type mismatch: \"{c['from']}\" is {sv.type} but \"{c['to']}\" is {dv.type}")
            if sv.unit and dv.unit and sv.unit != dv.unit:
                raise CosimError(f"unit mismatch: \"{c['from']}\" is in {sv.unit} but \"{c['to']}\" is in {dv.unit}")
            if any(p["to"] == c["to"] for p in exp["connections"][:slot]):
                raise CosimError(f"input \"{c['to']}\" is connected twice")
            outs[si].push(sv.type, sv.valueReference, slot)
            ins[di].push(dv.type, dv.valueReference, slot)
            if si != di and di not in graph[si]:
                graph[si].append(di)
        sets = list(exp["start_values"].items())
        for ev in exp["events"]:
            sets += list(ev["set"].items())
        for c in exp["cases"]:
            sets += list(c.get("set", {}).items())
        for r, vs in exp["sweep"].items():
            sets += [(r, v) for v in vs]
        for r, v in sets:
            _, info = self._var(names, units, r)
            if info.causality not in ("parameter", "input"):
                raise CosimError(f"\"{r}\" has causality {info.causality} and cannot be set")
            _check_type(r, info.type, v)
        recs = [_Batch(u.version) for u in units]
        for j, r in enumerate(exp["record"]):
            k, info = self._var(names, units, r)
            recs[k].push(info.type, info.valueReference, j)
        # Kahn's algorithm; on a cycle the earliest-declared remaining instance goes next.
        indeg = [0] * n
        for o in graph:
            for d in o:
                indeg[d] += 1
        done, order = [False] * n, []
        while len(order) < n:
            nxt = next((k for k in range(n) if not done[k] and indeg[k] == 0), None)
            if nxt is None:
                nxt = next((k for k in range(n) if not done[k]), None)
            if nxt is None:
                break
            done[nxt] = True
            order.append(nxt)
            for d in graph[nxt]:
                indeg[d] = max(0, indeg[d] - 1)
        self.order = [names[k] for k in order]
        self.units = [units[k] for k in order]
        self.outs = [outs[k] for k in order]
        self.ins = [ins[k] for k in order]
        self.recs = [recs[k] for k in order]
        for b in self.outs + self.ins + self.recs:
            b.finish()
        self.n_conn = len(exp["connections"])
        self.record_names = list(exp["record"])

    def points(self):
        return points(self.exp)

    def close(self):
        for u in self.units:
            u.close()
        self.units = []

    def __enter__(self):
        return self

    def __exit__(self, *a):
        self.close()

    # -- running -------------------------------------------------------------------------------

    def _fail(self, k, what, t, e):
        status = getattr(e, "status", None)
        label = {1: "Warning", 2: "Discard", 3: "Error", 4: "Fatal"}.get(status, str(e))
        log = f" [{self.messages[-1]}]" if self.messages else ""
        return CosimError(f"{self.order[k]}: {what} at t = {fmt(t)} returned {label}{log}")

    def _set_value(self, k, var, v):
        u = self.units[k]
        info = u.vars.get(var)
        if info is None:
            raise CosimError(f"no variable {var}")
        _check_type(f"{self.order[k]}.{var}", info.type, v)
        vr = [info.valueReference]
        try:
            if info.type == "Real":
                u.set_values("Real", vr, float(v))
            elif info.type == "Integer":
                u.set_values("Integer", vr, _as_i32(float(v)))
            else:
                u.set_values("Boolean", vr, bool(v))
        except FMICallException as e:
            log = f" [{self.messages[-1]}]" if self.messages else ""
            raise CosimError(f"{self.order[k]}.{var} = {v!r} was refused by the FMU (status {e.status}){log}") from None

    def _apply(self, sets: dict, what: str):
        for r in sorted(sets):
            i, var = split(r)
            if i not in self.order:
                raise CosimError(f"{what}: unknown instance {i}")
            try:
                self._set_value(self.order.index(i), var, sets[r])
            except CosimError as e:
                raise CosimError(f"{what}: {e}") from None

    def run(self, point: dict | None = None) -> RunResult:
        """Run once with extra start values `point` (applied after the file's start values)."""
        exp = self.exp
        point = point or {}
        t0, h, stop = exp["start"], exp["step"], exp["stop"]
        n_steps = max(0, math.ceil((stop - t0) / h - 1e-9))
        del self.messages[:]
        units, outs, ins, recs = self.units, self.outs, self.ins, self.recs
        K = len(units)
        try:
            for u in units:
                u.instantiate()
            for k, u in enumerate(units):
                if u.version == "3.0":
                    try:
                        u.slave.enterInitializationMode(startTime=t0, stopTime=stop)
                    except FMICallException as e:
                        raise self._fail(k, "fmi3EnterInitializationMode", t0, e) from None
                    continue
                try:
                    u.slave.setupExperiment(startTime=t0, stopTime=stop)
                except FMICallException as e:
                    raise self._fail(k, "fmi2SetupExperiment", t0, e) from None
                try:
                    u.slave.enterInitializationMode()
                except FMICallException as e:
                    raise self._fail(k, "fmi2EnterInitializationMode", t0, e) from None
            self._apply(exp["start_values"], "start values")
            self._apply(point, "case / sweep values")
            conn = [0.0] * self.n_conn

            def io(k, op, what, t):
                try:
                    op(units[k].api, conn)
                except FMICallException as e:
                    raise self._fail(k, what, t, e) from None

            for k in range(K):
                io(k, outs[k].get, "getting outputs", t0)
            for k in range(K):
                io(k, ins[k].set, "setting inputs", t0)
                io(k, outs[k].get, "getting outputs", t0)
            for k in range(K):
                io(k, ins[k].set, "setting inputs", t0)
            for k, u in enumerate(units):
                try:
                    u.slave.exitInitializationMode()
                except FMICallException as e:
                    raise self._fail(k, f"fmi{u.version[0]}ExitInitializationMode", t0, e) from None
            for k in range(K):
                io(k, outs[k].get, "getting outputs", t0)
            rec = [0.0] * len(self.record_names)
            res = RunResult(names=list(self.record_names))

            def record(t):
                for k in range(K):
                    try:
                        recs[k].get(units[k].api, rec)
                    except FMICallException as e:
                        raise CosimError(f"recording at t = {fmt(t)}: {e}") from None
                res.times.append(t)
                res.rows.append(list(rec))

            record(t0)
            events = sorted(exp["events"], key=lambda ev: ev["time"])
            next_event = 0
            jacobi = exp["algorithm"] == "jacobi"
            stop_run = False
            for n in range(n_steps):
                t = t0 + n * h
                while next_event < len(events) and events[next_event]["time"] <= t + 1e-9 * h:
                    self._apply(events[next_event]["set"], f"event at t = {fmt(events[next_event]['time'])}")
                    next_event += 1
                h_n = stop - t if n + 1 == n_steps else h
                if jacobi:
                    for k in range(K):
                        io(k, ins[k].set, "setting inputs", t)
                for k in range(K):
                    if not jacobi:
                        io(k, ins[k].set, "setting inputs", t)
                    s = units[k].slave
                    if units[k].version == "3.0":
                        ended = self._step3(k, s, t, h_n)
                        if ended is not None:
                            kind, reason = ended
                            if kind == "terminated":
                                record(t + h_n)
                                res.ended_early = (t + h_n, reason)
                            else:
                                res.ended_early = (t, reason)
                            stop_run = True
                            break
                        if not jacobi:
                            io(k, outs[k].get, "getting outputs", t + h_n)
                        continue
                    try:
                        s.doStep(currentCommunicationPoint=t, communicationStepSize=h_n,
                                 noSetFMUStatePriorToCurrentPoint=True)
                    except FMICallException as e:
                        if e.status != DISCARD:
                            raise self._fail(k, "fmi2DoStep", t, e) from None
                        try:
                            terminated = s.getBooleanStatus(fmi2Terminated)
                        except Exception:
                            terminated = False
                        if terminated:
                            reason = f"{self.order[k]} terminated the simulation (fmi2Discard, fmi2Terminated = true)"
                            record(t + h_n)
                            res.ended_early = (t + h_n, reason)
                        else:
                            res.ended_early = (t, f"{self.order[k]} discarded the step from t = {fmt(t)} (fmi2Discard)")
                        stop_run = True
                        break
                    if not jacobi:
                        io(k, outs[k].get, "getting outputs", t + h_n)
                if stop_run:
                    break
                if jacobi:
                    for k in range(K):
                        io(k, outs[k].get, "getting outputs", t + h_n)
                record(t + h_n)
            for u in units:
                try:
                    u.slave.terminate()
                except Exception:
                    pass
            return res
        finally:
            for u in units:
                u.free()


    def _step3(self, k, s: FMU3Slave, t, h):
        """fmi3DoStep: None when the step is done, else ("terminated" | "discarded", reason)
        (terminateSimulation after fmi3OK: the step was taken; fmi3Discard: it was not)."""
        ehn, term, early = fmi3Boolean(False), fmi3Boolean(False), fmi3Boolean(False)
        last = fmi3Float64(t)
        try:
            s.fmi3DoStep(s.component, t, h, fmi3Boolean(True), ctypes.byref(ehn), ctypes.byref(term),
                         ctypes.byref(early), ctypes.byref(last))
        except FMICallException as e:
            if e.status != DISCARD:
                raise self._fail(k, "fmi3DoStep", t, e) from None
            return "discarded", f"{self.order[k]} discarded the step from t = {fmt(t)} (fmi3Discard)"
        if term.value:
            return "terminated", f"{self.order[k]} terminated the simulation (fmi3DoStep: terminateSimulation = true)"
        return None


def _check_type(ref, ty, v):
    ok = (ty == "Boolean" and isinstance(v, bool)) or (
        ty == "Real" and isinstance(v, (int, float)) and not isinstance(v, bool)) or (
        ty == "Integer" and isinstance(v, (int, float)) and not isinstance(v, bool) and float(v).is_integer())
    if not ok:
        raise CosimError(f"type mismatch: \"{ref}\" is {ty}, the file gives {v!r}")


def run_file(file, out, fmu_dir=None, fmi_version=None) -> list[pathlib.Path]:
    """Like `hill run`: one CSV per point, `<name>[_<k>][_ENDED_EARLY].csv`."""
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    with Prepared(file, fmu_dir, fmi_version) as prep:
        pts = prep.points()
        for k, (_case, s) in enumerate(pts):
            r = prep.run(s)
            stem = prep.exp["name"] if len(pts) == 1 else f"{prep.exp['name']}_{k}"
            text = r.to_csv()
            if r.ended_early:
                stem += "_ENDED_EARLY"
                text = f"# ended early at t = {fmt(r.ended_early[0])}: {r.ended_early[1]}\n" + text
            p = out / f"{stem}.csv"
            p.write_text(text)
            written.append(p)
    return written


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run every point of an experiment file, one CSV per run")
    r.add_argument("file")
    r.add_argument("--out", default=str(ROOT / "results" / "fmpy"))
    r.add_argument("--fmu-dir", default=None)
    r.add_argument("--fmi", default=None, metavar="VERSION",
                   help="FMI version (2 or 3) of the instances whose entry names none "
                        "(default: HILL_FMI_VERSION, else 2)")
    a = ap.parse_args(argv)
    try:
        for p in run_file(a.file, a.out, a.fmu_dir, a.fmi):
            print(p)
    except CosimError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
