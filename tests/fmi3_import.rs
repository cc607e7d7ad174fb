//! The packaged FMI 3.0 FMUs through a real importer, the `fmi` crate's `fmi3` feature: every FMU
//! imports, instantiates for Co-Simulation, runs its default experiment's first second with
//! outputs bit-identical to the FMI 2.0 FMU through the same crate (its FMI 3.0 FMU-state
//! functions are compiled out in 0.8; `tests/fmi3_api.rs` tests the states through the C API).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use fmi::fmi2::instance::{CoSimulation as Cs2, Common as Common2};
use fmi::fmi3::{import::Fmi3Import, CoSimulation, Common, Fmi3Model, GetSet};
use std::path::PathBuf;

fn import3(id: &str) -> Fmi3Import {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("target/fmu/fmi3/{id}.fmu"));
    fmi::import::from_path(p).expect("import FMI 3.0 FMU")
}

/// The Float64 outputs' value references, from the FMI 3.0 XML of the FMU.
fn outputs(id: &str) -> Vec<u32> {
    let xml = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("modelDescription/fmi3/{id}.xml")),
    )
    .unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("Float64") && n.attribute("causality") == Some("output"))
        .map(|n| n.attribute("valueReference").unwrap().parse().unwrap())
        .collect()
}

/// The FMI 3.0 XML gives the Float64 units by `declaredType` (fmi-schema 0.8 refuses `unit` on
/// `<Float64>` itself), so the crate's strict reader accepts it.
#[test]
fn every_fmi3_fmu_runs_in_the_fmi_crate_like_its_fmi2_twin() {
    let (h, n) = (1e-3, 1000);
    for id in hill_fmus::ids() {
        let outs = outputs(id);
        let import = import3(id);
        let mut inst = import
            .instantiate_cs("i", false, false, false, false, &[])
            .expect("instantiate");
        assert_eq!(inst.get_version(), "3.0");
        inst.enter_initialization_mode(None, 0.0, None).unwrap();
        inst.exit_initialization_mode().unwrap();
        let mut three = Vec::new();
        let mut v = vec![0.0; outs.len()];
        let (mut ehn, mut term, mut early, mut last) = (false, false, false, 0.0);
        for k in 0..n {
            inst.do_step(
                k as f64 * h,
                h,
                true,
                &mut ehn,
                &mut term,
                &mut early,
                &mut last,
            )
            .unwrap();
            inst.get_float64(&outs, &mut v).unwrap();
            three.push(v.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
            if term {
                break;
            }
        }
        let import2 = common::import(id);
        let mut i2 = import2
            .instantiate_cs("i", false, false)
            .expect("instantiate 2.0");
        i2.setup_experiment(None, 0.0, None).unwrap();
        i2.enter_initialization_mode().unwrap();
        i2.exit_initialization_mode().unwrap();
        for (k, want) in three.iter().enumerate() {
            let _ = i2.do_step(k as f64 * h, h, true);
            i2.get_real(&outs, &mut v).unwrap();
            assert_eq!(
                &v.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                want,
                "{id} step {k}"
            );
        }
    }
}
