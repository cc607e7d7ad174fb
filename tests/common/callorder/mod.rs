//! The one call-order and fuzz runner of the C-ABI conformance tests (tests/conformance_matrix.rs,
//! tests/me_conformance.rs, tests/fmi3_api.rs, tests/fmi3_me.rs; docs/conformance-tests.md).
//!
//! The standard's state tables are data ([`Table`], one file per version and interface:
//! [`fmi2_cs`], [`fmi2_me`], [`fmi3_cs`], [`fmi3_me`]), written out by hand from the standard's
//! text, not derived from fmi_export's masks: rows are functions, columns are states, a cell `-`
//! means "not allowed", any other mark "allowed" (the digits are the standard's footnotes). A test
//! file implements [`Harness`] for its interface (how to reach each state, how to call each
//! function with valid and with random arguments, how to read the state from the outside) and
//! calls the runners:
//!
//! - [`matrix`]: every function of the table in every state (and, where [`Harness::args`] gives
//!   more than one, for every argument variant), on a fresh instance each; the status, the log
//!   and the state afterwards against [`Harness::expect`] (by default: `-` is fmi2Error/fmi3Error
//!   with "<function>: Illegal call sequence" and the state unchanged, any other cell succeeds and
//!   leads to the table's next state);
//! - [`illegal_in_a_row`]: all calls a state does not allow, one after another on one instance:
//!   the state stays;
//! - [`fuzz`]: random calls of the table's functions with the harness's random arguments, each
//!   status and the state after each call against a model of the table's state machine.
//!
//! The file is included by path (`#[path = "common/callorder/mod.rs"] mod callorder;`), also by
//! the `capi_tests` crate that runs the same tests under Wine (tests/capi/Cargo.toml), so it uses
//! only std and the crate's `capi` module (the random numbers, [`crate::capi::Rng`]).
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used, clippy::panic)]

pub mod fmi2_cs;
pub mod fmi2_me;
pub mod fmi3_cs;
pub mod fmi3_me;

use crate::capi::Rng;
use std::fmt::Debug;

/// The statuses of both versions (fmi2Status and fmi3Status have the same values).
pub type Status = i32;
pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;
pub const FATAL: Status = 4;

/// A state table of the standard: which function may be called in which state, and where an
/// allowed call leads.
pub struct Table<S: 'static> {
    /// The standard and section the grid is written from.
    pub source: &'static str,
    /// The columns: each state with its name as the standard (and the layer's messages, "(state
    /// <name>)") spell it.
    pub columns: &'static [(S, &'static str)],
    /// One line per function: its name, then one mark per column.
    pub grid: &'static str,
    /// The standard's state after an allowed, successful call (None: the instance is gone).
    pub next: fn(&str, S) -> Option<S>,
    /// The state after fmi2Error / fmi3Error.
    pub error: S,
}

/// One parsed line of a [`Table`]'s grid.
pub struct Row {
    pub func: &'static str,
    pub cells: Vec<&'static str>,
}

impl<S: Copy + PartialEq + Debug> Table<S> {
    /// The grid's lines as words: the first is the heading (`function`, then one short name per
    /// column), then one line per function.
    fn lines(&self) -> impl Iterator<Item = Vec<&'static str>> + '_ {
        let lines = self
            .grid
            .lines()
            .map(|l| l.split_whitespace().collect::<Vec<_>>());
        lines.filter(|w| !w.is_empty()).inspect(|w| {
            assert_eq!(
                w.len(),
                self.columns.len() + 1,
                "{}: the line of {} has {} marks for {} states",
                self.source,
                w[0],
                w.len() - 1,
                self.columns.len()
            );
        })
    }
    /// The short names of the columns (the grid's heading).
    pub fn heads(&self) -> Vec<&'static str> {
        self.lines().next().unwrap()[1..].to_vec()
    }
    /// The rows of the grid.
    pub fn rows(&self) -> Vec<Row> {
        let rows = self.lines().skip(1).map(|w| Row {
            func: w[0],
            cells: w[1..].to_vec(),
        });
        rows.collect()
    }
    pub fn functions(&self) -> Vec<&'static str> {
        self.rows().iter().map(|r| r.func).collect()
    }
    pub fn states(&self) -> impl Iterator<Item = S> + '_ {
        self.columns.iter().map(|c| c.0)
    }
    /// The first column: the state of a fresh instance.
    pub fn start(&self) -> S {
        self.columns[0].0
    }
    pub fn column(&self, st: S) -> usize {
        self.columns.iter().position(|c| c.0 == st).unwrap()
    }
    pub fn name(&self, st: S) -> &'static str {
        self.columns[self.column(st)].1
    }
    /// The mark of `func` in `st`.
    pub fn cell(&self, func: &str, st: S) -> &'static str {
        let rows = self.rows();
        let row = rows.iter().find(|r| r.func == func);
        row.unwrap_or_else(|| panic!("{}: no row {func}", self.source))
            .cells[self.column(st)]
    }
    /// The state a message "... (state <name>)" names.
    pub fn state_in(&self, text: &str) -> Option<S> {
        let named = |c: &&(S, &str)| text.contains(&format!("state {})", c.1));
        self.columns.iter().find(named).map(|c| c.0)
    }
}

/// What one cell of the matrix must give.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Expect<S> {
    /// Allowed: fmiOK or fmiWarning (`discard_ok`: fmiDiscard too), then state `next`.
    Ok { next: Option<S>, discard_ok: bool },
    /// Not allowed: fmiError with "<function>: Illegal call sequence", the state unchanged.
    Illegal,
    /// Allowed but refused (a bad value, a function the FMU does not provide): fmiError with a
    /// message containing the text and no "Illegal call sequence", then the error state.
    Refused(&'static str),
}

/// One interface of the FMUs under test, as a test file drives it.
pub trait Harness {
    /// The states of the table's columns.
    type State: Copy + PartialEq + Debug + 'static;
    /// A live instance (freed on drop).
    type Inst;
    /// A variant of a row's call (a variable of a causality class, ...); `Default` is the plain
    /// call.
    type Arg: Copy + Debug + Default;
    /// What the fuzz of one instance remembers between calls (the time, FMU states taken).
    type Ctx: Default;

    /// The FMU, for the messages.
    fn id(&self) -> &str;
    fn table(&self) -> &'static Table<Self::State>;
    /// A fresh instance driven into `st`.
    fn reach(&self, st: Self::State) -> Self::Inst;
    /// Call `func` with valid arguments (on `arg` where the row has variants).
    fn call(&self, i: &mut Self::Inst, func: &str, arg: Self::Arg) -> Status;
    /// The state of the instance, told from the outside (None: freed, or no state matches).
    fn probe(&self, i: &Self::Inst) -> Option<Self::State>;
    /// The messages logged since the last call of `log` (status, text).
    fn log(&self, i: &Self::Inst) -> Vec<(Status, String)>;

    /// The variants a row is checked on.
    fn args(&self, _func: &str) -> Vec<Self::Arg> {
        vec![Self::Arg::default()]
    }
    /// The variant in the report.
    fn label(&self, _arg: Self::Arg) -> String {
        String::new()
    }
    /// The expectation for one cell: by default the table's (see the module's comment).
    fn expect(
        &self,
        func: &str,
        cell: &str,
        st: Self::State,
        _arg: Self::Arg,
    ) -> Expect<Self::State> {
        if cell == "-" {
            Expect::Illegal
        } else {
            let next = (self.table().next)(func, st);
            Expect::Ok {
                next,
                discard_ok: false,
            }
        }
    }
    /// A call of `func` with random (also bad) arguments in the tracked state `st`: the status,
    /// and the state it leads to where the table cannot know it (an FMU state restored).
    fn fuzz_call(
        &self,
        i: &mut Self::Inst,
        func: &str,
        _st: Self::State,
        _rng: &mut Rng,
        _ctx: &mut Self::Ctx,
    ) -> (Status, Option<Self::State>) {
        (self.call(i, func, Self::Arg::default()), None)
    }
}

/// Whether the log says that `func` was an illegal call sequence.
pub fn illegal_logged(msgs: &[(Status, String)], func: &str) -> bool {
    let text = format!("{func}: Illegal call sequence");
    msgs.iter().any(|(s, m)| *s == ERROR && m.contains(&text))
}

/// One cell: Ok(the report's mark) or Err(what differs).
fn check_cell<H: Harness>(
    h: &H,
    func: &str,
    cell: &str,
    st: H::State,
    arg: H::Arg,
) -> Result<&'static str, String> {
    let exp = h.expect(func, cell, st, arg);
    let mut i = h.reach(st);
    h.log(&i);
    let status = h.call(&mut i, func, arg);
    let msgs = h.log(&i);
    let after = h.probe(&i);
    let fail = |why: String| {
        Err(format!(
            "{}: {func}{} in {st:?} (table: {cell}): {why}; status {status}, state after \
             {after:?}, log {msgs:?}",
            h.id(),
            h.label(arg)
        ))
    };
    match exp {
        Expect::Illegal => {
            if status != ERROR || !illegal_logged(&msgs, func) {
                return fail("expected an error \"Illegal call sequence\"".into());
            }
            if after != Some(st) {
                return fail("an illegal call changed the state".into());
            }
            Ok("IL")
        }
        Expect::Refused(text) => {
            let named = msgs.iter().any(|(s, m)| *s == ERROR && m.contains(text));
            if status != ERROR || illegal_logged(&msgs, func) || !named {
                return fail(format!("expected an error naming {text:?}"));
            }
            if after != Some(h.table().error) {
                return fail("expected the error state after a refused call".into());
            }
            Ok("rf")
        }
        Expect::Ok { next, discard_ok } => {
            if !(status == OK || status == WARNING || (discard_ok && status == DISCARD)) {
                return fail("expected success".into());
            }
            if after != next {
                return fail(format!("expected state {next:?} afterwards"));
            }
            Ok(if status == DISCARD { "ds" } else { "ok" })
        }
    }
}

/// Every function of the table in every state (and every variant of [`Harness::args`]), each
/// on a fresh instance, for each harness (one per FMU). Prints the grid of each FMU (ok = allowed
/// and succeeded, ds = fmiDiscard allowed, IL = illegal call sequence, rf = refused), panics with
/// every mismatch; returns the number of cells checked.
pub fn matrix<H: Harness>(harnesses: impl IntoIterator<Item = H>) -> usize {
    let (mut cells, mut failures) = (0, Vec::new());
    let mut source = "";
    for h in harnesses {
        let table = h.table();
        source = table.source;
        let mut report = format!("{} ({})\n{:<50}", h.id(), table.source, "");
        for head in table.heads() {
            report.push_str(&format!("{head:>6}"));
        }
        for row in table.rows() {
            for arg in h.args(row.func) {
                report.push_str(&format!(
                    "\n{:<50}",
                    format!("{}{}", row.func, h.label(arg))
                ));
                for (k, st) in table.states().enumerate() {
                    cells += 1;
                    match check_cell(&h, row.func, row.cells[k], st, arg) {
                        Ok(mark) => report.push_str(&format!("{mark:>6}")),
                        Err(e) => {
                            report.push_str(&format!("{:>6}", "FAIL"));
                            failures.push(e);
                        }
                    }
                }
            }
        }
        println!("{report}\n");
    }
    println!("{source}: {cells} cells checked");
    assert!(
        failures.is_empty(),
        "{} of {cells} cells differ from the table ({source}):\n{}",
        failures.len(),
        failures.join("\n")
    );
    cells
}

/// In each state, every call the table does not allow, one after another on the same instance:
/// each is refused as illegal and the state stays. Returns the number of calls made.
pub fn illegal_in_a_row<H: Harness>(h: &H) -> usize {
    let table = h.table();
    let rows = table.rows();
    let mut calls = 0;
    for (k, st) in table.states().enumerate() {
        let mut i = h.reach(st);
        h.log(&i);
        for row in rows.iter().filter(|r| r.cells[k] == "-") {
            let s = h.call(&mut i, row.func, H::Arg::default());
            let msgs = h.log(&i);
            assert!(
                s == ERROR && illegal_logged(&msgs, row.func),
                "{}: {} in {st:?}: status {s}, log {msgs:?}",
                h.id(),
                row.func
            );
            calls += 1;
        }
        assert_eq!(h.probe(&i), Some(st), "{}: after the illegal calls", h.id());
    }
    calls
}

/// How [`fuzz`] runs.
pub struct Fuzz {
    /// Calls per FMU.
    pub calls: usize,
    pub seed: u64,
    /// Relative weights of functions (1 for those not named): fewer resets get deeper runs.
    pub weights: &'static [(&'static str, f64)],
    /// The chance, after each call, of going on with a fresh instance.
    pub fresh: f64,
    /// In the error state: the chance that the next call is this one (fmi2Reset, ...) rather
    /// than a random one.
    pub leave_error: Option<(&'static str, f64)>,
}

impl Fuzz {
    /// `calls` from the environment variable `var`, or `default`.
    pub fn calls_from_env(var: &str, default: usize) -> usize {
        std::env::var(var)
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(default)
    }
}

/// Random calls of the table's functions with [`Harness::fuzz_call`]'s arguments. After each
/// call: the status is one of OK, Warning, Discard, Error (never Fatal), no message is empty or
/// tells of a panic, a call the tracked state does not allow was refused as illegal, and the
/// state [`Harness::probe`] reads is the tracked one (an illegal call keeps it; an allowed one
/// gives the table's next state, or the error state after fmiError). Returns the counts of the
/// statuses OK, Warning, Discard, Error, Fatal.
pub fn fuzz<H: Harness>(h: &H, cfg: &Fuzz) -> [u64; 5] {
    let table = h.table();
    let rows = table.rows();
    let weight = |f: &str| cfg.weights.iter().find(|w| w.0 == f).map_or(1.0, |w| w.1);
    let total: f64 = rows.iter().map(|r| weight(r.func)).sum();
    let mut rng = Rng(cfg.seed);
    let mut i = h.reach(table.start());
    let mut st = table.start();
    let mut ctx = H::Ctx::default();
    let mut counts = [0u64; 5];
    let mut last: Vec<(&str, Status, H::State)> = Vec::new();
    for n in 0..cfg.calls {
        let mut x = rng.range(0.0, total);
        let mut row = rows
            .iter()
            .find(|r| {
                x -= weight(r.func);
                x < 0.0
            })
            .unwrap_or(&rows[rows.len() - 1]);
        if let Some((f, p)) = cfg.leave_error {
            if st == table.error && rng.chance(p) {
                row = rows.iter().find(|r| r.func == f).unwrap();
            }
        }
        let k = table.column(st);
        h.log(&i);
        let (s, to) = h.fuzz_call(&mut i, row.func, st, &mut rng, &mut ctx);
        let msgs = h.log(&i);
        last.push((row.func, s, st));
        if last.len() > 8 {
            last.remove(0);
        }
        let at = format!(
            "{}: call {n} {} in {st:?} (last {last:?})",
            h.id(),
            row.func
        );
        assert!((OK..=ERROR).contains(&s), "{at}: status {s}, log {msgs:?}");
        counts[s as usize] += 1;
        for (ms, m) in &msgs {
            assert!((OK..=FATAL).contains(ms) && !m.is_empty(), "{at}: {m:?}");
            assert!(!m.contains("panic"), "{at}: {m}");
        }
        if row.cells[k] == "-" {
            assert!(
                s == ERROR && illegal_logged(&msgs, row.func),
                "{at}: not refused as illegal: status {s}, log {msgs:?}"
            );
        } else if s == ERROR {
            st = table.error;
        } else {
            let next = to.or_else(|| (table.next)(row.func, st));
            st = next.unwrap_or_else(|| panic!("{at}: no next state"));
        }
        assert_eq!(h.probe(&i), Some(st), "{at}: status {s}, log {msgs:?}");
        if rng.chance(cfg.fresh) {
            i = h.reach(table.start());
            st = table.start();
            ctx = H::Ctx::default();
        }
    }
    println!(
        "{} ({}) fuzz: {} calls, statuses OK/Warning/Discard/Error/Fatal {counts:?}",
        h.id(),
        table.source,
        cfg.calls
    );
    counts
}
