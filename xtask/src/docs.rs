//! `documentation/index.html` and `documentation/LICENSE.txt` of each FMU: self-contained (no
//! script, stylesheet, image or link outside the file), written from the repository's
//! `docs/models/<id>.md` (the model and its equations), the modelDescription (a table of every
//! variable), the FMI behaviour section of `docs/conventions.md`, an inline SVG of the FMU's
//! default experiment (what `fmpy.simulate_fmu(path)` shows) and the licenses.

use anyhow::{Context, Result};
use fmi_export::xml::esc;
use pulldown_cmark::{html, Event, Parser, Tag, TagEnd};
use std::fmt::Write;
use std::path::Path;

/// Markdown to HTML with every link reduced to its text (the targets are files of the
/// repository, not of the FMU) and images dropped.
fn markdown(md: &str) -> String {
    let events = Parser::new(md).filter(|e| {
        !matches!(
            e,
            Event::Start(Tag::Link { .. })
                | Event::End(TagEnd::Link)
                | Event::Start(Tag::Image { .. })
                | Event::End(TagEnd::Image)
        )
    });
    let mut out = String::new();
    html::push_html(&mut out, events);
    out
}

/// The section of `md` under the heading `## title`, up to the next heading of that level.
fn section(md: &str, title: &str) -> String {
    let mut out = String::new();
    let mut inside = false;
    for line in md.lines() {
        if line.starts_with("## ") {
            inside = line.trim_start_matches("## ").trim() == title;
        }
        if inside {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

/// The description attribute of the modelDescription.
fn description(xml: &str) -> String {
    roxmltree::Document::parse(xml)
        .ok()
        .and_then(|d| {
            d.root_element()
                .attribute("description")
                .map(str::to_string)
        })
        .unwrap_or_default()
}

/// The table of every variable of the modelDescription.
fn variable_table(xml: &str) -> Result<String> {
    let doc = roxmltree::Document::parse(xml).context("parsing the modelDescription")?;
    let mut t = String::from(
        "<table>\n<tr><th>name</th><th>causality</th><th>variability</th><th>type</th>\
         <th>unit</th><th>start</th><th>min</th><th>max</th><th>description</th></tr>\n",
    );
    for sv in doc
        .descendants()
        .filter(|n| n.has_tag_name("ScalarVariable"))
    {
        let Some(ty) = sv.children().find(|n| n.is_element()) else {
            continue;
        };
        let a = |n: roxmltree::Node, k: &str| esc(n.attribute(k).unwrap_or(""));
        let _ = writeln!(
            t,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>\
             <td>{}</td><td>{}</td><td>{}</td></tr>",
            a(sv, "name"),
            a(sv, "causality"),
            a(sv, "variability"),
            ty.tag_name().name(),
            a(ty, "unit"),
            a(ty, "start"),
            a(ty, "min"),
            a(ty, "max"),
            a(sv, "description"),
        );
    }
    t.push_str("</table>\n");
    Ok(t)
}

/// An inline SVG line plot of `series` (name, values) over `t`, each series scaled into its own
/// band (a stacked strip chart), with its range written beside it.
pub fn svg(title: &str, t: &[f64], series: &[(String, Vec<f64>)]) -> String {
    let (w, band, left, top) = (720.0, 90.0, 150.0, 30.0);
    let h = top + band * series.len() as f64 + 30.0;
    let (t0, t1) = (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(1.0),
    );
    let span = if t1 > t0 { t1 - t0 } else { 1.0 };
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" \
         font-family=\"sans-serif\" font-size=\"12\">\n<text x=\"{left}\" y=\"18\">{}</text>\n",
        esc(title)
    );
    for (k, (name, y)) in series.iter().enumerate() {
        let y0 = top + band * k as f64;
        let (lo, hi) = y
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let (lo, hi) = if hi > lo {
            (lo, hi)
        } else {
            (lo - 0.5, hi + 0.5)
        };
        let _ = writeln!(
            s,
            "<rect x=\"{left}\" y=\"{y0}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#999\"/>\n\
             <text x=\"4\" y=\"{}\">{}</text>\n<text x=\"4\" y=\"{}\" fill=\"#555\">{} .. {}</text>",
            w - left - 10.0,
            band - 15.0,
            y0 + 20.0,
            esc(name),
            y0 + 38.0,
            fmt(lo),
            fmt(hi)
        );
        let mut pts = String::new();
        // At most about 800 points per trace: the figure stays small.
        let every = t.len().div_ceil(800).max(1);
        for (ti, yi) in t.iter().zip(y).step_by(every) {
            let px = left + (ti - t0) / span * (w - left - 10.0);
            let py = y0 + (band - 15.0) * (1.0 - (yi - lo) / (hi - lo));
            let _ = write!(pts, "{px:.1},{py:.1} ");
        }
        let _ = writeln!(
            s,
            "<polyline fill=\"none\" stroke=\"#1f5fa8\" stroke-width=\"1.5\" points=\"{}\"/>",
            pts.trim_end()
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"{left}\" y=\"{}\">t = {} s</text><text x=\"{}\" y=\"{}\" text-anchor=\"end\">{} s</text>\n</svg>",
        h - 10.0,
        fmt(t0),
        w - 10.0,
        h - 10.0,
        fmt(t1)
    );
    s
}

fn fmt(x: f64) -> String {
    if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e5) {
        format!("{x:.3e}")
    } else {
        format!("{}", (x * 1e4).round() / 1e4)
    }
}

/// `documentation/index.html`.
pub fn index_html(root: &Path, id: &str, xml: &str, plot: &str) -> Result<String> {
    // The model's page of the repository's docs or, for a model without one, its description.
    let model_md =
        std::fs::read_to_string(root.join("docs").join("models").join(format!("{id}.md")))
            .unwrap_or_else(|_| format!("# {id}\n\n{}\n", description(xml)));
    // The variables section of the page is replaced by the table generated from this XML.
    let model_md = model_md
        .split("\n## Variables")
        .next()
        .unwrap_or(&model_md)
        .to_string();
    let conventions = std::fs::read_to_string(root.join("docs").join("conventions.md"))
        .context("reading docs/conventions.md")?;
    let interfaces = if xml.contains("<ModelExchange") {
        "co-simulation and Model Exchange"
    } else {
        "co-simulation"
    };
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{id}</title>\n\
         <style>body{{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.4}}\
         table{{border-collapse:collapse;font-size:90%}}td,th{{border:1px solid #ccc;padding:2px 6px;\
         vertical-align:top}}pre{{background:#f4f4f4;padding:6px;overflow-x:auto}}</style>\n\
         </head><body>\n<p><em>FMI 2.0 FMU <code>{id}</code> ({interfaces}) of hill_cosim, the reference \
         implementation of the Hill-type muscle models of Schmitt, G&uuml;nther, Rupp, Bayer, H&auml;ufle, \
         <q>Theoretical Hill-Type Muscle and Stability: Numerical Model and Application</q>, Comput. Math. \
         Methods Med. 2013, 570878 (doi:10.1155/2013/570878), with the muscle-tendon model of Haeufle, \
         G&uuml;nther, Bayer, Schmitt, J. Biomech. 47 (2014) 1531-1536 (doi:10.1016/j.jbiomech.2014.02.009).\
         </em></p>\n"
    );
    h.push_str(&markdown(&model_md));
    let _ = write!(
        h,
        "<h2>The default experiment</h2>\n<p>What a simulation with the start values and the \
         DefaultExperiment of the modelDescription gives (for example <code>fmpy.simulate_fmu</code> \
         without arguments):</p>\n{plot}\n<h2>Variables</h2>\n{}",
        variable_table(xml)?
    );
    // The section's lead-in points at the README, which is not in the FMU: keep its list.
    let behaviour: String = section(&conventions, "FMI behaviour")
        .lines()
        .filter(|l| !l.contains("README") && !l.starts_with("[\"FMI behaviour\"]"))
        .map(|l| format!("{l}\n"))
        .collect();
    h.push_str(&markdown(&behaviour));
    h.push_str(
        "<h2>License</h2>\n<p>Licensed under either of the MIT license or the Apache License, \
         Version 2.0, at your option (SPDX: MIT OR Apache-2.0); both texts are in LICENSE.txt \
         beside this file.</p>\n</body></html>\n",
    );
    Ok(h)
}

/// `documentation/LICENSE.txt`: both license texts of the repository.
pub fn license_txt(root: &Path) -> Result<String> {
    let mit = std::fs::read_to_string(root.join("LICENSE-MIT")).context("reading LICENSE-MIT")?;
    let apache =
        std::fs::read_to_string(root.join("LICENSE-APACHE")).context("reading LICENSE-APACHE")?;
    Ok(format!(
        "hill_cosim is licensed under either of the MIT license or the Apache License, Version \
         2.0, at your option (SPDX: MIT OR Apache-2.0).\n\n==== MIT ====\n\n{mit}\n\n==== \
         Apache-2.0 ====\n\n{apache}"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Links of the repository's Markdown become plain text: nothing in the FMU points outside it.
    #[test]
    fn markdown_drops_links_and_images() {
        let h = markdown("See [the README](../README.md#x) and ![fig](a.png), `F_CE`.\n");
        assert!(!h.contains("href") && !h.contains("<img") && !h.contains("README.md"));
        assert!(h.contains("the README") && h.contains("<code>F_CE</code>"));
    }

    #[test]
    fn variable_table_lists_every_variable() {
        let xml = r#"<fmiModelDescription><ModelVariables>
            <ScalarVariable name="u" causality="input"><Real unit="1" start="0.5" min="0"/></ScalarVariable>
            <ScalarVariable name="F" causality="output"><Real unit="N"/></ScalarVariable>
            </ModelVariables></fmiModelDescription>"#;
        let t = variable_table(xml).unwrap_or_default();
        assert_eq!(t.matches("<tr>").count(), 3);
        assert!(t.contains("<code>u</code>") && t.contains("0.5") && t.contains(">N<"));
    }

    /// The strip chart: one polyline per series, its range, at most ~800 points each.
    #[test]
    fn svg_has_one_trace_per_series() {
        let t: Vec<f64> = (0..5000).map(|k| k as f64 * 1e-3).collect();
        let y: Vec<f64> = t.iter().map(|x| x.sin()).collect();
        let s = svg("x", &t, &[("a".into(), y.clone()), ("b".into(), y)]);
        assert_eq!(s.matches("<polyline").count(), 2);
        let pts = s
            .split("points=\"")
            .nth(1)
            .unwrap_or("")
            .split('"')
            .next()
            .unwrap_or("");
        assert!(pts.split(' ').count() <= 800);
    }
}
