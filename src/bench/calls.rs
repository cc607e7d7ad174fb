//! The get and set calls of the coupled values alone, per FMU, outside a co-simulation.

use super::muscles_file;
use crate::master::Loaded;
use anyhow::{anyhow, Result};
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// The get and set of each instance's coupled values in isolation: one instance per FMU of the E5
/// muscle file with its default start values, after initialization, the calls repeated.
pub(super) fn call_costs(root: &Path, fmu_dir: &Path, reps: usize) -> Result<String> {
    use crate::master::experiment::split;
    use crate::master::fmu::FmuInfo;
    use fmi::fmi2::instance::Common;
    let loaded = Loaded::from_file(&muscles_file(root))?;
    let exp = &loaded.exp;
    let mut md = String::from("The get / set calls alone (one instance per FMU, default start values, after initialization; mean of 20000 calls, minimum of the repeats):\n\n");
    md.push_str("| FMU | coupled inputs | set [ns] | coupled outputs | get [ns] | set then get (with the lazy recompute) [ns] |\n|---|---|---|---|---|---|\n");
    let mut done = Vec::new();
    for (inst, id) in &exp.fmus {
        if done.contains(id) {
            continue;
        }
        done.push(id.clone());
        let info = FmuInfo::open(&loaded.fmu_file(inst, fmu_dir))?;
        let vrs =
            |f: &dyn Fn(&crate::master::experiment::Connection) -> Option<String>| -> Vec<u32> {
                let mut v: Vec<u32> = exp
                    .connections
                    .iter()
                    .filter_map(f)
                    .filter_map(|name| info.vars.get(&name).map(|x| x.vr))
                    .collect();
                v.dedup();
                v
            };
        let ins = vrs(&|c| {
            split(&c.to)
                .filter(|(i, _)| i == inst)
                .map(|(_, v)| v.to_string())
        });
        let outs = vrs(&|c| {
            split(&c.from)
                .filter(|(i, _)| i == inst)
                .map(|(_, v)| v.to_string())
        });
        let import: fmi::fmi2::import::Fmi2Import = fmi::import::from_path(&info.path)
            .map_err(|e| anyhow!("importing {}: {e}", info.path.display()))?;
        let mut fmu = import
            .instantiate_cs("bench", false, false)
            .map_err(|e| anyhow!("instantiating {id}: {e}"))?;
        let fail = |what: &str| anyhow!("{id}: {what} failed");
        fmu.setup_experiment(None, 0.0, None)
            .map_err(|_| fail("setup"))?;
        fmu.enter_initialization_mode()
            .map_err(|_| fail("enter init"))?;
        fmu.exit_initialization_mode()
            .map_err(|_| fail("exit init"))?;
        let mut in_vals = vec![0.0; ins.len()];
        fmu.get_real(&ins, &mut in_vals)
            .map_err(|_| fail("get inputs"))?;
        const N: u32 = 20_000;
        let time_n = |f: &mut dyn FnMut() -> Result<()>| -> Result<f64> {
            let mut best = f64::INFINITY;
            for _ in 0..reps.max(1) {
                let t = Instant::now();
                for _ in 0..N {
                    f()?;
                }
                best = best.min(t.elapsed().as_secs_f64() * 1e9 / f64::from(N));
            }
            Ok(best)
        };
        let mut vals = in_vals.clone();
        let t_set = if ins.is_empty() {
            f64::NAN
        } else {
            time_n(&mut || {
                fmu.set_real(&ins, &vals)
                    .map(|_| ())
                    .map_err(|_| fail("set"))
            })?
        };
        let mut buf = vec![0.0; outs.len()];
        fmu.get_real(&outs, &mut buf).map_err(|_| fail("get"))?;
        let t_get = if outs.is_empty() {
            f64::NAN
        } else {
            time_n(&mut || {
                fmu.get_real(&outs, &mut buf)
                    .map(|_| ())
                    .map_err(|_| fail("get"))
            })?
        };
        let t_both = if ins.is_empty() || outs.is_empty() {
            f64::NAN
        } else {
            time_n(&mut || {
                // Alternate the first input by one ulp so that every set is a change (towards
                // zero, so that an input at the top of its range, such as u = 1, stays in it).
                vals[0] = if vals[0] == in_vals[0] {
                    let bits = in_vals[0].to_bits();
                    f64::from_bits(if in_vals[0] > 0.0 { bits - 1 } else { bits + 1 })
                } else {
                    in_vals[0]
                };
                fmu.set_real(&ins, &vals).map_err(|_| fail("set"))?;
                fmu.get_real(&outs, &mut buf)
                    .map(|_| ())
                    .map_err(|_| fail("get"))
            })?
        };
        let _ = fmu.terminate();
        let f = |x: f64| {
            if x.is_nan() {
                "-".to_string()
            } else {
                format!("{x:.0}")
            }
        };
        let _ = writeln!(
            md,
            "| {id} | {} | {} | {} | {} | {} |",
            ins.len(),
            f(t_set),
            outs.len(),
            f(t_get),
            f(t_both)
        );
    }
    md.push('\n');
    Ok(md)
}
