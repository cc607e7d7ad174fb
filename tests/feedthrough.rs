//! The ModelStructure of every packaged FMU against its measured behaviour, through the `fmi`
//! crate: after initialization (and a few steps), each input (and each tunable parameter) is
//! changed on its own, without a step, and every output is read. The outputs that change must be
//! exactly the ones whose `<Outputs>` `dependencies` name that input, in the union over a few
//! operating points per FMU (a dependency that shows only in some modes, e.g. the CE's F_ext only
//! after the release, is structural and declared). A "fixed" kind is checked to be linear (half
//! the change gives half the effect). In Initialization Mode, the same changes may only move the
//! outputs whose `<InitialUnknowns>` name the input.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use std::collections::{BTreeMap, BTreeSet};
use std::io::Read;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Val {
    R(f64),
    I(i32),
    B(bool),
}

#[derive(Debug)]
struct Var {
    name: String,
    vr: u32,
    ty: char,
    causality: String,
    variability: String,
    min: f64,
    max: f64,
}

/// ScalarVariables (index = position + 1) and the two ModelStructure lists as
/// output index -> (known index -> kind).
struct Description {
    vars: Vec<Var>,
    outputs: BTreeMap<usize, BTreeMap<usize, String>>,
    initial: BTreeMap<usize, BTreeMap<usize, String>>,
}

fn description(id: &str) -> Description {
    let f = std::fs::File::open(common::fmu_path(id)).unwrap();
    let mut zip = zip::ZipArchive::new(f).unwrap();
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut xml)
        .unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let vars = doc
        .descendants()
        .filter(|n| n.has_tag_name("ScalarVariable"))
        .map(|sv| {
            let t = sv.children().find(|c| c.is_element()).unwrap();
            let bound = |k: &str, d: f64| t.attribute(k).map_or(d, |s| s.parse().unwrap());
            Var {
                name: sv.attribute("name").unwrap().into(),
                vr: sv.attribute("valueReference").unwrap().parse().unwrap(),
                ty: t.tag_name().name().chars().next().unwrap(),
                causality: sv.attribute("causality").unwrap().into(),
                variability: sv.attribute("variability").unwrap().into(),
                min: bound("min", f64::NEG_INFINITY),
                max: bound("max", f64::INFINITY),
            }
        })
        .collect();
    let list = |tag: &str| {
        let mut m = BTreeMap::new();
        if let Some(l) = doc.descendants().find(|n| n.has_tag_name(tag)) {
            for u in l.children().filter(|c| c.has_tag_name("Unknown")) {
                let index: usize = u.attribute("index").unwrap().parse().unwrap();
                let deps = u
                    .attribute("dependencies")
                    .unwrap_or_else(|| panic!("{id}: {tag} {index} has no dependencies"));
                let kinds = u.attribute("dependenciesKind").unwrap();
                let d: Vec<usize> = deps
                    .split_whitespace()
                    .map(|s| s.parse().unwrap())
                    .collect();
                let k: Vec<&str> = kinds.split_whitespace().collect();
                assert_eq!(d.len(), k.len(), "{id}: {tag} {index}");
                assert!(d.windows(2).all(|w| w[0] < w[1]), "{id}: {tag} {index}");
                m.insert(
                    index,
                    d.into_iter().zip(k.iter().map(|s| s.to_string())).collect(),
                );
            }
        }
        m
    };
    Description {
        vars,
        outputs: list("Outputs"),
        initial: list("InitialUnknowns"),
    }
}

impl Description {
    fn index(&self, name: &str) -> usize {
        1 + self.vars.iter().position(|v| v.name == name).unwrap()
    }
    fn var(&self, index: usize) -> &Var {
        &self.vars[index - 1]
    }
}

fn set(inst: &mut InstanceCS, v: &Var, x: Val) {
    match x {
        Val::R(r) => inst.set_real(&[v.vr], &[r]),
        Val::I(i) => inst.set_integer(&[v.vr], &[i]),
        Val::B(b) => inst.set_boolean(&[v.vr], &[i32::from(b)]),
    }
    .unwrap_or_else(|e| panic!("set {} = {x:?}: {e:?}", v.name));
}

fn get(inst: &mut InstanceCS, v: &Var) -> Val {
    match v.ty {
        'R' => {
            let mut o = [0.0];
            inst.get_real(&[v.vr], &mut o).unwrap();
            Val::R(o[0])
        }
        'I' => {
            let mut o = [0];
            inst.get_integer(&[v.vr], &mut o).unwrap();
            Val::I(o[0])
        }
        _ => {
            let mut o = [0];
            inst.get_boolean(&[v.vr], &mut o).unwrap();
            Val::B(o[0] != 0)
        }
    }
}

/// An operating point: start values set in Initialization Mode, then `steps` steps of 1 ms.
struct Point {
    start: &'static [(&'static str, Val)],
    steps: usize,
}

/// Per FMU: the change of each Real input (its sign flips where it would leave [min, max]; Boolean
/// inputs are toggled, Integer ones moved by 1) and the operating points.
type Case = (&'static str, &'static [(&'static str, f64)], Vec<Point>);

fn cases() -> Vec<Case> {
    use Val::*;
    vec![
        (
            "contractile_element",
            &[("activation", 0.25), ("F_ext", 1.0)],
            vec![
                // Spring mode, clamped (after 10 ms the SE carries force) and released.
                Point {
                    start: &[
                        ("activation", R(0.5)),
                        ("F_ext", R(2.0)),
                        ("clamped", B(true)),
                    ],
                    steps: 10,
                },
                Point {
                    start: &[
                        ("activation", R(0.5)),
                        ("F_ext", R(2.0)),
                        ("clamped", B(false)),
                    ],
                    steps: 10,
                },
                // Gearing mode: clamped, F_CE = q F_AE_max.
                Point {
                    start: &[
                        ("activation", R(0.5)),
                        ("F_ext", R(2.0)),
                        ("clamped", B(true)),
                        ("se_mode", I(0)),
                    ],
                    steps: 0,
                },
            ],
        ),
        (
            "muscle",
            &[
                ("u", 0.25),
                ("l_MTC", 1e-3),
                ("v_MTC", 0.05),
                ("a_MTC", 1.0),
            ],
            vec![
                Point {
                    start: &[("u", R(0.2)), ("l_MTC", R(0.34)), ("v_MTC", R(0.0))],
                    steps: 5,
                },
                Point {
                    start: &[("u", R(0.5)), ("l_MTC", R(0.345)), ("v_MTC", R(-0.05))],
                    steps: 5,
                },
            ],
        ),
        (
            "pendulum",
            &[("tau", 10.0), ("F_flexor", 100.0), ("F_extensor", 100.0)],
            vec![Point {
                start: &[
                    ("theta_start", R(0.05)),
                    ("F_flexor", R(300.0)),
                    ("F_extensor", R(400.0)),
                ],
                steps: 5,
            }],
        ),
        (
            "delay_pid",
            &[("measurement", 0.01), ("setpoint", 0.01)],
            vec![
                // At the start time the delayed signal is the initial measurement, which a set at
                // the start time replaces; with delay 0 the current sample enters the slope too.
                Point {
                    start: &[("measurement", R(0.02))],
                    steps: 0,
                },
                Point {
                    start: &[("measurement", R(0.02)), ("delay", R(0.0))],
                    steps: 3,
                },
            ],
        ),
        (
            "motor_disc_rig",
            &[("activation", 0.25), ("F_ext", 1.0)],
            vec![
                Point {
                    start: &[("activation", R(0.5)), ("F_ext", R(2.0))],
                    steps: 0,
                },
                // After the release (the load acts): the outputs are still the last sample's.
                Point {
                    start: &[("activation", R(0.5)), ("F_ext", R(2.0)), ("t_QR", R(0.01))],
                    steps: 20,
                },
            ],
        ),
    ]
}

/// The changed value of known `v` (currently `x`) by `delta` (Reals), legal in [min, max].
fn changed(v: &Var, x: Val, delta: f64) -> Val {
    match x {
        Val::R(r) => {
            let y = if r + delta <= v.max {
                r + delta
            } else {
                r - delta
            };
            assert!(
                y >= v.min && y <= v.max && y != r,
                "{}: {r} -> {y} outside [{}, {}]",
                v.name,
                v.min,
                v.max
            );
            Val::R(y)
        }
        Val::I(i) => Val::I(if (f64::from(i) + 1.0) <= v.max {
            i + 1
        } else {
            i - 1
        }),
        Val::B(b) => Val::B(!b),
    }
}

/// A fresh instance at `point`, with the optional `extra` set in Initialization Mode (for the
/// InitialUnknowns) or after the steps (for the Outputs); returns every output's value.
fn run(
    id: &str,
    d: &Description,
    point: &Point,
    extra: Option<(usize, Val)>,
    in_init: bool,
) -> BTreeMap<usize, Val> {
    let import = common::import(id);
    let mut inst = import.instantiate_cs(id, false, true).expect("instantiate");
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    for (n, x) in point.start {
        set(&mut inst, d.var(d.index(n)), *x);
    }
    let outputs: Vec<usize> = d.outputs.keys().copied().collect();
    let read = |inst: &mut InstanceCS| -> BTreeMap<usize, Val> {
        outputs.iter().map(|&o| (o, get(inst, d.var(o)))).collect()
    };
    if in_init {
        if let Some((k, x)) = extra {
            set(&mut inst, d.var(k), x);
        }
        return read(&mut inst);
    }
    inst.exit_initialization_mode().unwrap();
    let h = 1e-3;
    for n in 0..point.steps {
        inst.do_step(n as f64 * h, h, true).unwrap();
    }
    if let Some((k, x)) = extra {
        set(&mut inst, d.var(k), x);
    }
    read(&mut inst)
}

/// The current value of known `k` at `point` (its start value there, or the one of the XML).
fn current(id: &str, d: &Description, point: &Point, k: usize) -> Val {
    let v = d.var(k);
    if let Some((_, x)) = point.start.iter().find(|(n, _)| *n == v.name) {
        return *x;
    }
    let mut inst = common::import(id).instantiate_cs(id, false, true).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    get(&mut inst, v)
}

fn differs(a: &BTreeMap<usize, Val>, b: &BTreeMap<usize, Val>) -> BTreeSet<usize> {
    a.iter()
        .filter(|(o, x)| b[*o] != **x)
        .map(|(o, _)| *o)
        .collect()
}

#[test]
fn declared_dependencies_are_the_measured_feedthrough() {
    let all = cases();
    assert_eq!(
        all.iter().map(|c| c.0).collect::<Vec<_>>(),
        hill_fmus::ids().collect::<Vec<_>>(),
        "every FMU has its cases"
    );
    for (id, deltas, points) in all {
        let d = description(id);
        // The knowns: every input and every tunable parameter (none today: a set of one would
        // take effect at the next step, so no output may change).
        let knowns: Vec<usize> = (1..=d.vars.len())
            .filter(|&k| {
                let v = d.var(k);
                v.causality == "input" || (v.causality == "parameter" && v.variability == "tunable")
            })
            .collect();
        let delta = |k: usize| {
            let v = d.var(k);
            match v.ty {
                'R' => {
                    deltas
                        .iter()
                        .find(|(n, _)| *n == v.name)
                        .unwrap_or_else(|| panic!("{id}: no change given for {}", v.name))
                        .1
                }
                _ => 1.0,
            }
        };
        let mut measured: BTreeMap<usize, BTreeSet<usize>> = BTreeMap::new();
        let mut initial: BTreeMap<usize, BTreeSet<usize>> = BTreeMap::new();
        for p in &points {
            let base = run(id, &d, p, None, false);
            let base_init = run(id, &d, p, None, true);
            for &k in &knowns {
                let x = current(id, &d, p, k);
                let y = changed(d.var(k), x, delta(k));
                let after = run(id, &d, p, Some((k, y)), false);
                for o in differs(&base, &after) {
                    measured.entry(o).or_default().insert(k);
                    // A "fixed" kind: linear, half the change gives half the effect.
                    if d.outputs[&o].get(&k).map(String::as_str) == Some("fixed") {
                        let (Val::R(x0), Val::R(y1)) = (x, y) else {
                            panic!("{id}: fixed kind on a non-Real")
                        };
                        let half = run(id, &d, p, Some((k, Val::R(0.5 * (x0 + y1)))), false);
                        let (Val::R(b), Val::R(a), Val::R(m)) = (base[&o], after[&o], half[&o])
                        else {
                            panic!()
                        };
                        assert!(
                            ((m - b) - 0.5 * (a - b)).abs() <= 1e-9 * (a - b).abs(),
                            "{id}: {} not linear in {}: {b} {m} {a}",
                            d.var(o).name,
                            d.var(k).name
                        );
                    }
                }
                let after_init = run(id, &d, p, Some((k, y)), true);
                for o in differs(&base_init, &after_init) {
                    initial.entry(o).or_default().insert(k);
                }
            }
        }
        for (&o, deps) in &d.outputs {
            // The inputs among the knowns (an FMU with Model Exchange also names its states).
            let declared: BTreeSet<usize> = deps
                .keys()
                .copied()
                .filter(|k| knowns.contains(k))
                .collect();
            let got = measured.remove(&o).unwrap_or_default();
            let names = |s: &BTreeSet<usize>| {
                s.iter()
                    .map(|&k| d.var(k).name.as_str())
                    .collect::<Vec<_>>()
            };
            assert_eq!(
                names(&got),
                names(&declared),
                "{id}: output {} (measured vs declared)",
                d.var(o).name
            );
            eprintln!("{id}: {} <- {:?}", d.var(o).name, names(&declared));
            let init: BTreeSet<usize> = d.initial[&o].keys().copied().collect();
            let got_init = initial.remove(&o).unwrap_or_default();
            assert!(
                got_init.is_subset(&init),
                "{id}: initial unknown {} depends on {:?}, declared {:?}",
                d.var(o).name,
                names(&got_init),
                names(&init)
            );
            assert!(declared.is_subset(&init), "{id}: {}", d.var(o).name);
        }
    }
}
