//! Stand-alone runner: simulates a scene file with its own input profiles and writes a CSV.
//!
//! ```text
//! target/release/wire_sim scenes/ch4_translation.json -o out.csv [--quiet]
//! ```
//! (built by `cargo build --release`, or run through `cargo run --release --bin wire_sim --`).
//! `--help` prints the usage and exits with 0. The CSV header names each column with its unit,
//! e.g. `x_out [m]`. Progress goes to stderr on runs longer than a second of wall time.

use instrument_in_tube::engine::Simulation;
use instrument_in_tube::outputs::COLUMNS;
use instrument_in_tube::scene::Scene;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

struct Args {
    scene: PathBuf,
    output: PathBuf,
    quiet: bool,
}

fn parse_args() -> Result<Args, String> {
    let mut scene = None;
    let mut output = None;
    let mut quiet = false;
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "-o" | "--output" => {
                output = Some(PathBuf::from(it.next().ok_or("-o needs a file name")?))
            }
            "-q" | "--quiet" => quiet = true,
            "-h" | "--help" => return Err(HELP.into()),
            _ if a.starts_with('-') => return Err(format!("unknown option {a}")),
            _ => {
                if scene.replace(PathBuf::from(&a)).is_some() {
                    return Err("only one scene file".into());
                }
            }
        }
    }
    let scene = scene.ok_or("missing scene file")?;
    let output = output.unwrap_or_else(|| scene.with_extension("csv"));
    Ok(Args {
        scene,
        output,
        quiet,
    })
}

fn run(args: &Args) -> Result<(), String> {
    let scene = Scene::from_file(&args.scene).map_err(|e| e.to_string())?;
    let valid = scene.validate().map_err(|e| e.to_string())?;
    let started = Instant::now();
    let mut sim = Simulation::new(&valid).map_err(|e| e.to_string())?;
    let duration = valid.inputs.duration;
    let dt = valid.inputs.output_interval;
    let file = std::fs::File::create(&args.output)
        .map_err(|e| format!("{}: {e}", args.output.display()))?;
    let mut w = std::io::BufWriter::new(file);
    let header: Vec<String> = COLUMNS.iter().map(|(n, u)| format!("{n} [{u}]")).collect();
    writeln!(w, "{}", header.join(",")).map_err(|e| e.to_string())?;
    let n_out = (duration / dt).round() as usize;
    let mut last_report = Instant::now();
    for k in 0..=n_out {
        let t = (k as f64 * dt).min(duration);
        sim.advance_to(t)
            .map_err(|e| format!("t = {:.6} s: {e}", sim.time()))?;
        let o = sim.outputs().map_err(|e| e.to_string())?;
        let row: Vec<String> = o.values().iter().map(|v| format!("{v:.9e}")).collect();
        writeln!(w, "{}", row.join(",")).map_err(|e| e.to_string())?;
        if !args.quiet && last_report.elapsed().as_secs_f64() > 1.0 {
            last_report = Instant::now();
            eprintln!(
                "t = {t:.4} / {duration} s ({:.0} %), wall {:.1} s",
                100.0 * t / duration,
                started.elapsed().as_secs_f64()
            );
        }
    }
    w.flush().map_err(|e| e.to_string())?;
    let st = sim.stats();
    if !args.quiet {
        eprintln!("mode: {}", mode_line(&sim));
        eprintln!(
            "done: {duration} s simulated in {:.3} s wall; {} steps ({} rejected, {} Newton failures), {} Newton iterations ({} shortened, {} backtracked), {} tangent evaluations ({} of the fast part alone) -> {}",
            started.elapsed().as_secs_f64(),
            st.steps,
            st.rejected,
            st.newton_failures,
            st.newton_iterations,
            st.limited_iterations,
            st.backtracks,
            st.tangent_evaluations,
            st.fast_tangent_evaluations,
            args.output.display()
        );
    }
    Ok(())
}

/// "quasi-static" or "dynamic", with the criterion's numbers when `auto` decided it.
fn mode_line(sim: &Simulation) -> String {
    let mode = if sim.quasi_static() {
        "quasi-static"
    } else {
        "dynamic"
    };
    match sim.quasi_static_criterion() {
        Some(c) => format!(
            "{mode} (auto: input {:.4} Hz, lowest natural frequency {:.4} Hz, quasi-static when input <= f1/{}; input inertia / tip preload {:.2e}{})",
            c.f_input,
            c.f1,
            instrument_in_tube::model::natural_frequency::FREQUENCY_RATIO,
            c.inertia_ratio,
            if c.dissipative { "" } else { "; nothing dissipates: dynamic" }
        ),
        None => mode.to_string(),
    }
}

const USAGE: &str = "usage: wire_sim SCENE.json [-o OUT.csv] [--quiet]";

/// The text of `--help`.
const HELP: &str = "--help";

fn help() -> String {
    format!(
        "{USAGE}\n\n\
Simulates a scene file (JSON, docs/scene.md) with its own input profiles (the scene's `inputs`) \
and writes a CSV with a row per output interval, units in the header.\n\n\
  SCENE.json          the scene, e.g. scenes/ch4_translation.json\n\
  -o, --output FILE   the CSV to write (default: the scene's name with .csv)\n\
  -q, --quiet         no progress, mode or statistics on stderr\n\
  -h, --help          this text\n\n\
On stderr: progress, the mode (quasi-static or dynamic, with the numbers of the `auto` \
criterion) and the integrator statistics. Exit status 0 on success, 1 when the run fails, \
2 on a wrong command line."
    )
}

fn main() -> ExitCode {
    let args = match parse_args() {
        Ok(a) => a,
        Err(msg) if msg == HELP => {
            println!("{}", help());
            return ExitCode::SUCCESS;
        }
        Err(msg) => {
            eprintln!("error: {msg}");
            eprintln!("{USAGE} (--help for the options)");
            return ExitCode::from(2);
        }
    };
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
