//! What the modelDescription writers of both versions ([`crate::fmi2::xml`],
//! [`crate::fmi3::xml`]) share: escaping and number formatting, the units, the fingerprint and
//! its per-process cache, the author, copyright and license, the elements both write in the same
//! form, and the problems that make a table unfit for either.

use crate::core::log::Category;
use crate::core::model::FmuModel;
use std::any::TypeId;
use std::fmt::Write;
use std::sync::{Mutex, PoisonError};

/// `s` escaped for XML/HTML text and attribute values (`&`, `<`, `>`, `"`).
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A real number as the XML writes it: shortest round-trip form.
pub fn num(x: f64) -> String {
    let s = format!("{x:?}");
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}

/// The SI base-unit exponents of the units used by the models.
fn base_unit(unit: &str) -> Option<&'static str> {
    Some(match unit {
        "m" => r#"m="1""#,
        "m/s" => r#"m="1" s="-1""#,
        "m/s2" => r#"m="1" s="-2""#,
        "s" => r#"s="1""#,
        "1/s" => r#"s="-1""#,
        "N" => r#"kg="1" m="1" s="-2""#,
        "N/m" => r#"kg="1" s="-2""#,
        "N.s/m" => r#"kg="1" s="-1""#,
        "N.m" => r#"kg="1" m="2" s="-2""#,
        "N.m/rad" => r#"kg="1" m="2" s="-2" rad="-1""#,
        "kg" => r#"kg="1""#,
        "kg.m2" => r#"kg="1" m="2""#,
        "rad" => r#"rad="1""#,
        "rad/s" => r#"rad="1" s="-1""#,
        "rad/s2" => r#"rad="1" s="-2""#,
        "rad.s" => r#"rad="1" s="1""#,
        "mol/l" => r#"mol="1" m="-3" factor="1000""#,
        "l/mol" => r#"mol="-1" m="3" factor="0.001""#,
        "1" => "",
        _ => return None,
    })
}

fn display_unit(name: &str) -> Option<&'static str> {
    Some(match name {
        "deg" => r#"<DisplayUnit name="deg" factor="57.29577951308232"/>"#,
        "deg/s" => r#"<DisplayUnit name="deg/s" factor="57.29577951308232"/>"#,
        "mm" => r#"<DisplayUnit name="mm" factor="1000"/>"#,
        "ms" => r#"<DisplayUnit name="ms" factor="1000"/>"#,
        _ => return None,
    })
}

/// The low 48 bits of the FNV-1a (64 bit) hash of `xml`, as 12 hex digits.
pub fn hash48(xml: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in xml.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{:012x}", h & 0xffff_ffff_ffff)
}

/// The string `make` gives for model `M` and FMI version `version`, computed once per process.
pub fn cached<M: FmuModel>(version: u8, make: impl FnOnce() -> String) -> &'static str {
    type Cache = Vec<((TypeId, u8), &'static str)>;
    static CACHE: Mutex<Cache> = Mutex::new(Vec::new());
    // A panic while the lock is held cannot leave the list inconsistent (push is the only write).
    let cache = CACHE.lock().unwrap_or_else(PoisonError::into_inner);
    let key = (TypeId::of::<M>(), version);
    if let Some(&(_, g)) = cache.iter().find(|(k, _)| *k == key) {
        return g;
    }
    // The lock is released before `make` could need it again (the cache of another version).
    drop(cache);
    let g: &'static str = Box::leak(make().into_boxed_str());
    let mut cache = CACHE.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some(&(_, g)) = cache.iter().find(|(k, _)| *k == key) {
        return g;
    }
    cache.push((key, g));
    g
}

/// Problems that make the table unfit for an XML (unknown units, bad value references, bad
/// dependency declarations).
pub fn problems<M: FmuModel>() -> Vec<String> {
    let mut p = crate::core::vars::check_table(M::VARIABLES);
    p.extend(crate::core::structure::problems::<M>());
    p.extend(crate::core::structure::me_problems::<M>());
    p.extend(crate::core::structure::partials_problems::<M>());
    for d in M::VARIABLES {
        if let Some(u) = d.unit {
            if base_unit(u).is_none() {
                p.push(format!("{}: unit \"{u}\" has no UnitDefinition", d.name));
            }
        }
        if let Some(du) = d.display_unit {
            if display_unit(du).is_none() {
                p.push(format!("{}: display unit \"{du}\" is not known", d.name));
            }
        }
    }
    p
}

/// The `author` of every FMU of the workspace (as in LICENSE-MIT and CITATION.cff).
pub const AUTHOR: &str = "The hill_cosim authors";
/// The `copyright` of every FMU.
pub const COPYRIGHT: &str = "Copyright 2026 The hill_cosim authors";
/// The `license` of every FMU: the SPDX expression of the workspace's Cargo.toml; the texts are
/// in the FMU's documentation/LICENSE.txt.
pub const LICENSE: &str = "MIT OR Apache-2.0";

/// The elements both versions' modelDescriptions have in the same form: UnitDefinitions,
/// LogCategories and DefaultExperiment (indented by two spaces, each line ending in a newline),
/// with `type_definitions` (a complete `<TypeDefinitions>` element or empty) between the
/// UnitDefinitions and the LogCategories, where both versions' schemas place it.
pub fn common_elements<M: FmuModel>(type_definitions: &str) -> String {
    let mut x = String::new();
    let mut units: Vec<(&str, Option<&str>)> = Vec::new();
    for d in M::VARIABLES {
        if let Some(u) = d.unit {
            match units.iter_mut().find(|(n, _)| *n == u) {
                Some(entry) => {
                    if entry.1.is_none() {
                        entry.1 = d.display_unit;
                    }
                }
                None => units.push((u, d.display_unit)),
            }
        }
    }
    units.sort_by(|a, b| a.0.cmp(b.0));
    if !units.is_empty() {
        let _ = writeln!(x, "  <UnitDefinitions>");
        for (u, du) in &units {
            let base = base_unit(u).unwrap_or("");
            let _ = write!(x, r#"    <Unit name="{}"><BaseUnit {}/>"#, esc(u), base);
            if let Some(du) = du.and_then(display_unit) {
                let _ = write!(x, "{du}");
            }
            let _ = writeln!(x, "</Unit>");
        }
        let _ = writeln!(x, "  </UnitDefinitions>");
    }
    x.push_str(type_definitions);

    let _ = writeln!(x, "  <LogCategories>");
    for c in Category::ALL {
        let _ = writeln!(
            x,
            r#"    <Category name="{}" description="{}"/>"#,
            c.name(),
            esc(c.description())
        );
    }
    let _ = writeln!(x, "  </LogCategories>");
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="0" stopTime="{}" stepSize="{}"/>"#,
        num(M::DEFAULT_STOP_TIME),
        num(M::DEFAULT_STEP_SIZE)
    );

    x
}
