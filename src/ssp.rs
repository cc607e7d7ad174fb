//! SSP 1.0 export: one point of an experiment file (a case, or a case x sweep point, numbered as
//! `hill run` numbers its CSV files) as a System Structure Package, `.ssp`: a zip with
//! `SystemStructure.ssd` at its root and the FMUs under `resources/`.
//!
//! What the SSD holds (SSP 1.0, namespaces `http://ssp-standard.org/SSP1/...`):
//! - one `ssd:Component` per instance, `source="resources/<file>.fmu"` (instances of the same FMU
//!   share one file), with an `ssd:Connector` for every input, output, parameter and
//!   calculatedParameter of the FMU (kind = FMI 2.0 causality; `ssc:Real`/`Integer`/`Boolean`/
//!   `String`, Real connectors with the FMU's unit, defined under `ssd:Units` from the FMU's
//!   `UnitDefinitions`);
//! - one `ssd:Connection` per connection of the file;
//! - the start values of the file merged with those of the point (the point's win, as in the
//!   master) as one inline `ssv:ParameterSet` named [`PARAMETER_SET`] per component, in
//!   `ssd:ParameterBindings/ssd:ParameterBinding/ssd:ParameterValues`;
//! - `ssd:DefaultExperiment` with startTime / stopTime. SSP 1.0 has no step size nor coupling
//!   algorithm: both go into an annotation of type [`ANNOTATION_TYPE`] together with the source
//!   file and the point's name, for tools (and people) that want them.
//!
//! SSP 1.0 cannot express the timed input changes of `events`: an experiment with events is
//! refused rather than exported without them. Every reference is checked against the FMUs first,
//! exactly as before a run (the export opens the experiment through [`Prepared::new`]).

use crate::master::experiment::{split, Algorithm, Loaded, Value};
use crate::master::Prepared;
use crate::output::write_atomic;
use anyhow::{anyhow, bail, Context, Result};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// Name of the parameter set holding the start values (ecos applies a parameter set only when it
/// is named at initialization: `sim.init(parameter_set="start_values")`).
pub const PARAMETER_SET: &str = "start_values";

/// Type of the annotation of `ssd:DefaultExperiment` carrying step size and algorithm.
pub const ANNOTATION_TYPE: &str = "hill_cosim.experiment";

/// One variable of an FMU as the SSD needs it.
#[derive(Debug, Clone)]
struct Var {
    name: String,
    causality: String,
    /// `Real`, `Integer`, `Boolean`, `String` or `Enumeration`.
    ty: String,
    unit: Option<String>,
}

/// What the SSD needs from one FMU's modelDescription.xml.
#[derive(Debug, Clone)]
struct Model {
    vars: Vec<Var>,
    /// Unit name -> the `BaseUnit` attributes (name, value) of its definition.
    units: BTreeMap<String, Vec<(String, String)>>,
}

fn read_model(path: &Path) -> Result<Model> {
    let xml = crate::master::fmu::model_description(path)?;
    let doc = roxmltree::Document::parse(&xml).map_err(|e| {
        anyhow!(
            "FMU {}: modelDescription.xml is malformed: {e}",
            path.display()
        )
    })?;
    let root = doc.root_element();
    let mut units = BTreeMap::new();
    if let Some(defs) = root.children().find(|n| n.has_tag_name("UnitDefinitions")) {
        for u in defs.children().filter(|n| n.has_tag_name("Unit")) {
            let Some(name) = u.attribute("name") else {
                continue;
            };
            let base = u
                .children()
                .find(|n| n.has_tag_name("BaseUnit"))
                .map(|b| {
                    b.attributes()
                        .map(|a| (a.name().to_string(), a.value().to_string()))
                        .collect()
                })
                .unwrap_or_default();
            units.insert(name.to_string(), base);
        }
    }
    let mut vars = Vec::new();
    if let Some(mv) = root.children().find(|n| n.has_tag_name("ModelVariables")) {
        for sv in mv.children().filter(|n| n.has_tag_name("ScalarVariable")) {
            let Some(elem) = sv.children().find(|n| n.is_element()) else {
                continue;
            };
            vars.push(Var {
                name: sv.attribute("name").unwrap_or_default().to_string(),
                causality: sv.attribute("causality").unwrap_or("local").to_string(),
                ty: elem.tag_name().name().to_string(),
                unit: elem.attribute("unit").map(str::to_string),
            });
        }
    }
    Ok(Model { vars, units })
}

/// XML attribute escaping.
fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' => out.push_str("&#10;"),
            c => out.push(c),
        }
    }
    out
}

/// Shortest round-trip decimal of an f64 (Rust's `{}`), which is a valid xs:double.
fn num(x: f64) -> String {
    format!("{x}")
}

/// A built package: the SSD text and the FMU files it references.
#[derive(Debug, Clone)]
pub struct Package {
    /// `SystemStructure.ssd`.
    pub ssd: String,
    /// (entry name under `resources/`, FMU file on disk).
    pub resources: Vec<(String, PathBuf)>,
    /// Name of the exported point (the case name, or empty when the file has no cases).
    pub point_name: String,
}

/// Build the SSP of point `index` of an experiment (points numbered as `hill run` numbers them).
pub fn package(loaded: Loaded, index: usize, fmu_dir: &Path) -> Result<Package> {
    if !loaded.exp.events.is_empty() {
        return Err(loaded.err(
            "events",
            format!(
                "the experiment has {} timed input change(s) in \"events\": SSP 1.0 cannot express them, so it is not exported (an SSP without them would run a different experiment)",
                loaded.exp.events.len()
            ),
        ));
    }
    if let Some(inst) = loaded
        .exp
        .fmus
        .keys()
        .find(|i| loaded.fmi_version(i) != crate::master::FmiVersion::V2)
    {
        return Err(loaded.err(
            inst,
            format!(
                "instance \"{inst}\" is run with FMI {}: the SSP export packs FMI 2.0 FMUs only \
                 (run it without --fmi 3 / HILL_FMI_VERSION, or give the entry \"fmi_version\": \"2.0\")",
                loaded.fmi_version(inst)
            ),
        ));
    }
    // Every check of a run (FMUs, variables, types, causalities, units) before anything is written.
    let prep = Prepared::new(loaded, fmu_dir)?;
    let points = prep.points();
    let (point_name, point) = points.get(index).cloned().ok_or_else(|| {
        anyhow!(
            "{}: there is no point {index}: the experiment has {} (numbered 0 .. {})",
            prep.loaded.path.display(),
            points.len(),
            points.len() - 1
        )
    })?;
    let loaded = &prep.loaded;
    let exp = &loaded.exp;

    // FMU files -> resource names (one file per distinct FMU, named after it).
    let mut resources: Vec<(String, PathBuf)> = Vec::new();
    let mut source_of: BTreeMap<String, String> = BTreeMap::new();
    let mut models: BTreeMap<String, Model> = BTreeMap::new();
    for inst in &prep.order {
        let path = loaded.fmu_file(inst, fmu_dir);
        let canon = std::fs::canonicalize(&path).unwrap_or_else(|_| path.clone());
        let entry = match resources.iter().find(|(_, p)| *p == canon) {
            Some((e, _)) => e.clone(),
            None => {
                let file = path
                    .file_name()
                    .map(|n| n.to_string_lossy().to_string())
                    .unwrap_or_else(|| format!("{inst}.fmu"));
                let e = if resources.iter().any(|(e, _)| *e == file) {
                    format!("{inst}_{file}")
                } else {
                    file
                };
                resources.push((e.clone(), canon));
                e
            }
        };
        models.insert(inst.clone(), read_model(&path)?);
        source_of.insert(inst.clone(), entry);
    }

    // Start values of the file, then those of the point (the point's win, as in the master).
    let mut values: BTreeMap<String, Value> = exp.start_values.clone();
    values.extend(point);
    let mut per_instance: BTreeMap<&str, Vec<(&str, &Value)>> = BTreeMap::new();
    for (r, v) in &values {
        let (i, var) = split(r).ok_or_else(|| anyhow!("bad reference {r}"))?;
        per_instance.entry(i).or_default().push((var, v));
    }

    let mut units: BTreeMap<String, Vec<(String, String)>> = BTreeMap::new();
    let mut x = String::new();
    let description = if point_name.is_empty() {
        exp.description.clone()
    } else {
        format!("{} Case: {point_name}.", exp.description)
    };
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="{}" generationTool="hill_cosim {}">"#,
        esc(&exp.name),
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(
        x,
        r#"  <ssd:System name="{}" description="{}">"#,
        esc(&exp.name),
        esc(&description)
    );
    let _ = writeln!(x, "    <ssd:Elements>");
    for inst in &prep.order {
        let model = &models[inst];
        let _ = writeln!(
            x,
            r#"      <ssd:Component name="{}" type="application/x-fmu-sharedlibrary" source="resources/{}">"#,
            esc(inst),
            esc(&source_of[inst])
        );
        let _ = writeln!(x, "        <ssd:Connectors>");
        for v in &model.vars {
            if !matches!(
                v.causality.as_str(),
                "input" | "output" | "parameter" | "calculatedParameter"
            ) {
                continue;
            }
            let ty = match v.ty.as_str() {
                "Real" => match &v.unit {
                    Some(u) if model.units.contains_key(u) => {
                        let base = &model.units[u];
                        if let Some(prev) = units.get(u) {
                            if prev != base {
                                bail!("unit \"{u}\" is defined differently by two FMUs of the experiment");
                            }
                        }
                        units.insert(u.clone(), base.clone());
                        format!(r#"<ssc:Real unit="{}"/>"#, esc(u))
                    }
                    _ => "<ssc:Real/>".to_string(),
                },
                "Integer" => "<ssc:Integer/>".to_string(),
                "Boolean" => "<ssc:Boolean/>".to_string(),
                "String" => "<ssc:String/>".to_string(),
                // Enumerations would need ssd:Enumerations; none of this project's FMUs has one.
                _ => continue,
            };
            let _ = writeln!(
                x,
                r#"          <ssd:Connector name="{}" kind="{}">{ty}</ssd:Connector>"#,
                esc(&v.name),
                v.causality
            );
        }
        let _ = writeln!(x, "        </ssd:Connectors>");
        if let Some(params) = per_instance.get(inst.as_str()) {
            let _ = writeln!(x, "        <ssd:ParameterBindings>");
            let _ = writeln!(x, "          <ssd:ParameterBinding>");
            let _ = writeln!(x, "            <ssd:ParameterValues>");
            let _ = writeln!(
                x,
                r#"              <ssv:ParameterSet version="1.0" name="{PARAMETER_SET}">"#
            );
            let _ = writeln!(x, "                <ssv:Parameters>");
            for (var, value) in params {
                let ty = model
                    .vars
                    .iter()
                    .find(|v| v.name == *var)
                    .map(|v| v.ty.as_str())
                    .unwrap_or_default();
                let typed = match (ty, value) {
                    ("Real", Value::Number(n)) => format!(r#"<ssv:Real value="{}"/>"#, num(*n)),
                    ("Integer", Value::Number(n)) => {
                        format!(r#"<ssv:Integer value="{}"/>"#, *n as i64)
                    }
                    ("Boolean", Value::Bool(b)) => format!(r#"<ssv:Boolean value="{b}"/>"#),
                    _ => bail!(loaded.err(
                        &format!("{inst}.{var}"),
                        format!("{inst}.{var} ({ty}) cannot take {value} in an SSP parameter set")
                    )),
                };
                let _ = writeln!(
                    x,
                    r#"                  <ssv:Parameter name="{}">{typed}</ssv:Parameter>"#,
                    esc(var)
                );
            }
            let _ = writeln!(x, "                </ssv:Parameters>");
            let _ = writeln!(x, "              </ssv:ParameterSet>");
            let _ = writeln!(x, "            </ssd:ParameterValues>");
            let _ = writeln!(x, "          </ssd:ParameterBinding>");
            let _ = writeln!(x, "        </ssd:ParameterBindings>");
        }
        let _ = writeln!(x, "      </ssd:Component>");
    }
    let _ = writeln!(x, "    </ssd:Elements>");
    if !exp.connections.is_empty() {
        let _ = writeln!(x, "    <ssd:Connections>");
        for c in &exp.connections {
            let (a, av) = split(&c.from).ok_or_else(|| anyhow!("bad reference {}", c.from))?;
            let (b, bv) = split(&c.to).ok_or_else(|| anyhow!("bad reference {}", c.to))?;
            let _ = writeln!(
                x,
                r#"      <ssd:Connection startElement="{}" startConnector="{}" endElement="{}" endConnector="{}"/>"#,
                esc(a),
                esc(av),
                esc(b),
                esc(bv)
            );
        }
        let _ = writeln!(x, "    </ssd:Connections>");
    }
    let _ = writeln!(x, "  </ssd:System>");
    if !units.is_empty() {
        let _ = writeln!(x, "  <ssd:Units>");
        for (name, base) in &units {
            let attrs: String = base
                .iter()
                .map(|(k, v)| format!(r#" {k}="{}""#, esc(v)))
                .collect();
            let _ = writeln!(
                x,
                r#"    <ssc:Unit name="{}"><ssc:BaseUnit{attrs}/></ssc:Unit>"#,
                esc(name)
            );
        }
        let _ = writeln!(x, "  </ssd:Units>");
    }
    let algorithm = match exp.algorithm {
        Algorithm::Jacobi => "jacobi",
        Algorithm::GaussSeidel => "gauss-seidel",
    };
    let _ = writeln!(
        x,
        r#"  <ssd:DefaultExperiment startTime="{}" stopTime="{}">"#,
        num(exp.start),
        num(exp.stop)
    );
    let _ = writeln!(x, "    <ssd:Annotations>");
    let _ = writeln!(
        x,
        r#"      <ssc:Annotation type="{ANNOTATION_TYPE}"><hill:Experiment xmlns:hill="urn:hill-cosim:experiment" source="{}" point="{index}" case="{}" stepSize="{}" algorithm="{algorithm}" order="{}" parameterSet="{PARAMETER_SET}"/></ssc:Annotation>"#,
        esc(&loaded.path.display().to_string()),
        esc(&point_name),
        num(exp.step),
        esc(&prep.order.join(" "))
    );
    let _ = writeln!(x, "    </ssd:Annotations>");
    let _ = writeln!(x, "  </ssd:DefaultExperiment>");
    let _ = writeln!(x, "</ssd:SystemStructureDescription>");
    Ok(Package {
        ssd: x,
        resources,
        point_name,
    })
}

impl Package {
    /// The `.ssp` archive: `SystemStructure.ssd` (deflated) and `resources/*.fmu` (stored: they
    /// are zips already).
    pub fn to_zip(&self) -> Result<Vec<u8>> {
        let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
        let deflated = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated);
        let stored = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Stored);
        zip.start_file("SystemStructure.ssd", deflated)?;
        zip.write_all(self.ssd.as_bytes())?;
        for (entry, path) in &self.resources {
            let bytes =
                std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
            zip.start_file(format!("resources/{entry}"), stored)?;
            zip.write_all(&bytes)?;
        }
        Ok(zip.finish()?.into_inner())
    }
}

/// `hill ssp`: export point `index` of the experiment file `file` to `out` (written atomically).
pub fn export(file: &Path, index: usize, fmu_dir: &Path, out: &Path) -> Result<Package> {
    let loaded = Loaded::from_file(file)?;
    let pkg = package(loaded, index, fmu_dir)?;
    let bytes = pkg.to_zip()?;
    let dir = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = out
        .file_name()
        .ok_or_else(|| anyhow!("--out {} names no file", out.display()))?
        .to_string_lossy()
        .to_string();
    write_atomic(dir, &name, &bytes)?;
    Ok(pkg)
}
