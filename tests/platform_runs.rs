//! One driven run per FMU through the C API (tests/capi), compared between the platforms: built
//! for Linux this test runs the linux64 binaries and writes every Real output and local of every
//! step, as bit patterns, to `target/platform-runs/linux64/<run>.tsv`; built for Windows
//! (the `capi_tests` crate, run under Wine by scripts/test-win64.sh) it runs the win64 binaries,
//! writes `target/platform-runs/win64/` and compares each column with the linux64 file; built for
//! aarch64 Linux (the same crate under qemu-user, scripts/test-aarch64.sh) it does the same with
//! the aarch64-linux binaries of the FMI 3.0 FMUs (`target/platform-runs/aarch64-linux/`).
//!
//! The runs are three experiment files of `experiments/`, driven by the small fixed-step
//! Gauss-Seidel loop below (not the `hill` master): `e5_muscles.json` case "PID | ramp" (the
//! antagonistic muscle pair on the pendulum with the delayed PID: delay_pid, muscle twice,
//! pendulum), `ce_clamp_release.json` (the contractile element, released at 3 s) and
//! `rig_quick_release.json` (the motor_disc_rig).
//!
//! The two must be bit-identical: the code is plain IEEE arithmetic (+ - * / sqrt, the same
//! instructions on both targets), and the physics' elementary functions (exp, pow, ln, sin, cos,
//! tanh) come from the pure-Rust `libm` crate, the same code on every platform, not from the C
//! library (glibc on Linux, msvcrt.dll on Windows, Apple's libm on macOS). Before that change,
//! under Wine 8, e5_pid_ramp differed in 38 of 41 columns (at most 1.8e-12 relative) and
//! rig_quick_release in 8 of 14 (7.3e-13), because glibc and msvcrt differ in the last bits.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod capi;

use capi::*;
use fmi_export::ffi::*;
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

/// The runs: (name, experiment file, case of the file or "" for none).
const RUNS: [(&str, &str, &str); 3] = [
    ("e5_pid_ramp", "e5_muscles.json", "PID | ramp"),
    ("ce_clamp_release", "ce_clamp_release.json", ""),
    ("rig_quick_release", "rig_quick_release.json", ""),
];

/// The recorded columns ("instance.variable") and one row of bit patterns per step (the first row
/// after initialization).
struct Trace {
    names: Vec<String>,
    rows: Vec<Vec<u64>>,
}

fn experiment(file: &str) -> Value {
    let path = root().join("experiments").join(file);
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

fn as_f64(v: &Value) -> f64 {
    match v {
        Value::Bool(b) => f64::from(u8::from(*b)),
        v => v.as_f64().unwrap(),
    }
}

fn split(name: &str) -> (&str, &str) {
    name.split_once('.').unwrap()
}

/// Run one experiment (one case) with a fixed-step Gauss-Seidel loop: the FMUs in the file's
/// `order`, each getting its connected inputs from the latest outputs just before its step.
fn run(file: &str, case: &str) -> Trace {
    let e = experiment(file);
    let fmus = e["fmus"].as_object().unwrap();
    let order: Vec<String> = match e.get("order") {
        Some(o) => o
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap().to_string())
            .collect(),
        None => fmus.keys().cloned().collect(),
    };
    let insts: BTreeMap<String, Inst> = order
        .iter()
        .map(|n| {
            let id = fmus[n].as_str().unwrap();
            (n.clone(), Inst::new(load(id), n))
        })
        .collect();
    let set = |name: &str, x: f64| {
        let (i, v) = split(name);
        let inst = &insts[i];
        let s = inst.set(v, x);
        assert!(s <= fmi2Warning, "set {name}: {:?}", inst.sink.take());
    };
    let mut values: Vec<(String, f64)> = Vec::new();
    if let Some(sv) = e.get("start_values").and_then(Value::as_object) {
        values.extend(sv.iter().map(|(k, v)| (k.clone(), as_f64(v))));
    }
    if !case.is_empty() {
        let c = e["cases"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == case)
            .unwrap_or_else(|| panic!("{file}: no case {case}"));
        values.extend(
            c["set"]
                .as_object()
                .unwrap()
                .iter()
                .map(|(k, v)| (k.clone(), as_f64(v))),
        );
    }
    let connections: Vec<(String, String)> = e
        .get("connections")
        .and_then(Value::as_array)
        .map(|a| {
            a.iter()
                .map(|c| {
                    (
                        c["from"].as_str().unwrap().to_string(),
                        c["to"].as_str().unwrap().to_string(),
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    let mut events: Vec<(f64, Vec<(String, f64)>)> = e
        .get("events")
        .and_then(Value::as_array)
        .map(|a| {
            a.iter()
                .map(|ev| {
                    let set = ev["set"].as_object().unwrap();
                    let set = set.iter().map(|(k, v)| (k.clone(), as_f64(v))).collect();
                    (ev["time"].as_f64().unwrap(), set)
                })
                .collect()
        })
        .unwrap_or_default();
    let (t0, h) = (e["start"].as_f64().unwrap(), e["step"].as_f64().unwrap());
    let stop = e["stop"].as_f64().unwrap();
    // The inputs of `to`, set from the outputs they are connected to.
    let feed = |to: &str| {
        for (from, dst) in &connections {
            if split(dst).0 == to {
                let (i, v) = split(from);
                set(dst, insts[i].get(v));
            }
        }
    };
    for inst in insts.values() {
        assert_eq!(inst.setup(t0), fmi2OK);
    }
    for (k, x) in &values {
        set(k, *x);
    }
    for inst in insts.values() {
        assert_eq!(inst.enter_init(), fmi2OK, "{:?}", inst.sink.take());
    }
    for n in &order {
        feed(n);
    }
    for inst in insts.values() {
        let s = inst.exit_init();
        assert!(s <= fmi2Warning, "{}: {:?}", inst.fmu.id, inst.sink.take());
    }
    // The recorded columns: every Real output and local, in the order of the instances.
    let mut cols: Vec<(String, &Inst, u32)> = Vec::new();
    for n in &order {
        let inst = &insts[n];
        for v in &inst.fmu.vars {
            if v.ty == Ty::Real && (v.causality == "output" || v.causality == "local") {
                cols.push((format!("{n}.{}", v.name), inst, v.vr));
            }
        }
    }
    let record = |rows: &mut Vec<Vec<u64>>| {
        let row = cols
            .iter()
            .map(|(_, inst, vr)| {
                let mut x = [0.0];
                assert!(inst.get_real(&[*vr], &mut x) <= fmi2Warning);
                x[0].to_bits()
            })
            .collect();
        rows.push(row);
    };
    let mut rows = Vec::new();
    record(&mut rows);
    let steps = ((stop - t0) / h).round() as u64;
    for k in 0..steps {
        let t = t0 + k as f64 * h;
        // An event at t applies before the step from t (as the master does).
        events.retain(|(te, set_values)| {
            if *te <= t + 0.5 * h {
                for (name, x) in set_values {
                    set(name, *x);
                }
                false
            } else {
                true
            }
        });
        for n in &order {
            feed(n);
            let inst = &insts[n];
            let s = inst.do_step(t, h);
            assert!(
                s <= fmi2Warning,
                "{n} at t = {t}: {s}: {:?}",
                inst.sink.take()
            );
        }
        record(&mut rows);
    }
    Trace {
        names: cols.into_iter().map(|(n, _, _)| n).collect(),
        rows,
    }
}

fn runs_dir(platform: &str) -> PathBuf {
    root().join("target/platform-runs").join(platform)
}

fn write(trace: &Trace, platform: &str, run: &str) {
    let dir = runs_dir(platform);
    std::fs::create_dir_all(&dir).unwrap();
    let mut s = trace.names.join("\t");
    s.push('\n');
    for row in &trace.rows {
        let cells: Vec<String> = row.iter().map(|b| format!("{b:016x}")).collect();
        s.push_str(&cells.join("\t"));
        s.push('\n');
    }
    std::fs::write(dir.join(format!("{run}.tsv")), s).unwrap();
}

#[cfg_attr(not(any(windows, target_arch = "aarch64")), allow(dead_code))]
fn read(platform: &str, run: &str) -> Option<Trace> {
    let text = std::fs::read_to_string(runs_dir(platform).join(format!("{run}.tsv"))).ok()?;
    let mut lines = text.lines();
    let names = lines.next()?.split('\t').map(str::to_string).collect();
    let rows = lines
        .map(|l| {
            l.split('\t')
                .map(|c| u64::from_str_radix(c, 16).unwrap())
                .collect()
        })
        .collect();
    Some(Trace { names, rows })
}

#[cfg_attr(not(any(windows, target_arch = "aarch64")), allow(dead_code))]
/// How far apart two bit patterns are as f64 (ULPs on the ordered line; NaN vs not-NaN: max).
fn ulps(a: u64, b: u64) -> u64 {
    let key = |x: u64| -> i128 {
        if x >> 63 == 1 {
            -i128::from(x & !(1 << 63))
        } else {
            i128::from(x)
        }
    };
    if f64::from_bits(a).is_nan() != f64::from_bits(b).is_nan() {
        return u64::MAX;
    }
    u64::try_from((key(a) - key(b)).unsigned_abs()).unwrap_or(u64::MAX)
}

#[cfg_attr(not(any(windows, target_arch = "aarch64")), allow(dead_code))]
/// Per column that differs: first differing row, rows that differ, largest ULP distance, largest
/// absolute difference and that relative to the column's largest magnitude. Returns the report
/// and the largest relative difference.
fn compare(run: &str, linux: &Trace, win: &Trace) -> (String, f64) {
    assert_eq!(linux.names, win.names, "{run}: different columns");
    assert_eq!(linux.rows.len(), win.rows.len(), "{run}: different rows");
    let mut report = String::new();
    let mut worst = 0.0f64;
    let mut identical = 0;
    for (j, name) in linux.names.iter().enumerate() {
        let (mut first, mut count, mut max_ulps, mut max_abs, mut scale) =
            (None, 0usize, 0u64, 0.0f64, 0.0f64);
        for (i, (a, b)) in linux.rows.iter().zip(&win.rows).enumerate() {
            let (a, b) = (a[j], b[j]);
            let (x, y) = (f64::from_bits(a), f64::from_bits(b));
            scale = scale.max(x.abs());
            if a != b {
                first.get_or_insert(i);
                count += 1;
                max_ulps = max_ulps.max(ulps(a, b));
                max_abs = max_abs.max(if x.is_nan() || y.is_nan() {
                    f64::INFINITY
                } else {
                    (x - y).abs()
                });
            }
        }
        match first {
            None => identical += 1,
            Some(i) => {
                let rel = if scale > 0.0 {
                    max_abs / scale
                } else {
                    max_abs
                };
                worst = worst.max(rel);
                writeln!(
                    report,
                    "  {name}: {count} of {} steps differ, from step {i}; max {max_ulps} ulp, \
                     |d| = {max_abs:.3e}, relative {rel:.3e}",
                    linux.rows.len()
                )
                .unwrap();
            }
        }
    }
    let head = format!(
        "{run}: {identical} of {} columns bit-identical, largest relative difference {worst:.3e}\n",
        linux.names.len()
    );
    (head + &report, worst)
}

/// Built for Linux: write the linux64 traces (the reference of the win64 run) and check that a
/// run is deterministic within the platform (the same inputs give the same bits twice).
#[cfg(all(not(windows), not(target_arch = "aarch64")))]
#[test]
fn linux64_runs_are_written_and_repeat_bit_for_bit() {
    for (name, file, case) in RUNS {
        let trace = run(file, case);
        write(&trace, "linux64", name);
        let again = run(file, case);
        assert!(trace.rows == again.rows, "{name}: a second run differs");
    }
}

/// Built for Windows (under Wine) or for aarch64 Linux (under qemu-user, scripts/test-aarch64.sh):
/// this platform's traces (`PLATFORM`: win64, aarch64-linux) against the linux64 ones, bit for bit.
#[cfg(any(windows, target_arch = "aarch64"))]
#[test]
fn runs_match_linux64() {
    let platform = PLATFORM.0;
    let mut failures = Vec::new();
    for (name, file, case) in RUNS {
        let trace = run(file, case);
        write(&trace, platform, name);
        let linux = read("linux64", name).unwrap_or_else(|| {
            panic!(
                "{}: no linux64 trace: run `cargo test --release --test platform_runs` on Linux \
                 first",
                runs_dir("linux64").display()
            )
        });
        let (report, worst) = compare(name, &linux, &trace);
        eprint!("{report}");
        if worst > 0.0 {
            failures.push(format!("{name}: {worst:.3e} relative"));
        }
    }
    assert!(failures.is_empty(), "{platform} differs: {failures:?}");
}

#[test]
fn ulps_counts_representable_steps() {
    let one = 1.0f64.to_bits();
    assert_eq!(ulps(one, one + 1), 1);
    assert_eq!(ulps(0.0f64.to_bits(), (-0.0f64).to_bits()), 0);
    assert_eq!(
        ulps(f64::MIN_POSITIVE.to_bits(), (-f64::MIN_POSITIVE).to_bits()),
        2 << 52
    );
}
