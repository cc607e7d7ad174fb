//! SSP 1.0 export (`hill ssp`): the package's structure against the experiment file it came from
//! (components, shared FMU resources byte-identical to target/fmu, connectors, connections, the
//! merged start values of the case, the default experiment), and the refusals (timed events, a
//! point index out of range, a bad reference). The run by the independent master ecos is
//! tests/python/test_ecos.py.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use hill_cosim::master::{Loaded, Value};
use hill_cosim::ssp;
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

fn fmu_dir() -> PathBuf {
    common::fmu_path("muscle").parent().unwrap().to_path_buf()
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn tmpdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hill-ssp-test-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn unzip(path: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut z = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    let mut out = BTreeMap::new();
    for i in 0..z.len() {
        let mut e = z.by_index(i).unwrap();
        let mut b = Vec::new();
        e.read_to_end(&mut b).unwrap();
        out.insert(e.name().to_string(), b);
    }
    out
}

#[test]
fn e5_muscles_case_exports_as_ssp_1_0() {
    let file = root().join("experiments/e5_muscles.json");
    let loaded = Loaded::from_file(&file).unwrap();
    let exp = loaded.exp.clone();
    let k = exp
        .cases
        .iter()
        .position(|c| c.name == "PID | ramp")
        .unwrap();
    let out = tmpdir("muscles").join("e5_muscles.ssp");
    let pkg = ssp::export(&file, k, &fmu_dir(), &out).unwrap();
    assert_eq!(pkg.point_name, "PID | ramp");

    let files = unzip(&out);
    let names: Vec<&str> = files.keys().map(String::as_str).collect();
    // Flexor and extensor share one muscle.fmu; every FMU is the packaged file, byte for byte.
    assert_eq!(
        names,
        [
            "SystemStructure.ssd",
            "resources/delay_pid.fmu",
            "resources/muscle.fmu",
            "resources/pendulum.fmu"
        ]
    );
    for id in ["delay_pid", "muscle", "pendulum"] {
        assert_eq!(
            files[&format!("resources/{id}.fmu")],
            std::fs::read(common::fmu_path(id)).unwrap(),
            "{id}"
        );
    }

    let text = String::from_utf8(files["SystemStructure.ssd"].clone()).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    const SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
    const SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
    const SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
    let root_el = doc.root_element();
    assert!(root_el.has_tag_name((SSD, "SystemStructureDescription")));
    assert_eq!(root_el.attribute("version"), Some("1.0"));
    assert_eq!(root_el.attribute("name"), Some("e5_muscles"));
    // SSP 1.0 order of the children: System, Units, DefaultExperiment.
    let kids: Vec<&str> = root_el
        .children()
        .filter(|n| n.is_element())
        .map(|n| n.tag_name().name())
        .collect();
    assert_eq!(kids, ["System", "Units", "DefaultExperiment"]);
    let de = root_el
        .children()
        .find(|n| n.has_tag_name((SSD, "DefaultExperiment")))
        .unwrap();
    assert_eq!(
        de.attribute("startTime").unwrap().parse::<f64>().unwrap(),
        exp.start
    );
    assert_eq!(
        de.attribute("stopTime").unwrap().parse::<f64>().unwrap(),
        exp.stop
    );
    let ann = de
        .descendants()
        .find(|n| n.has_tag_name((SSC, "Annotation")))
        .unwrap();
    assert_eq!(ann.attribute("type"), Some(ssp::ANNOTATION_TYPE));
    let hill = ann.children().find(|n| n.is_element()).unwrap();
    assert_eq!(
        hill.attribute("stepSize").unwrap().parse::<f64>().unwrap(),
        exp.step
    );
    assert_eq!(hill.attribute("algorithm"), Some("gauss-seidel"));
    assert_eq!(hill.attribute("case"), Some("PID | ramp"));

    let units: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name((SSC, "Unit")))
        .map(|n| n.attribute("name").unwrap())
        .collect();
    let components: Vec<roxmltree::Node> = doc
        .descendants()
        .filter(|n| n.has_tag_name((SSD, "Component")))
        .collect();
    let mut comp_names: Vec<&str> = components
        .iter()
        .map(|c| c.attribute("name").unwrap())
        .collect();
    comp_names.sort();
    assert_eq!(comp_names, ["ctrl", "extensor", "flexor", "pendulum"]);
    // Connectors: kind and type from the FMU's modelDescription; units defined under ssd:Units.
    let connector = |inst: &str, var: &str| -> (String, String) {
        let c = components
            .iter()
            .find(|c| c.attribute("name") == Some(inst))
            .unwrap();
        let n = c
            .descendants()
            .find(|n| n.has_tag_name((SSD, "Connector")) && n.attribute("name") == Some(var))
            .unwrap_or_else(|| panic!("no connector {inst}.{var}"));
        let ty = n.children().find(|n| n.is_element()).unwrap();
        if let Some(u) = ty.attribute("unit") {
            assert!(units.contains(&u), "unit {u} of {inst}.{var} not defined");
        }
        (
            n.attribute("kind").unwrap().to_string(),
            ty.tag_name().name().to_string(),
        )
    };
    for c in &components {
        let inst = c.attribute("name").unwrap();
        let id = &exp.fmus[inst];
        assert_eq!(
            c.attribute("source"),
            Some(format!("resources/{id}.fmu").as_str())
        );
        assert_eq!(c.attribute("type"), Some("application/x-fmu-sharedlibrary"));
    }
    assert_eq!(
        connector("pendulum", "beta"),
        ("output".into(), "Real".into())
    );
    assert_eq!(
        connector("pendulum", "interpolate_inputs"),
        ("parameter".into(), "Boolean".into())
    );
    assert_eq!(
        connector("ctrl", "controller"),
        ("parameter".into(), "Integer".into())
    );
    assert_eq!(connector("flexor", "u"), ("input".into(), "Real".into()));

    // Connections: exactly the file's, each from an output to an input of the same type.
    let conns: Vec<(String, String)> = doc
        .descendants()
        .filter(|n| n.has_tag_name((SSD, "Connection")))
        .map(|n| {
            let (a, av, b, bv) = (
                n.attribute("startElement").unwrap(),
                n.attribute("startConnector").unwrap(),
                n.attribute("endElement").unwrap(),
                n.attribute("endConnector").unwrap(),
            );
            let (ka, ta) = connector(a, av);
            let (kb, tb) = connector(b, bv);
            assert_eq!((ka.as_str(), kb.as_str()), ("output", "input"));
            assert_eq!(ta, tb);
            (format!("{a}.{av}"), format!("{b}.{bv}"))
        })
        .collect();
    let want: Vec<(String, String)> = exp
        .connections
        .iter()
        .map(|c| (c.from.clone(), c.to.clone()))
        .collect();
    assert_eq!(conns, want);

    // Parameter sets: the file's start values with the case's on top, typed by the FMU.
    let mut want: BTreeMap<String, String> = BTreeMap::new();
    for (r, v) in exp.start_values.iter().chain(exp.cases[k].set.iter()) {
        let s = match v {
            Value::Bool(b) => b.to_string(),
            Value::Number(x) => format!("{x}"),
        };
        want.insert(r.clone(), s);
    }
    let mut got: BTreeMap<String, String> = BTreeMap::new();
    for c in &components {
        let inst = c.attribute("name").unwrap();
        for set in c
            .descendants()
            .filter(|n| n.has_tag_name((SSV, "ParameterSet")))
        {
            assert_eq!(set.attribute("name"), Some(ssp::PARAMETER_SET));
            assert_eq!(set.attribute("version"), Some("1.0"));
            assert!(set.parent().unwrap().has_tag_name((SSD, "ParameterValues")));
            for p in set
                .descendants()
                .filter(|n| n.has_tag_name((SSV, "Parameter")))
            {
                let var = p.attribute("name").unwrap();
                let (kind, ty) = connector(inst, var);
                assert_eq!(kind, "parameter", "{inst}.{var}");
                let val = p.children().find(|n| n.is_element()).unwrap();
                assert_eq!(val.tag_name().name(), ty, "{inst}.{var}");
                let v = val.attribute("value").unwrap();
                // Integers are written as integers, the file has them as numbers.
                let v = if ty == "Integer" {
                    format!("{}", v.parse::<f64>().unwrap())
                } else {
                    v.to_string()
                };
                got.insert(format!("{inst}.{var}"), v);
            }
        }
    }
    assert_eq!(got, want);
    // The numbers round-trip exactly.
    assert_eq!(
        got["ctrl.stim_gain"].parse::<f64>().unwrap(),
        0.2341552030270208
    );
}

#[test]
fn an_experiment_with_events_is_refused() {
    let file = root().join("experiments/ce_clamp_release.json");
    let out = tmpdir("events").join("x.ssp");
    let e = ssp::export(&file, 0, &fmu_dir(), &out)
        .unwrap_err()
        .to_string();
    let line = std::fs::read_to_string(&file)
        .unwrap()
        .lines()
        .position(|l| l.contains("\"events\""))
        .unwrap()
        + 1;
    assert!(e.contains(&format!("ce_clamp_release.json:{line}:")), "{e}");
    assert!(e.contains("SSP 1.0 cannot express them"), "{e}");
    assert!(!out.exists());
}

#[test]
fn a_point_out_of_range_and_a_bad_reference_are_refused() {
    let file = root().join("experiments/e5_torque.json");
    let out = tmpdir("range").join("x.ssp");
    let e = ssp::export(&file, 9, &fmu_dir(), &out)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("there is no point 9: the experiment has 9"),
        "{e}"
    );
    let text = std::fs::read_to_string(&file)
        .unwrap()
        .replace("\"ctrl.u0\"", "\"ctrl.u_zero\"");
    let bad = tmpdir("badref").join("bad.json");
    std::fs::write(&bad, text).unwrap();
    let e = ssp::export(&bad, 0, &fmu_dir(), &out)
        .unwrap_err()
        .to_string();
    assert!(e.contains("has no variable \"u_zero\""), "{e}");
    assert!(!out.exists());
}
