//! `hill`: the command-line master. `hill reproduce --out results` runs every experiment.
use anyhow::Result;
use clap::{Parser, Subcommand};
use hill_cosim::master::{require_fmu_dir, BUILD_FMU_DIR};
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(
    name = "hill",
    version,
    about = "Hill-type muscle co-simulation: reproduce the experiments of Schmitt et al. 2013"
)]
struct Cli {
    /// Folder of the packaged FMUs (<id>.fmu, written by `cargo xtask package`), for the
    /// experiment files that name FMUs by model identifier. The default is the target/fmu folder
    /// of the checkout this binary was built in: a copied binary needs --fmu-dir or HILL_FMU_DIR.
    #[arg(
        long,
        global = true,
        value_name = "DIR",
        env = "HILL_FMU_DIR",
        default_value = BUILD_FMU_DIR
    )]
    fmu_dir: PathBuf,
    /// FMI version of the instances whose experiment-file entry names none: 2 (the FMUs of
    /// <fmu-dir>) or 3 (the FMI 3.0 FMUs of <fmu-dir>/fmi3). An entry
    /// `{"fmu": ..., "fmi_version": "3.0"}` chooses per instance.
    #[arg(
        long = "fmi",
        global = true,
        value_name = "VERSION",
        env = "HILL_FMI_VERSION",
        value_parser = parse_fmi_version
    )]
    fmi: Option<hill_cosim::master::FmiVersion>,
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// E1: Table 1, R_PDE and (1 - kappa_v) D_PDE from A, B, F_max.
    E1 {
        #[arg(long, default_value = "results")]
        out: PathBuf,
    },
    /// E2: isometric contraction on the motor-disc rig: t_isom and F_CE,max.
    E2 {
        #[arg(long, default_value = "results")]
        out: PathBuf,
    },
    /// E3: Fig. 3a, 19 forces x 10 quick releases on the motor-disc rig, hyperbola fit with R^2.
    E3 {
        #[arg(long, default_value = "results")]
        out: PathBuf,
    },
    /// E4: Fig. 3b, quick releases of the CE FMU for the six Table 1 muscles.
    E4 {
        #[arg(long, default_value = "experiments/e4_fv_six_muscles.json")]
        file: PathBuf,
        #[arg(long, default_value = "results")]
        out: PathBuf,
    },
    /// E5: Fig. 4, the pendulum with torque generator or muscle pair, none / P / PID x 3 perturbations.
    E5 {
        #[arg(long, default_value = "results")]
        out: PathBuf,
    },
    /// The muscle FMU's characteristic curves, produced through the FMU (force-length of CE and
    /// PEE, CE force-velocity at three activations, SEE force-extension, Hatze q(gamma, l_CE)):
    /// muscle_characteristics.png / .svg / .csv (also part of `reproduce`).
    MuscleCurves {
        #[arg(long, default_value = "results")]
        out: PathBuf,
    },
    /// Run the calibration of the stance task and write experiments/e5_torque.json and e5_muscles.json.
    Calibrate,
    /// Linear stability of the stance loops at the paper's gains: the rightmost characteristic
    /// roots of the loops linearized at the upright (torque generator, muscle pair per branch).
    /// With an experiment file: its loop (Model Exchange FMUs with directional derivatives and
    /// one delay_pid) linearized at the start of each case through the FMUs.
    Stability {
        /// An experiment file to analyse through its FMUs (without: the E5 loops in process).
        file: Option<PathBuf>,
        /// With a file: a start value applied after each case's own, NAME=VALUE (repeatable),
        /// e.g. pendulum.perturbation=0 to linearize the E5 files at the resting upright.
        #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_set, requires = "file")]
        set: Vec<(String, hill_cosim::master::Value)>,
        /// Feedback delay (s), without a file.
        #[arg(long, default_value_t = 0.1)]
        delay: f64,
        /// Chebyshev collocation intervals N.
        #[arg(long, default_value_t = 16)]
        collocation: usize,
    },
    /// E6 with theory: the linear verdict of every cell of the two E6 gain maps
    /// (`e6_linear_<actuator>.csv`) and, per map, plane and perturbation, the cells where the
    /// simulated maps (`<results>/e6_gains_<actuator>.csv`) and the linear chart agree
    /// (`e6_agreement.csv`, `e6_agreement.md`); and the linear chart of the arm map
    /// (`e6_linear_arm.csv`).
    E6Theory {
        /// Folder of the E6 results (read and written).
        #[arg(long, default_value = "results/e6")]
        results: PathBuf,
        /// Chebyshev collocation intervals N.
        #[arg(long, default_value_t = 16)]
        collocation: usize,
    },
    /// Run any experiment file: one CSV of the recorded traces per run.
    Run {
        /// The experiment file (JSON).
        file: PathBuf,
        #[arg(long, default_value = "results")]
        out: PathBuf,
        /// Integrate the FMUs that offer FMI 2.0 Model Exchange as one coupled ODE (Dormand-Prince
        /// 5(4), error-controlled, with state and time events) instead of co-simulating them; the
        /// output points are the file's `step`. Every instance must offer Model Exchange except
        /// those given with --sampled.
        #[arg(long)]
        monolithic: bool,
        /// With --monolithic: an instance stepped as co-simulation at the output points (its
        /// outputs held between them, see --hold) instead of being part of the ODE, e.g. the
        /// `delay_pid` controller. Repeat for several.
        #[arg(long, value_name = "INSTANCE", requires = "monolithic")]
        sampled: Vec<String>,
        /// With --monolithic: relative tolerance of the solver (atol 1e-12 times the nominals).
        #[arg(long, default_value_t = 1e-10, requires = "monolithic")]
        rtol: f64,
        /// With --monolithic: how the sampled instances' outputs reach the ODE between two
        /// output points: `linear` (from the value at t_n to the value at t_n + h) or `constant`
        /// (the value at t_n + h).
        #[arg(long, default_value = "linear", value_parser = parse_hold, requires = "monolithic")]
        hold: hill_cosim::master::monolithic::Hold,
    },
    /// Run the sweep points of an experiment file in parallel (E6); results appended per point to
    /// a CSV (default `<out>/<name>.csv`), a restarted sweep skips the points already there.
    Sweep {
        file: PathBuf,
        /// Results file (default: results/e6/<experiment name>.csv).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (0: all cores).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Recorded variable whose peak |value| is reported (default: the first recorded one).
        #[arg(long)]
        metric: Option<String>,
        /// Only these point indices, e.g. 0-99,200 (default: all).
        #[arg(long)]
        points: Option<String>,
        /// Recompute the points recorded as failed.
        #[arg(long)]
        retry_failed: bool,
    },
    /// Export one point of an experiment file (case / sweep point, numbered as `run` numbers its
    /// CSV files) as an SSP 1.0 package: SystemStructure.ssd and the FMUs under resources/.
    Ssp {
        file: PathBuf,
        #[arg(long, default_value_t = 0)]
        case: usize,
        #[arg(long)]
        out: PathBuf,
    },
    /// Run every experiment into one results folder.
    Reproduce {
        #[arg(long, default_value = "results")]
        out: PathBuf,
    },
    /// Benchmarks against the targets of BENCHMARKS.md: the FMI overhead (the FMUs against the same
    /// physics in-process), the Rust master against the fmpy and ecos masters, per-FMU call costs,
    /// the whole reproduction (time, memory), scaling with stop time and threads. Prints a
    /// Markdown report.
    Bench {
        /// Repeats of each timing (the minimum is reported).
        #[arg(long, default_value_t = 5)]
        repeats: usize,
        /// Repeats of the slow timings (fmpy, ecos, reproduction, 200 s run).
        #[arg(long, default_value_t = 2)]
        slow_repeats: usize,
        /// Skip the comparison with the fmpy master of scripts/cosim.py.
        #[arg(long)]
        no_fmpy: bool,
        /// Skip the comparison with ecos (ecospy) on the same SSP.
        #[arg(long)]
        no_ecos: bool,
        /// Skip timing the whole E1-E5 reproduction.
        #[arg(long)]
        no_reproduce: bool,
        /// The Python with fmpy and ecospy.
        #[arg(long, default_value = ".venv/bin/python")]
        python: PathBuf,
        /// Also write the report to this file.
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// `linear` or `constant`.
/// NAME=VALUE with a number or true / false.
fn parse_set(s: &str) -> Result<(String, hill_cosim::master::Value), String> {
    let (name, v) = s
        .split_once('=')
        .ok_or_else(|| format!("--set {s}: give NAME=VALUE, e.g. pendulum.perturbation=0"))?;
    let value = match v.trim() {
        "true" => hill_cosim::master::Value::Bool(true),
        "false" => hill_cosim::master::Value::Bool(false),
        x => hill_cosim::master::Value::Number(
            x.parse()
                .map_err(|_| format!("--set {s}: {x} is neither a number nor true / false"))?,
        ),
    };
    Ok((name.trim().to_string(), value))
}

fn parse_hold(s: &str) -> Result<hill_cosim::master::monolithic::Hold, String> {
    match s {
        "linear" => Ok(hill_cosim::master::monolithic::Hold::Linear),
        "constant" => Ok(hill_cosim::master::monolithic::Hold::Constant),
        _ => Err(format!("\"{s}\": give linear or constant")),
    }
}

/// `2`, `2.0`, `3` or `3.0`.
fn parse_fmi_version(s: &str) -> Result<hill_cosim::master::FmiVersion, String> {
    hill_cosim::master::FmiVersion::parse(s).ok_or_else(|| {
        format!("\"{s}\" is not an FMI version this master imports; give 2.0 or 3.0")
    })
}

fn progress_bar(n: u64) -> indicatif::ProgressBar {
    let pb = indicatif::ProgressBar::new(n);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} {elapsed_precise} {msg}")
    {
        pb.set_style(style);
    }
    pb
}

/// Prints the FMUs' warnings and errors (forwarded by the `fmi` crate to the `log` facade).
struct StderrLog;

impl log::Log for StderrLog {
    fn enabled(&self, m: &log::Metadata) -> bool {
        m.level() <= log::Level::Warn
    }
    fn log(&self, r: &log::Record) {
        if self.enabled(r.metadata()) {
            eprintln!("[{}] {}", r.level(), r.args());
            hill_cosim::sweep::capture_log(&r.args().to_string());
        }
    }
    fn flush(&self) {}
}

static LOGGER: StderrLog = StderrLog;

fn main() -> Result<()> {
    if log::set_logger(&LOGGER).is_ok() {
        log::set_max_level(log::LevelFilter::Warn);
    }
    let cli = Cli::parse();
    if let Some(v) = cli.fmi {
        hill_cosim::master::set_default_fmi_version(v);
    }
    let fmu_dir: &Path = &cli.fmu_dir;
    match cli.cmd {
        Cmd::E1 { out } => {
            print!("{}", hill_cosim::experiments::e1::run(&out)?);
        }
        Cmd::E2 { out } => {
            print!("{}", hill_cosim::experiments::e2::run(&out)?);
        }
        Cmd::E3 { out } => {
            print!("{}", hill_cosim::experiments::e3::report::run(&out)?);
        }
        Cmd::E4 { file, out } => {
            print!("{}", {
                require_fmu_dir(fmu_dir)?;
                hill_cosim::experiments::e4::run(&file, fmu_dir, &out)?.0
            });
        }
        Cmd::E5 { out } => {
            require_fmu_dir(fmu_dir)?;
            let pb = progress_bar(24);
            let (md, ..) =
                hill_cosim::experiments::e5::study::run(Path::new("."), fmu_dir, &out, &|m| {
                    pb.set_message(m.to_string());
                    pb.inc(1);
                })?;
            pb.finish_and_clear();
            print!("{md}");
        }
        Cmd::Calibrate => {
            let cal = hill_cosim::experiments::e5::calibration()?;
            println!("{cal:#?}");
            for act in [
                hill_cosim::stance::Actuator::Torque,
                hill_cosim::stance::Actuator::Muscles,
            ] {
                let path =
                    hill_cosim::experiments::e5::experiment_path(std::path::Path::new("."), act);
                let json = hill_cosim::experiments::e5::experiment_json(act, &cal)?;
                let dir = path.parent().unwrap_or(std::path::Path::new("."));
                let name = path
                    .file_name()
                    .map(|n| n.to_string_lossy().to_string())
                    .unwrap_or_default();
                hill_cosim::output::write_atomic(dir, &name, json.as_bytes())?;
                println!("wrote {}", path.display());
            }
        }
        Cmd::Stability {
            file: Some(file),
            collocation,
            set,
            ..
        } => {
            let loaded = hill_cosim::master::Loaded::from_file(&file)?;
            let set = set.into_iter().collect();
            let cases =
                hill_cosim::stability::fmi_loop::analyse(loaded, fmu_dir, collocation, &set)?;
            print!(
                "{}",
                hill_cosim::stability::fmi_loop::table(&file.display().to_string(), &cases)
            );
        }
        Cmd::Stability {
            file: None,
            delay,
            collocation,
            ..
        } => {
            let cal = hill_cosim::experiments::e5::calibration()?;
            let opt = hill_cosim::stability::Options {
                collocation,
                ..hill_cosim::stability::Options::at_step(hill_cosim::experiments::e5::STEP)
            };
            print!(
                "{}",
                hill_cosim::stability::report::paper_gains(&cal, delay, &opt)?
            );
        }
        Cmd::MuscleCurves { out } => {
            require_fmu_dir(fmu_dir)?;
            hill_cosim::experiments::muscle_curves::run(fmu_dir, &out)?;
            println!("{}", out.join("muscle_characteristics.png").display());
        }
        Cmd::E6Theory {
            results,
            collocation,
        } => {
            let opt = hill_cosim::stability::Options {
                collocation,
                ..hill_cosim::stability::Options::at_step(hill_cosim::experiments::e5::STEP)
            };
            std::fs::create_dir_all(&results)?;
            print!(
                "{}",
                hill_cosim::stability::e6agree::run(Path::new("."), &results, &opt)?
            );
            hill_cosim::stability::e6arm::run(Path::new("."), &results, &opt)?;
        }
        Cmd::Run {
            file,
            out,
            monolithic,
            sampled,
            rtol,
            hold,
        } => {
            let written = if monolithic {
                let opts = hill_cosim::master::monolithic::Options {
                    sampled,
                    rtol,
                    hold,
                    ..Default::default()
                };
                hill_cosim::experiments::run_file_monolithic(&file, fmu_dir, &out, opts)?
            } else {
                hill_cosim::experiments::run_file(&file, fmu_dir, &out)?
            };
            for path in written {
                println!("{}", path.display());
            }
        }
        Cmd::Sweep {
            file,
            out,
            threads,
            metric,
            points,
            retry_failed,
        } => {
            let out = match out {
                Some(o) => o,
                None => hill_cosim::sweep::default_out(&file, std::path::Path::new("results/e6"))?,
            };
            let only = points
                .map(|p| hill_cosim::sweep::parse_ranges(&p))
                .transpose()?;
            let opts = hill_cosim::sweep::Options {
                threads,
                metric,
                only,
                retry_failed,
            };
            let pb = progress_bar(0);
            let s = hill_cosim::sweep::run(&file, fmu_dir, &out, &opts, &|done, total| {
                pb.set_length(total as u64);
                pb.set_position(done as u64);
            })?;
            pb.finish_and_clear();
            println!(
                "{}: {} points, {} skipped (already done), {} computed ({} failed) on {} threads in {:.2} s",
                out.display(), s.total, s.skipped, s.computed, s.failed, s.threads, s.seconds
            );
        }
        Cmd::Ssp { file, case, out } => {
            let pkg = hill_cosim::ssp::export(&file, case, fmu_dir, &out)?;
            println!(
                "wrote {} (point {case} \"{}\", parameter set \"{}\")",
                out.display(),
                pkg.point_name,
                hill_cosim::ssp::PARAMETER_SET
            );
        }
        Cmd::Reproduce { out } => {
            require_fmu_dir(fmu_dir)?;
            let pb = progress_bar(hill_cosim::experiments::report::STAGES);
            let path =
                hill_cosim::experiments::report::reproduce(Path::new("."), fmu_dir, &out, &|m| {
                    pb.set_message(m.to_string());
                    pb.inc(1);
                })?;
            pb.finish_and_clear();
            println!("wrote {}", path.display());
        }
        Cmd::Bench {
            repeats,
            slow_repeats,
            no_fmpy,
            no_ecos,
            no_reproduce,
            python,
            out,
        } => {
            let opts = hill_cosim::bench::Options {
                repeats,
                slow_repeats,
                fmpy: !no_fmpy,
                ecos: !no_ecos,
                reproduce: !no_reproduce,
                python,
            };
            require_fmu_dir(fmu_dir)?;
            let md = hill_cosim::bench::run(Path::new("."), fmu_dir, &opts)?;
            print!("{md}");
            if let Some(path) = out {
                std::fs::write(&path, &md)?;
            }
        }
    }
    Ok(())
}
