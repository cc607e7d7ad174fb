//! The test of every model's analytic partial derivatives ([`fmi_export::FmuModel::partials`])
//! against central finite differences of its own evaluation, and of its declared non-zero
//! pattern ([`fmi_export::FmuModel::PARTIALS`]) against the measured one.

use fmi_export::{FmuModel, Kind, Log, ModelError, NullLog, Values};

/// The Real value of the variable `name` in `v`.
pub fn real_value<M: FmuModel>(v: &Values, name: &str) -> f64 {
    M::VARIABLES
        .iter()
        .find(|d| d.name == name && matches!(d.kind, Kind::Real { .. }))
        .map_or(f64::NAN, |d| v.real[d.index as usize])
}

/// The index in `v.real` of the Real variable `name`.
fn real_index<M: FmuModel>(name: &str) -> usize {
    M::VARIABLES
        .iter()
        .find(|d| d.name == name)
        .map(|d| d.index as usize)
        .unwrap_or_else(|| panic!("{name}"))
}

/// The derivative of `f` (a function of the known's offset from its base value) by central
/// differences with steps `h` and `h`/2, Richardson-extrapolated (error O(h^4), roundoff about
/// eps |y| / h), per component of its result.
fn central(
    f: impl Fn(f64) -> Result<Vec<f64>, ModelError>,
    h: f64,
) -> Result<Vec<f64>, ModelError> {
    let (plus, minus) = (f(h)?, f(-h)?);
    let (plus2, minus2) = (f(h / 2.0)?, f(-h / 2.0)?);
    Ok((0..plus.len())
        .map(|i| {
            let d1 = (plus[i] - minus[i]) / (2.0 * h);
            let d2 = (plus2[i] - minus2[i]) / h;
            (4.0 * d2 - d1) / 3.0
        })
        .collect())
}

/// What one point's check measured: the largest relative deviation of the analytic partials
/// from central differences, and the non-zero pattern (rows by columns).
pub struct Measured {
    pub max_rel: f64,
    pub nonzero: Vec<Vec<bool>>,
}

/// At the Model Exchange state `x` and the values `v` (an initialized model `m`): the Jacobian
/// against central differences (steps 1e-4 and 5e-5 of max(|known|, 1e-3), extrapolated), every entry within
/// `tol` relative (of max(|fd|, |an|, `abs_floor`)). Panics with the entry otherwise. A
/// parameter among the knowns is moved in a model initialized anew from the moved values, which
/// is then set to the same states `x`: its column is the partial at fixed states and inputs.
pub fn check_me<M: FmuModel>(
    m: &M,
    v: &Values,
    x: &[f64],
    tol: f64,
    abs_floor: f64,
    context: &str,
) -> Result<Measured, ModelError> {
    let spec = M::PARTIALS.ok_or_else(|| ModelError::Error("no partials".into()))?;
    let states = M::MODEL_EXCHANGE.map_or(&[][..], |s| s.states);
    let eval = |x: &[f64], v: &Values, fresh: bool| -> Result<Vec<f64>, ModelError> {
        let (mut mm, mut w) = (m.clone(), v.clone());
        if fresh {
            mm = M::new();
            mm.initialize(&mut w, 0.0, &mut NullLog)?;
        }
        mm.me_set_states(x)?;
        mm.me_evaluate(&mut w, 0.0, &mut NullLog as &mut dyn Log)?;
        Ok(spec
            .unknowns
            .iter()
            .map(|(n, _)| real_value::<M>(&w, n))
            .collect())
    };
    let (mut mm, mut w) = (m.clone(), v.clone());
    mm.me_set_states(x)?;
    mm.me_evaluate(&mut w, 0.0, &mut NullLog)?;
    let nk = spec.knowns.len();
    let mut jac = vec![0.0; spec.unknowns.len() * nk];
    mm.partials(&w, 0.0, true, &mut jac)?;
    let mut max_rel = 0.0_f64;
    let mut nonzero = vec![vec![false; nk]; spec.unknowns.len()];
    for (k, known) in spec.knowns.iter().enumerate() {
        let state = states.iter().position(|s| s.state == *known);
        let parameter = M::VARIABLES
            .iter()
            .any(|d| d.name == *known && d.causality == fmi_export::Causality::Parameter);
        let base = match state {
            Some(i) => x[i],
            None => w.real[real_index::<M>(known)],
        };
        let h = 1e-4 * base.abs().max(1e-3);
        let shifted = |d: f64| {
            let mut xs = x.to_vec();
            let mut ws = w.clone();
            match state {
                Some(i) => xs[i] = base + d,
                None => ws.real[real_index::<M>(known)] = base + d,
            }
            eval(&xs, &ws, parameter)
        };
        let fds = central(shifted, h)?;
        for (i, ((name, _), &fd)) in spec.unknowns.iter().zip(&fds).enumerate() {
            let an = jac[i * nk + k];
            let scale = fd.abs().max(an.abs()).max(abs_floor);
            let rel = (fd - an).abs() / scale;
            assert!(
                rel <= tol,
                "{context}: d {name} / d {known}: analytic {an}, central difference {fd} (rel {rel:e})"
            );
            max_rel = max_rel.max(rel);
            nonzero[i][k] = an != 0.0;
        }
    }
    Ok(Measured { max_rel, nonzero })
}

/// The declared pattern of `M` as rows of booleans.
pub fn declared<M: FmuModel>() -> Vec<Vec<bool>> {
    let Some(spec) = M::PARTIALS else {
        return Vec::new();
    };
    spec.unknowns
        .iter()
        .map(|(_, deps)| spec.knowns.iter().map(|k| deps.contains(k)).collect())
        .collect()
}

/// The union of the measured patterns equals the declared one (an entry outside the pattern
/// is never non-zero, and each declared one is non-zero at some point).
pub fn assert_pattern<M: FmuModel>(measured: &[Measured]) {
    let Some(spec) = M::PARTIALS else {
        return;
    };
    let decl = declared::<M>();
    for (i, (name, _)) in spec.unknowns.iter().enumerate() {
        for (k, known) in spec.knowns.iter().enumerate() {
            let any = measured.iter().any(|m| m.nonzero[i][k]);
            assert_eq!(
                any,
                decl[i][k],
                "{}: d {name} / d {known}: measured non-zero {any}, declared {}",
                M::MODEL_IDENTIFIER,
                decl[i][k]
            );
        }
    }
}

/// Initialization Mode ([`FmuModel::INITIAL_PARTIALS`]): for the values `v` (inputs and
/// parameters as set before the initialization), the Jacobian of a model initialized from them
/// against central differences between models initialized anew with the known moved (steps 1e-4
/// and 5e-5 of max(|known|, 1e-3), extrapolated) and evaluated as Model Exchange at the start,
/// every entry within `tol` relative (of max(|fd|, |an|, `abs_floor`)); an entry outside the
/// declared pattern is never non-zero. Panics with the entry otherwise; returns the largest
/// deviation.
pub fn check_initial<M: FmuModel>(
    v: &Values,
    tol: f64,
    abs_floor: f64,
    context: &str,
) -> Result<f64, ModelError> {
    let spec =
        M::INITIAL_PARTIALS.ok_or_else(|| ModelError::Error("no initial partials".into()))?;
    let initialized = |w: &mut Values| -> Result<M, ModelError> {
        let mut m = M::new();
        m.initialize(w, 0.0, &mut NullLog)?;
        m.me_evaluate(w, 0.0, &mut NullLog)?;
        Ok(m)
    };
    let mut w = v.clone();
    let m = initialized(&mut w)?;
    let nk = spec.knowns.len();
    let mut jac = vec![0.0; spec.unknowns.len() * nk];
    m.initial_partials(&w, 0.0, &mut jac)?;
    let mut max_rel = 0.0_f64;
    for (k, known) in spec.knowns.iter().enumerate() {
        let base = v.real[real_index::<M>(known)];
        let h = 1e-4 * base.abs().max(1e-3);
        let at = |d: f64| -> Result<Vec<f64>, ModelError> {
            let mut w = v.clone();
            w.real[real_index::<M>(known)] = base + d;
            initialized(&mut w)?;
            Ok(spec
                .unknowns
                .iter()
                .map(|(n, _)| real_value::<M>(&w, n))
                .collect())
        };
        let fds = central(at, h)?;
        for (r, ((name, deps), &fd)) in spec.unknowns.iter().zip(&fds).enumerate() {
            let an = jac[r * nk + k];
            let rel = (fd - an).abs() / fd.abs().max(an.abs()).max(abs_floor);
            assert!(
                rel <= tol,
                "{context}: initial d {name} / d {known}: analytic {an}, central difference {fd} (rel {rel:e})"
            );
            assert!(
                an == 0.0 || deps.contains(known),
                "{context}: initial d {name} / d {known} = {an} is outside the declared pattern"
            );
            max_rel = max_rel.max(rel);
        }
    }
    Ok(max_rel)
}
