//! The `.fmu` archive: a zip with the modelDescription at its root, the binaries and the
//! documentation, written reproducibly (fixed order, fixed timestamps) and atomically.

use anyhow::{Context, Result};
use std::io::Write;
use std::path::Path;
use std::process::Command;

/// The `generationDateAndTime` of the packaged FMUs: `SOURCE_DATE_EPOCH` (seconds, the
/// reproducible-builds convention) if set, else the committer time of `HEAD` in UTC; `None`
/// outside a git checkout (the attribute is then left out).
pub fn generation_time(root: &Path) -> Option<String> {
    commit_time(root).map(utc)
}

/// The time stamp of the build in seconds since 1970: `SOURCE_DATE_EPOCH`, else the time of the
/// commit (also the wheel's, xtask/src/wheel.rs).
pub fn commit_time(root: &Path) -> Option<i64> {
    let secs: i64 = match std::env::var("SOURCE_DATE_EPOCH") {
        Ok(s) => s.trim().parse().ok()?,
        Err(_) => {
            let out = Command::new("git")
                .current_dir(root)
                .args(["log", "-1", "--format=%ct"])
                .output()
                .ok()?;
            String::from_utf8_lossy(&out.stdout).trim().parse().ok()?
        }
    };
    Some(secs)
}

/// Seconds since 1970 as an xs:dateTime in UTC (civil-from-days, proleptic Gregorian).
fn utc(secs: i64) -> String {
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    )
}

/// The modelDescription as packaged: the committed one with `generationDateAndTime` added
/// (kept out of `modelDescription/<id>.xml`, so the committed files and the GUID fingerprints do
/// not change with every commit).
fn with_stamp(xml: &str, stamp: Option<&str>) -> String {
    match stamp {
        Some(s) => xml.replacen(
            " variableNamingConvention=",
            &format!(" generationDateAndTime=\"{s}\" variableNamingConvention="),
            1,
        ),
        None => xml.to_string(),
    }
}

/// Write `dest` (through a temporary file renamed at the end): modelDescription.xml, the
/// `binaries` as (path in the archive, bytes), and the `documentation` files (path below
/// `documentation/`, text).
pub fn write_fmu(
    dest: &Path,
    id: &str,
    xml: &str,
    stamp: Option<&str>,
    binaries: &[(String, &[u8])],
    documentation: &[(&str, String)],
) -> Result<()> {
    let dir = dest.parent().unwrap_or(Path::new("."));
    let tmp = dir.join(format!(".{id}.fmu.partial"));
    let xml = with_stamp(xml, stamp);
    let written = (|| -> Result<()> {
        let file = std::fs::File::create(&tmp)?;
        let mut zip = zip::ZipWriter::new(file);
        // Fixed timestamps (the zip epoch) and permissions: the same commit gives the same bytes.
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .last_modified_time(zip::DateTime::default())
            .unix_permissions(0o644);
        zip.start_file("modelDescription.xml", opts)?;
        zip.write_all(xml.as_bytes())?;
        for (name, bytes) in binaries {
            zip.start_file(name.as_str(), opts)?;
            zip.write_all(bytes)?;
        }
        for (name, text) in documentation {
            zip.start_file(format!("documentation/{name}"), opts)?;
            zip.write_all(text.as_bytes())?;
        }
        zip.finish()?;
        Ok(())
    })();
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(e).with_context(|| format!("writing {}", tmp.display()));
    }
    std::fs::rename(&tmp, dest).with_context(|| format!("renaming to {}", dest.display()))
}

#[cfg(test)]
mod tests {
    /// Against `date -u -d @secs`: the epoch, a leap day, and the commit time of this change.
    #[test]
    fn utc_matches_date() {
        assert_eq!(super::utc(0), "1970-01-01T00:00:00Z");
        assert_eq!(super::utc(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(super::utc(1_797_342_644), "2026-12-15T13:50:44Z");
    }
}
