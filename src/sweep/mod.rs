//! Parallel parameter sweeps (E6): every point of an experiment file (cases x the cartesian
//! product of its `sweep`, in the order of [`Prepared::points`]) is one co-simulation, run on
//! `threads` worker threads, each with its own [`Prepared`] (its own FMU instances).
//!
//! Each finished point is appended at once as one line of a CSV results file, keyed by the point
//! index, so an interrupted sweep restarted on the same file skips the points already there
//! (resume). Columns: `index`, `case`, one per sweep variable, `status`, `t_end`,
//! `peak_abs_<metric>`, then the measures of [`crate::outcome`] ([`MEASURE_COLUMNS`]):
//! `peak_late`, `residual_early`, `residual_late`, `steady_amplitude`, `steady_phase`,
//! `time_within_limit`, and `error`:
//!
//! - `status`: the stance outcome of [`crate::outcome`] (the one definition): `upright`,
//!   `swaying` or `growing` (the run reached the stop time), `toppled` (an FMU ended the run with
//!   fmi2Discard + fmi2Terminated, or with FMI 3.0 terminateSimulation, e.g. the pendulum
//!   passing its topple angle; `t_end` is when), `failed` (the run returned an error, e.g. a bad
//!   parameter refused by an FMU, or an FMU discarded a step without terminating, or the run is
//!   too short to classify; `error` says why). A failed point does not stop the sweep. The
//!   forcing is the point's `pendulum.perturbation`; the metric must be beta (rad).
//! - `t_end`: the time upright (the stop time, or when the run ended); `peak_abs_<metric>`:
//!   max |metric| over the run; `peak_late`: over the late window; `residual_*`: the peaks of
//!   |metric(t) - metric(t - T)| over the two windows; `steady_*`: the steady sway under the
//!   sines (rad; NaN otherwise); `time_within_limit`: the first time |metric| exceeded the sway
//!   limit (else `t_end`).
//!
//! Resuming recomputes the status of every upright / swaying / growing line from its columns
//! ([`crate::outcome::decide`]) and rewrites the file when one changed. A file of an older
//! format (the `upright` / `toppled` / `failed` files without drift columns, or the `settled` /
//! `growing` files with the `drift_*` columns) is converted: its toppled and failed lines are
//! kept (their measures NaN), its other points are run again (the measures need the trace).
//!
//! A copy of the experiment file is kept as `<out>.experiment.json`; resuming with a changed file
//! (e.g. another stop time) is refused. The Dask sweep of `scripts/sweep.py` writes the same file
//! format, so either can resume the other.

use crate::master::experiment::split;
use crate::master::{Loaded, Prepared, RunResult, Value};
use anyhow::{anyhow, bail, Context, Result};
use std::collections::{BTreeMap, HashSet};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Instant;

pub use crate::outcome::Status;
use crate::outcome::{self, Forcing, Measures};

/// Options of [`run`].
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// Worker threads (0: all available cores).
    pub threads: usize,
    /// Recorded variable whose peak |value| is reported (default: the first recorded variable).
    pub metric: Option<String>,
    /// Run only these point indices (default: all).
    pub only: Option<Vec<usize>>,
    /// Recompute points recorded as failed (their new line supersedes the old one).
    pub retry_failed: bool,
}

/// The outcome of one point.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub index: usize,
    pub case: String,
    /// The values of the sweep variables at this point (in sorted variable order).
    pub values: Vec<Value>,
    pub status: Status,
    pub t_end: f64,
    pub peak_abs: f64,
    /// [`MEASURE_COLUMNS`] in order.
    pub measures: [f64; 6],
    pub error: String,
}

/// The CSV columns of the measures, after `peak_abs_<metric>` (module doc).
pub const MEASURE_COLUMNS: [&str; 6] = [
    "peak_late",
    "residual_early",
    "residual_late",
    "steady_amplitude",
    "steady_phase",
    "time_within_limit",
];

/// No measures (a failed or toppled run of an older file).
pub const NO_MEASURES: [f64; 6] = [f64::NAN; 6];

/// The measure columns of `m` (module doc).
pub fn measure_cells(m: &Measures) -> [f64; 6] {
    let (a, p) = m
        .steady
        .map_or((f64::NAN, f64::NAN), |s| (s.amplitude, s.phase));
    [m.late_peak, m.early, m.late, a, p, m.time_within_limit]
}

/// Summary of a sweep run.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    pub total: usize,
    /// Points found done in the results file and skipped.
    pub skipped: usize,
    /// Points computed by this run.
    pub computed: usize,
    pub failed: usize,
    pub seconds: f64,
    pub threads: usize,
}

fn value_text(v: &Value) -> String {
    match v {
        Value::Bool(b) => b.to_string(),
        Value::Number(x) => format!("{x}"),
    }
}

/// CSV field: quoted when it contains a separator, quote or line break.
fn quote(s: &str) -> String {
    let s = s.replace(['\n', '\r'], " ");
    if s.contains([',', '"']) || s.starts_with(' ') || s.ends_with(' ') || s.is_empty() {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s
    }
}

/// Split one CSV line (RFC 4180 quoting, no embedded line breaks).
pub fn parse_csv_line(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        if quoted {
            if c == '"' {
                if chars.peek() == Some(&'"') {
                    cur.push('"');
                    chars.next();
                } else {
                    quoted = false;
                }
            } else {
                cur.push(c);
            }
        } else if c == '"' {
            quoted = true;
        } else if c == ',' {
            out.push(std::mem::take(&mut cur));
        } else {
            cur.push(c);
        }
    }
    out.push(cur);
    out
}

/// The header of the results file of an experiment.
pub fn header(sweep_vars: &[String], metric: &str) -> Vec<String> {
    let mut h = vec!["index".to_string(), "case".to_string()];
    h.extend(sweep_vars.iter().cloned());
    h.extend([
        "status".to_string(),
        "t_end".to_string(),
        format!("peak_abs_{metric}"),
    ]);
    h.extend(MEASURE_COLUMNS.iter().map(|c| c.to_string()));
    h.extend(["error".to_string()]);
    h
}

/// The drift columns of the `settled` / `growing` files.
const DRIFT_COLUMNS: [&str; 4] = [
    "drift_1s_early",
    "drift_1s_late",
    "drift_10s_early",
    "drift_10s_late",
];

/// The headers of the older results files (no measure columns; with and without the drift
/// columns), converted on resume.
fn legacy_headers(sweep_vars: &[String], metric: &str) -> [Vec<String>; 2] {
    let base: Vec<String> = header(sweep_vars, metric)
        .into_iter()
        .filter(|h| !MEASURE_COLUMNS.contains(&h.as_str()))
        .collect();
    let mut drift = base.clone();
    let at = drift.len() - 1;
    drift.splice(at..at, DRIFT_COLUMNS.iter().map(|c| c.to_string()));
    [base, drift]
}

fn header_line(h: &[String]) -> String {
    h.iter().map(|c| quote(c)).collect::<Vec<_>>().join(",")
}

impl Outcome {
    pub fn csv_line(&self) -> String {
        let mut cells = vec![self.index.to_string(), quote(&self.case)];
        cells.extend(self.values.iter().map(value_text));
        cells.push(self.status.as_str().to_string());
        cells.push(format!("{}", self.t_end));
        cells.push(format!("{}", self.peak_abs));
        cells.extend(self.measures.iter().map(|x| format!("{x}")));
        cells.push(quote(&self.error));
        cells.join(",") + "\n"
    }
}

/// Classify one run ([`crate::outcome::classify`]): (status, t_end, peak |metric|, measures,
/// error).
pub fn classify(
    r: &RunResult,
    metric_col: usize,
    (start, stop, step): (f64, f64, f64),
    forcing: &Forcing,
) -> (Status, f64, f64, [f64; 6], String) {
    let values: Vec<f64> = r.rows.iter().map(|row| row[metric_col]).collect();
    let (end, t_end, error) = match &r.ended_early {
        None => (outcome::End::Reached, stop, String::new()),
        Some((t, why)) if crate::master::ended_by_termination(why) => {
            (outcome::End::Toppled(*t), *t, String::new())
        }
        Some((t, why)) => (outcome::End::Failed, *t, why.clone()),
    };
    let trace = outcome::Trace {
        start,
        step,
        beta: &values,
        end,
    };
    let m = outcome::classify(&trace, forcing);
    let error = if m.status == Status::Failed && error.is_empty() {
        format!(
            "the run of {} samples is too short to classify (or not finite)",
            values.len()
        )
    } else {
        error
    };
    (m.status, t_end, m.peak, measure_cells(&m), error)
}

/// The forcing of a point: its `pendulum.perturbation` (none when not set).
pub fn forcing_of(set: &BTreeMap<String, Value>) -> Forcing {
    match set.get("pendulum.perturbation") {
        Some(Value::Number(x)) => Forcing::from_code(*x),
        _ => Forcing::from_code(0.0),
    }
}

/// The sweep variables (sorted, as [`Prepared::points`] nests them).
pub fn sweep_vars(loaded: &Loaded) -> Vec<String> {
    loaded.exp.sweep.keys().cloned().collect()
}

fn metric_of(loaded: &Loaded, opt: &Option<String>) -> Result<(String, usize)> {
    let rec = &loaded.exp.record;
    let m = match opt {
        Some(m) => m.clone(),
        None => rec.first().cloned().ok_or_else(|| {
            anyhow!(
                "{}: a sweep needs a recorded variable (\"record\")",
                loaded.path.display()
            )
        })?,
    };
    let j = rec
        .iter()
        .position(|r| *r == m)
        .ok_or_else(|| anyhow!("metric \"{m}\" is not in \"record\""))?;
    if split(&m).is_none() {
        bail!("metric \"{m}\" is not instance.variable");
    }
    Ok((m, j))
}

thread_local! {
    static LOG: std::cell::RefCell<Vec<String>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Note a message an FMU logged on this thread (the CLI's logger calls this), so that a failed
/// point's error can quote what the FMU said.
pub fn capture_log(msg: &str) {
    LOG.with(|l| {
        let mut l = l.borrow_mut();
        if l.len() < 8 {
            l.push(msg.to_string());
        }
    });
}

/// Test hook (the interrupt tests of `tests/python/test_e6_sweep.py`): with the environment
/// variable `HILL_SWEEP_GATE=<path>`, a point whose index is at least `HILL_SWEEP_GATE_FROM`
/// waits until the file `<path>` exists, and creates `<path>.waiting` when it starts waiting.
fn wait_for_gate(index: usize) {
    let Some(gate) = std::env::var_os("HILL_SWEEP_GATE").map(PathBuf::from) else {
        return;
    };
    let from: usize = std::env::var("HILL_SWEEP_GATE_FROM")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    if index < from || gate.exists() {
        return;
    }
    let mut mark = gate.clone().into_os_string();
    mark.push(".waiting");
    let _ = std::fs::write(&mark, b"");
    while !gate.exists() {
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
}

/// Run one point (never fails: an error becomes a `failed` outcome).
fn run_point(
    prep: &mut Prepared,
    index: usize,
    case: &str,
    set: &BTreeMap<String, Value>,
    vars: &[String],
    metric_col: usize,
) -> Outcome {
    let values = vars
        .iter()
        .map(|v| set.get(v).cloned().unwrap_or(Value::Number(f64::NAN)))
        .collect();
    let (start, stop, step) = (
        prep.loaded.exp.start,
        prep.loaded.exp.stop,
        prep.loaded.exp.step,
    );
    wait_for_gate(index);
    LOG.with(|l| l.borrow_mut().clear());
    let (status, t_end, peak_abs, measures, error) = match prep.run(set) {
        Ok(r) => classify(&r, metric_col, (start, stop, step), &forcing_of(set)),
        Err(e) => {
            let log = LOG.with(|l| l.borrow().join("; "));
            let log = if log.is_empty() {
                String::new()
            } else {
                format!(" [FMU log: {log}]")
            };
            (
                Status::Failed,
                f64::NAN,
                f64::NAN,
                NO_MEASURES,
                format!("{e:#}{log}"),
            )
        }
    };
    Outcome {
        index,
        case: case.to_string(),
        values,
        status,
        t_end,
        peak_abs,
        measures,
        error,
    }
}

/// Read the points already done from a results file (and cut a truncated last line). Returns the
/// done indices; checks that the file belongs to this sweep. Recomputes the status of every line
/// from its columns, and converts a file of an older format (module doc); the file is rewritten
/// (atomically) when a line changed.
fn read_done(
    path: &Path,
    head: &[String],
    legacy: &[Vec<String>; 2],
    points: &[(String, BTreeMap<String, Value>)],
    vars: &[String],
    retry_failed: bool,
) -> Result<HashSet<usize>> {
    let mut done = HashSet::new();
    let Ok(mut f) = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open(path)
    else {
        return Ok(done);
    };
    let mut text = String::new();
    f.read_to_string(&mut text)
        .with_context(|| format!("reading {}", path.display()))?;
    if text.is_empty() {
        return Ok(done);
    }
    // A line without its newline is from an interrupted write: drop it.
    let keep = text.rfind('\n').map_or(0, |p| p + 1);
    if keep < text.len() {
        f.set_len(keep as u64)?;
        f.seek(SeekFrom::End(0))?;
        text.truncate(keep);
    }
    drop(f);
    let head_line = header_line(head);
    let mut lines = text.lines();
    // The width of an older format's lines, or None for the current one.
    let legacy_width = match lines.next() {
        Some(h) if h == head_line => None,
        Some(h) => match legacy.iter().find(|l| header_line(l) == h) {
            Some(l) => Some(l.len()),
            None => bail!("{} has the header\n  {h}\nnot the one of this sweep\n  {head_line}\n(another sweep's results? use another --out)", path.display()),
        },
        None => return Ok(done),
    };
    let mut rewritten = format!("{head_line}\n");
    let mut changed = legacy_width.is_some();
    let s_col = 2 + vars.len();
    for (ln, line) in lines.enumerate() {
        let mut cells = parse_csv_line(line);
        let bad = || {
            anyhow!(
                "{}:{}: not a results line of this sweep: {line}",
                path.display(),
                ln + 2
            )
        };
        let k: usize = cells.first().and_then(|c| c.parse().ok()).ok_or_else(bad)?;
        let (case, set) = points.get(k).ok_or_else(bad)?;
        if cells.len() != legacy_width.unwrap_or(head.len()) || cells[1] != *case {
            return Err(bad());
        }
        for (j, v) in vars.iter().enumerate() {
            let want = set.get(v).map(value_text).unwrap_or_default();
            if cells[2 + j] != want {
                bail!("{}:{}: point {k} has {v} = {} in the file but {want} in the experiment (another sweep's results?)", path.display(), ln + 2, cells[2 + j]);
            }
        }
        if legacy_width.is_some() {
            if !matches!(cells[s_col].as_str(), "toppled" | "failed") {
                // upright, settled or growing of the older test: the point runs again.
                if !["upright", "settled", "growing"].contains(&cells[s_col].as_str()) {
                    return Err(bad());
                }
                done.remove(&k);
                continue;
            }
            let nan = format!("{}", f64::NAN);
            let error = cells.pop().unwrap_or_default();
            cells.truncate(s_col + 3);
            cells.extend(NO_MEASURES.iter().map(|_| nan.clone()));
            cells.push(error);
        } else {
            let stored = Status::parse(&cells[s_col]).ok_or_else(bad)?;
            if matches!(stored, Status::Upright | Status::Swaying | Status::Growing) {
                let num = |j: usize| cells[s_col + 3 + j].parse::<f64>().map_err(|_| bad());
                let now = outcome::decide(num(1)?, num(2)?, num(0)?);
                if now != stored {
                    cells[s_col] = now.as_str().to_string();
                    changed = true;
                }
            }
        }
        rewritten.push_str(&header_line(&cells));
        rewritten.push('\n');
        if cells[s_col] == "failed" && retry_failed {
            done.remove(&k);
        } else {
            done.insert(k);
        }
    }
    if changed {
        let dir = path.parent().unwrap_or(Path::new("."));
        let dir = if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        };
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        crate::output::write_atomic(dir, &name, rewritten.as_bytes())?;
    }
    Ok(done)
}

/// The copy of the experiment file kept beside a results file: `<out>.experiment.json`.
pub fn experiment_copy(out: &Path) -> PathBuf {
    let mut name = out
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(".experiment.json");
    out.with_file_name(name)
}

/// A results file belongs to one experiment: the first run keeps a copy of the file beside it, a
/// resume with a file of other content (e.g. another stop time) is refused.
fn check_experiment_copy(out: &Path, loaded: &Loaded) -> Result<()> {
    let copy = experiment_copy(out);
    let current: serde_json::Value = serde_json::from_str(&loaded.text)?;
    match std::fs::read_to_string(&copy) {
        Ok(text) => {
            let stored: serde_json::Value = serde_json::from_str(&text)
                .with_context(|| format!("reading {}", copy.display()))?;
            if stored != current {
                bail!(
                    "{} was computed from another experiment: {} differs from {} (another sweep's results? use another --out)",
                    out.display(),
                    copy.display(),
                    loaded.path.display()
                );
            }
            Ok(())
        }
        Err(_) => {
            let dir = copy.parent().unwrap_or(Path::new("."));
            let name = copy
                .file_name()
                .map(|n| n.to_string_lossy().to_string())
                .unwrap_or_default();
            crate::output::write_atomic(dir, &name, loaded.text.as_bytes())?;
            Ok(())
        }
    }
}

/// Run the sweep of `file` into the results file `out` (appending; resuming what is there).
/// `progress(done, total)` is called after each point.
pub fn run(
    file: &Path,
    fmu_dir: &Path,
    out: &Path,
    opts: &Options,
    progress: &dyn Fn(usize, usize),
) -> Result<Summary> {
    let start = Instant::now();
    let loaded = Loaded::from_file(file)?;
    let vars = sweep_vars(&loaded);
    let (metric, metric_col) = metric_of(&loaded, &opts.metric)?;
    let (head, legacy) = (header(&vars, &metric), legacy_headers(&vars, &metric));
    let head_line = header_line(&head);
    // Resolve once in this thread: all file errors are reported before any work starts.
    let points = Prepared::new(loaded.clone(), fmu_dir)?.points();
    let wanted: Vec<usize> = match &opts.only {
        Some(v) => {
            if let Some(k) = v.iter().find(|&&k| k >= points.len()) {
                bail!(
                    "point index {k} out of range (the sweep has {} points)",
                    points.len()
                );
            }
            v.clone()
        }
        None => (0..points.len()).collect(),
    };
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    check_experiment_copy(out, &loaded)?;
    let done = read_done(out, &head, &legacy, &points, &vars, opts.retry_failed)?;
    let todo: Vec<usize> = wanted
        .iter()
        .copied()
        .filter(|k| !done.contains(k))
        .collect();
    let skipped = wanted.len() - todo.len();
    let mut file_out = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(out)
        .with_context(|| format!("opening {}", out.display()))?;
    if file_out.metadata()?.len() == 0 {
        file_out.write_all(format!("{head_line}\n").as_bytes())?;
    }
    let threads = if opts.threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        opts.threads
    }
    .min(todo.len().max(1));
    let next = AtomicUsize::new(0);
    let (tx, rx) = mpsc::channel::<Result<Outcome>>();
    let mut computed = 0;
    let mut failed = 0;
    std::thread::scope(|s| -> Result<()> {
        for _ in 0..threads {
            let tx = tx.clone();
            let (loaded, next, todo, points, vars) = (loaded.clone(), &next, &todo, &points, &vars);
            s.spawn(move || {
                let mut prep = match Prepared::new(loaded, fmu_dir) {
                    Ok(p) => p,
                    Err(e) => {
                        let _ = tx.send(Err(e));
                        return;
                    }
                };
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&k) = todo.get(i) else { break };
                    let (case, set) = &points[k];
                    if tx
                        .send(Ok(run_point(&mut prep, k, case, set, vars, metric_col)))
                        .is_err()
                    {
                        break;
                    }
                }
            });
        }
        drop(tx);
        for msg in rx {
            let o = msg?;
            file_out.write_all(o.csv_line().as_bytes())?;
            file_out.flush()?;
            computed += 1;
            if o.status == Status::Failed {
                failed += 1;
            }
            progress(skipped + computed, wanted.len());
        }
        Ok(())
    })?;
    file_out.sync_all()?;
    Ok(Summary {
        total: wanted.len(),
        skipped,
        computed,
        failed,
        seconds: start.elapsed().as_secs_f64(),
        threads,
    })
}

/// The header and the rows (cells by point index) of a results file.
pub type Results = (Vec<String>, BTreeMap<usize, Vec<String>>);

/// Read a results file: the last line of each index wins.
pub fn read_results(path: &Path) -> Result<Results> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut lines = text.lines();
    let header = lines.next().map(parse_csv_line).unwrap_or_default();
    let mut rows = BTreeMap::new();
    for line in lines {
        let cells = parse_csv_line(line);
        if let Some(k) = cells.first().and_then(|c| c.parse::<usize>().ok()) {
            rows.insert(k, cells);
        }
    }
    Ok((header, rows))
}

/// Parse point indices like `0-99,200,300-310` (ranges inclusive).
pub fn parse_ranges(s: &str) -> Result<Vec<usize>> {
    let mut out = Vec::new();
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let bad = || anyhow!("bad point range \"{part}\" (expected e.g. 0-99,200)");
        match part.split_once('-') {
            Some((a, b)) => {
                let (a, b): (usize, usize) = (
                    a.trim().parse().map_err(|_| bad())?,
                    b.trim().parse().map_err(|_| bad())?,
                );
                if b < a {
                    return Err(bad());
                }
                out.extend(a..=b);
            }
            None => out.push(part.parse().map_err(|_| bad())?),
        }
    }
    Ok(out)
}

/// Default results file of a sweep: `<out>/<name>.csv`.
pub fn default_out(file: &Path, out_dir: &Path) -> Result<PathBuf> {
    let l = Loaded::from_file(file)?;
    Ok(out_dir.join(format!("{}.csv", l.exp.name)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_parse() {
        assert_eq!(
            parse_ranges("0-3,7, 9-9").ok(),
            Some(vec![0, 1, 2, 3, 7, 9])
        );
        assert!(parse_ranges("3-1").is_err() && parse_ranges("x").is_err());
    }

    #[test]
    fn csv_quoting_round_trips() {
        for s in ["plain", "a, b", "say \"x\"", " lead", "", "PID | 0.1 Hz"] {
            let line = format!("1,{},z", quote(s));
            assert_eq!(
                parse_csv_line(&line),
                vec!["1".to_string(), s.to_string(), "z".to_string()],
                "{s}"
            );
        }
    }
}
