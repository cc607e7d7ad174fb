//! The Rust master with the FMI 3.0 FMUs (`target/fmu/fmi3/<id>.fmu`): every experiment file
//! `hill reproduce` runs (E2-E5 and the CE / rig releases, one point of each E6 map) gives traces
//! bit-identical to those with the FMI 2.0 FMUs, with FMI 3.0 as the run's default and mixed per
//! instance (pendulum FMI 3.0, muscles FMI 2.0); the variable-step master (FMU states) too; an
//! entry's FMI version is read, and a bad one is refused naming the instance, the FMU and the
//! value.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use hill_cosim::master::experiment::{FmuEntry, VariableStep};
use hill_cosim::master::{FmiVersion, FmuSpec, Loaded, Prepared, RunResult};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn fmu_dir() -> PathBuf {
    let d = common::fmu_path("contractile_element")
        .parent()
        .unwrap()
        .to_path_buf();
    assert!(
        d.join("fmi3/contractile_element.fmu").exists(),
        "FMI 3.0 FMUs missing: run `cargo xtask package`"
    );
    d
}

fn load(file: &str) -> Loaded {
    let mut l = Loaded::from_file(&root().join("experiments").join(file)).unwrap();
    l.fmi_default = FmiVersion::V2;
    l
}

/// A run as bits: the times, every recorded value, and when it ended early (and whether by
/// termination rather than a discarded step).
type Bits = (Vec<u64>, Vec<u64>, Option<(u64, bool)>);

/// Every recorded value, time and the end of a run, as bits.
fn bits(r: &RunResult) -> Bits {
    (
        r.times.iter().map(|t| t.to_bits()).collect(),
        r.rows.iter().flatten().map(|x| x.to_bits()).collect(),
        r.ended_early
            .as_ref()
            .map(|(t, why)| (t.to_bits(), hill_cosim::master::ended_by_termination(why))),
    )
}

/// Run the points `pick` (all when `None`) of `loaded`, returning their traces as bits.
fn run(loaded: Loaded, pick: Option<&[usize]>) -> Vec<Bits> {
    let prep = Prepared::new(loaded, &fmu_dir()).unwrap();
    let points = prep.points();
    let idx: Vec<usize> = match pick {
        Some(p) => p.to_vec(),
        None => (0..points.len()).collect(),
    };
    idx.iter()
        .map(|&k| bits(&prep.run(&points[k].1).unwrap()))
        .collect()
}

/// The FMI 3.0 traces of `file` (FMI 3.0 as the run's default) against the FMI 2.0 ones.
fn same_with_fmi3(file: &str, pick: Option<&[usize]>) -> usize {
    let two = run(load(file), pick);
    let mut l3 = load(file);
    l3.fmi_default = FmiVersion::V3;
    let three = run(l3, pick);
    assert_eq!(two.len(), three.len());
    for (k, (a, b)) in two.iter().zip(&three).enumerate() {
        assert!(!a.0.is_empty());
        assert_eq!(
            a, b,
            "{file}: point {k} differs between FMI 2.0 and FMI 3.0"
        );
    }
    two.len()
}

#[test]
fn ce_and_rig_releases_are_bit_identical_with_fmi3() {
    for f in [
        "ce_clamp_release.json",
        "ce_isotonic_load_mass.json",
        "rig_quick_release.json",
    ] {
        assert_eq!(same_with_fmi3(f, None), 1);
    }
}

#[test]
fn e4_six_muscles_are_bit_identical_with_fmi3() {
    assert_eq!(same_with_fmi3("e4_fv_six_muscles.json", None), 60);
}

#[test]
fn e5_torque_and_muscles_are_bit_identical_with_fmi3() {
    assert_eq!(same_with_fmi3("e5_torque.json", None), 9);
    assert_eq!(same_with_fmi3("e5_muscles.json", None), 9);
}

#[test]
fn one_point_of_each_e6_map_is_bit_identical_with_fmi3() {
    // A point in the middle of each map, and its first point (a toppling one in the gain maps).
    for f in [
        "e6_gains_torque.json",
        "e6_gains_muscles.json",
        "e6_arm_cocontraction.json",
    ] {
        let n = Prepared::new(load(f), &fmu_dir()).unwrap().points().len();
        assert_eq!(same_with_fmi3(f, Some(&[0, n / 2])), 2, "{f}");
    }
}

#[test]
fn a_mixed_experiment_is_bit_identical() {
    let mut mixed = load("e5_muscles.json");
    mixed.exp.fmus.insert(
        "pendulum".into(),
        FmuSpec::Entry(FmuEntry {
            fmu: "pendulum".into(),
            fmi_version: Some("3.0".into()),
        }),
    );
    assert_eq!(mixed.fmi_version("pendulum"), FmiVersion::V3);
    assert_eq!(mixed.fmi_version("flexor"), FmiVersion::V2);
    let d = fmu_dir();
    assert_eq!(mixed.fmu_file("pendulum", &d), d.join("fmi3/pendulum.fmu"));
    assert_eq!(mixed.fmu_file("flexor", &d), d.join("muscle.fmu"));
    assert_eq!(run(mixed, None), run(load("e5_muscles.json"), None));
    // And the other way round: FMI 3.0 by default, the muscles as FMI 2.0 entries.
    let mut other = load("e5_muscles.json");
    other.fmi_default = FmiVersion::V3;
    for m in ["flexor", "extensor"] {
        other.exp.fmus.insert(
            m.into(),
            FmuSpec::Entry(FmuEntry {
                fmu: "muscle".into(),
                fmi_version: Some("2.0".into()),
            }),
        );
    }
    assert_eq!(
        run(other, Some(&[4])),
        run(load("e5_muscles.json"), Some(&[4]))
    );
}

#[test]
fn variable_steps_with_fmu_states_are_bit_identical_with_fmi3() {
    let vs = VariableStep {
        tolerance: 1e-6,
        min_step: 1e-5,
        max_step: 1e-2,
    };
    for f in ["ce_clamp_release.json", "e5_muscles.json"] {
        let mut two = load(f);
        two.exp.variable_step = Some(vs);
        two.exp.stop = two.exp.stop.min(3.5);
        let mut three = two.clone();
        three.fmi_default = FmiVersion::V3;
        let (a, b) = (run(two, Some(&[0])), run(three, Some(&[0])));
        assert!(a[0].0.len() > 10, "{f}: {} steps", a[0].0.len());
        assert_eq!(a, b, "{f}");
    }
}

fn tmp(tag: &str, text: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hill-fmi3-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join("exp.json");
    std::fs::write(&p, text).unwrap();
    p
}

fn file_with(fmus: &str) -> String {
    format!(
        r#"{{
  "name": "t",
  "fmus": {fmus},
  "start_values": {{"ce.activation": 1.0, "ce.clamped": false, "ce.F_ext": 5.0}},
  "step": 0.001,
  "stop": 0.01,
  "record": ["ce.v_CE", "ce.clamped"]
}}
"#
    )
}

#[test]
fn an_entry_names_its_version_and_a_bad_one_is_refused() {
    let p = tmp(
        "entry",
        &file_with(r#"{"ce": {"fmu": "contractile_element", "fmi_version": "3.0"}}"#),
    );
    let l = Loaded::from_file(&p).unwrap();
    assert_eq!(l.fmi_version("ce"), FmiVersion::V3);
    let prep = Prepared::new(l, &fmu_dir()).unwrap();
    let r3 = prep.run(&Default::default()).unwrap();
    let plain = Loaded::from_file(&tmp(
        "plain",
        &file_with(r#"{"ce": "contractile_element"}"#),
    ))
    .unwrap();
    let mut plain2 = plain.clone();
    plain2.fmi_default = FmiVersion::V2;
    let r2 = Prepared::new(plain2, &fmu_dir())
        .unwrap()
        .run(&Default::default())
        .unwrap();
    assert_eq!(bits(&r2), bits(&r3));
    assert_eq!(r3.times.len(), 11);

    let p = tmp(
        "bad",
        &file_with(r#"{"ce": {"fmu": "contractile_element", "fmi_version": "4.0"}}"#),
    );
    let msg = format!("{:#}", Loaded::from_file(&p).unwrap_err());
    for needle in [
        "exp.json:3:",
        "\"ce\"",
        "contractile_element",
        "\"4.0\"",
        "\"3.0\"",
    ] {
        assert!(msg.contains(needle), "{needle} not in: {msg}");
    }

    let p = tmp(
        "field",
        &file_with(r#"{"ce": {"fmu": "contractile_element", "version": "3.0"}}"#),
    );
    let msg = format!("{:#}", Loaded::from_file(&p).unwrap_err());
    assert!(msg.contains("fmi_version"), "{msg}");
}

#[test]
fn a_file_of_the_other_version_is_refused_by_name() {
    let fmu3 = fmu_dir().join("fmi3/contractile_element.fmu");
    let p = tmp(
        "mismatch",
        &file_with(&format!(r#"{{"ce": "{}"}}"#, fmu3.display())),
    );
    let mut l = Loaded::from_file(&p).unwrap();
    l.fmi_default = FmiVersion::V2;
    let msg = match Prepared::new(l, &fmu_dir()) {
        Ok(_) => panic!("an FMI 3.0 file run as FMI 2.0 was accepted"),
        Err(e) => format!("{e:#}"),
    };
    for needle in [
        "\"ce\"",
        "is an FMI 3.0 FMU",
        "FMI 2.0",
        "\"fmi_version\": \"3.0\"",
    ] {
        assert!(msg.contains(needle), "{needle} not in: {msg}");
    }
    // Named as FMI 3.0, the same path runs.
    let p = tmp(
        "pathok",
        &file_with(&format!(
            r#"{{"ce": {{"fmu": "{}", "fmi_version": "3"}}}}"#,
            fmu3.display()
        )),
    );
    let l = Loaded::from_file(&p).unwrap();
    assert!(Prepared::new(l, &fmu_dir())
        .unwrap()
        .run(&Default::default())
        .is_ok());
}

#[test]
fn hill_run_takes_the_fmi_switch() {
    let hill = PathBuf::from(env!("CARGO_BIN_EXE_hill"));
    let file = root().join("experiments/ce_clamp_release.json");
    let out = |args: &[&str], tag: &str| -> Vec<u8> {
        let d = std::env::temp_dir().join(format!("hill-fmi3-cli-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        let o = std::process::Command::new(&hill)
            .args(args)
            .arg("--fmu-dir")
            .arg(fmu_dir())
            .arg("run")
            .arg(&file)
            .arg("--out")
            .arg(&d)
            .env_remove("HILL_FMI_VERSION")
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let csv = std::fs::read_dir(&d)
            .unwrap()
            .next()
            .unwrap()
            .unwrap()
            .path();
        std::fs::read(Path::new(&csv)).unwrap()
    };
    let two = out(&[], "2");
    assert_eq!(out(&["--fmi", "3"], "3"), two);
    assert_eq!(out(&["--fmi", "3.0"], "30"), two);
    let o = std::process::Command::new(&hill)
        .args(["--fmi", "4", "run"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("\"4\" is not an FMI version"));
}

#[test]
fn the_ssp_export_refuses_fmi3_instances_by_name() {
    let mut l = load("e5_torque.json");
    l.fmi_default = FmiVersion::V3;
    let msg = match hill_cosim::ssp::package(l, 0, &fmu_dir()) {
        Ok(_) => panic!("an FMI 3.0 instance was packed into an SSP"),
        Err(e) => format!("{e:#}"),
    };
    assert!(
        msg.contains("is run with FMI 3.0") && msg.contains("FMI 2.0 FMUs only"),
        "{msg}"
    );
}

/// The FMI 3.0 FMUs give a Float64's unit by its `declaredType`; the master reads the same unit
/// for every variable as from the FMI 2.0 FMU (the unit-mismatch check of a connection uses it).
#[test]
fn fmi3_units_come_from_the_declared_types_like_fmi2() {
    use hill_cosim::master::fmu::FmuInfo;
    let dir = fmu_dir();
    for id in hill_fmus::ids() {
        let two = FmuInfo::open(&dir.join(format!("{id}.fmu"))).unwrap();
        let three = FmuInfo::open(&dir.join(format!("fmi3/{id}.fmu"))).unwrap();
        let mut with_unit = 0;
        for (name, v) in &two.vars {
            assert_eq!(three.vars[name].unit, v.unit, "{id}.{name}");
            with_unit += usize::from(v.unit.is_some());
        }
        assert!(with_unit > 0, "{id}");
    }
}
