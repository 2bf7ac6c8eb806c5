//! The parent side of the stress test: every run goes to a child process (this same test binary,
//! re-executed with `STRESS_CHILD=<job>`), so that a run can be stopped when it overruns its
//! wall-time budget (an fmi2DoStep cannot be interrupted in-process) and so that a crash of any
//! kind (abort, stack overflow, a panic escaping the FMU) is recorded against its seed instead of
//! taking the whole test down. Results come back as one JSON line on the child's stdout; progress
//! lines tell how far a run that was killed had got. Also writes the Markdown report.
//!
//! Environment: `STRESS_JOBS` (parallel children; default 1, 2 when `CI` is set),
//! `STRESS_CASES_DIR` (copy the scene file of every seed that did not complete there). Times in seconds.

use super::generator::{self, Form};
use super::master::{self, Outcome, RunResult};
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// One run: a seed in a form, or the long default-scene run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Job {
    Seed { seed: u64, form: Form },
    Default { duration: f64 },
}

impl Job {
    fn spec(&self) -> String {
        match self {
            Job::Seed { seed, form } => format!("seed:{seed}:{form:?}"),
            Job::Default { duration } => format!("default:{duration}"),
        }
    }
    fn parse(s: &str) -> Job {
        let p: Vec<&str> = s.split(':').collect();
        match p.as_slice() {
            ["seed", n, f] => Job::Seed {
                seed: n.parse().expect("seed"),
                form: if *f == "Short" {
                    Form::Short
                } else {
                    Form::Full
                },
            },
            ["default", d] => Job::Default {
                duration: d.parse().expect("duration"),
            },
            _ => panic!("bad STRESS_CHILD job {s:?}"),
        }
    }
    fn name(&self) -> String {
        match self {
            Job::Seed { seed, .. } => format!("seed {seed}"),
            Job::Default { duration } => format!("default scene, {duration} s"),
        }
    }
}

/// The child's entry point: runs the job of `STRESS_CHILD` and prints its result line.
pub fn child_main(spec: &str) {
    let job = Job::parse(spec);
    let result = match job {
        Job::Seed { seed, form } => {
            let case = generator::generate(seed, form);
            let dir = std::env::var_os("STRESS_SCENE_DIR")
                .map(PathBuf::from)
                .unwrap_or_else(std::env::temp_dir);
            let path = master::write_scene(&case, &dir);
            master::run_case(&case, &path)
        }
        Job::Default { duration } => master::run_default(duration),
    };
    let mut result = result;
    result.cpu = master::process_cpu("self").unwrap_or(f64::NAN);
    println!(
        "\nSTRESS-RESULT {}",
        serde_json::to_string(&result).expect("result serialises")
    );
}

/// What the parent saw of a child.
struct Seen {
    result: Option<RunResult>,
    progress: Option<(f64, usize)>,
    initialised: bool,
}

/// Wall-clock backstop of a run, as a multiple of its CPU budget.
pub const WALL_FACTOR: f64 = 10.0;

/// Runs one job in a child process with a wall-time budget.
fn run_child(test_name: &str, job: Job, budget: Duration, scene_dir: &Path) -> RunResult {
    let start = Instant::now();
    let (steps_planned, t_planned, summary, budget) = match job {
        Job::Seed { seed, form } => {
            let c = generator::generate(seed, form);
            // A conservative case runs twice (the energy twin), so it gets twice the budget.
            let b = if c.conservative { 2 * budget } else { budget };
            (c.schedule.steps.len(), c.schedule.duration(), c.summary, b)
        }
        Job::Default { duration } => (
            (duration / 1e-3).round() as usize,
            duration,
            String::new(),
            budget,
        ),
    };
    let mut placeholder = RunResult::new(job.name(), summary, steps_planned, t_planned);
    let exe = std::env::current_exe().expect("test binary path");
    let child = Command::new(exe)
        .args([
            test_name,
            "--exact",
            "--nocapture",
            "--include-ignored",
            "--test-threads=1",
        ])
        .env("STRESS_CHILD", job.spec())
        .env("STRESS_SCENE_DIR", scene_dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn();
    let mut child = match child {
        Ok(c) => c,
        Err(e) => {
            placeholder.outcome = Outcome::Failed;
            placeholder.message = format!("could not start the child process: {e}");
            return placeholder;
        }
    };
    let seen = Arc::new(Mutex::new(Seen {
        result: None,
        progress: None,
        initialised: false,
    }));
    let out = child.stdout.take().unwrap();
    let seen2 = seen.clone();
    let reader = std::thread::spawn(move || {
        for line in BufReader::new(out).lines().map_while(Result::ok) {
            // libtest may have printed "test name ... " on the same line.
            let marker = |m: &str| line.find(m).map(|i| line[i + m.len()..].to_string());
            if let Some(j) = marker("STRESS-RESULT ") {
                let j = j.as_str();
                match serde_json::from_str(j) {
                    Ok(r) => seen2.lock().unwrap().result = Some(r),
                    Err(e) => eprintln!("stress harness: unreadable result line ({e}): {j}"),
                }
            } else if line.contains("STRESS-INITIALISED") {
                seen2.lock().unwrap().initialised = true;
            } else if let Some(p) = marker("STRESS-PROGRESS ") {
                let mut it = p.split(' ');
                if let (Some(Ok(t)), Some(Ok(k))) = (
                    it.next().map(str::parse::<f64>),
                    it.next().map(str::parse::<usize>),
                ) {
                    seen2.lock().unwrap().progress = Some((t, k));
                }
            }
        }
    });
    let mut err_pipe = child.stderr.take().unwrap();
    let err_reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err_pipe.read_to_string(&mut s);
        s
    });
    // The budget is on the child's CPU time, with a wall-clock backstop of WALL_FACTOR times it
    // (the machine may be shared: CPU time measures the run, not the neighbours).
    let pid = child.id().to_string();
    let mut cpu = 0.0;
    let mut killed = false;
    let status = loop {
        match child.try_wait() {
            Ok(Some(s)) => break Some(s),
            Ok(None) => {
                cpu = master::process_cpu(&pid).unwrap_or(cpu);
                if cpu > budget.as_secs_f64()
                    || start.elapsed().as_secs_f64() > WALL_FACTOR * budget.as_secs_f64()
                {
                    let _ = child.kill();
                    killed = true;
                    break child.wait().ok();
                }
                std::thread::sleep(Duration::from_millis(10));
            }
            Err(_) => break None,
        }
    };
    let _ = reader.join();
    let stderr = err_reader.join().unwrap_or_default();
    let wall = start.elapsed().as_secs_f64();
    let mut seen = seen.lock().unwrap();
    let tail = || {
        let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
        lines[lines.len().saturating_sub(6)..].join(" / ")
    };
    if killed {
        let (t, k) = seen.progress.unwrap_or((0.0, 0));
        placeholder.outcome = Outcome::OverBudget;
        let phase = if seen.initialised {
            format!("at t ≥ {t:.4e} s of {t_planned:.4e} s, after ≥ {k} of {steps_planned} steps")
        } else {
            "during fmi2ExitInitializationMode".to_string()
        };
        placeholder.message = format!(
            "over the budget of {:.0} s CPU ({:.0} s wall): killed {phase} ({cpu:.1} s CPU, {wall:.1} s wall)",
            budget.as_secs_f64(),
            WALL_FACTOR * budget.as_secs_f64()
        );
        placeholder.steps_done = k;
        placeholder.t_reached = t;
        placeholder.wall = wall;
        placeholder.cpu = cpu;
        return placeholder;
    }
    match seen.result.take() {
        Some(mut r) => {
            // A panic caught somewhere below the FMI layer would still print the panic hook.
            if r.outcome != Outcome::Failed && stderr.contains("panicked at") {
                r.message = format!(
                    "a panic was printed although the run ended {:?}: {}",
                    r.outcome,
                    tail()
                );
                r.outcome = Outcome::Failed;
            }
            r
        }
        None => {
            placeholder.outcome = Outcome::Failed;
            placeholder.message = format!(
                "the child process ended ({}) without a result: {}",
                status.map_or("unknown status".into(), |s| s.to_string()),
                tail()
            );
            placeholder.wall = wall;
            placeholder
        }
    }
}

/// Runs every job (in `STRESS_JOBS` parallel children), printing one line per finished run to
/// stderr. `budget` gives each job's CPU-time budget (see [`WALL_FACTOR`]).
pub fn run_jobs(
    test_name: &str,
    jobs: &[Job],
    budget: impl Fn(&Job) -> Duration + Sync,
) -> Vec<RunResult> {
    // One child at a time, two in CI (CI=true: the machine's two cores are the run's own).
    let default_jobs = if std::env::var_os("CI").is_some() {
        2
    } else {
        1
    };
    let n_par: usize = std::env::var("STRESS_JOBS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default_jobs)
        .max(1);
    let scene_dir = std::env::temp_dir().join(format!("iit_stress_{}", std::process::id()));
    std::fs::create_dir_all(&scene_dir).expect("temp dir");
    let cases_dir = std::env::var_os("STRESS_CASES_DIR").map(PathBuf::from);
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<RunResult>>> = Mutex::new(vec![None; jobs.len()]);
    std::thread::scope(|s| {
        for _ in 0..n_par {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                let Some(job) = jobs.get(i) else { break };
                let r = run_child(test_name, *job, budget(job), &scene_dir);
                eprintln!(
                    "[{}/{}] {}: {:?} {:.2} s CPU, {:.2} s wall{} {}",
                    i + 1,
                    jobs.len(),
                    r.name,
                    r.outcome,
                    r.cpu,
                    r.wall,
                    r.energy_excess
                        .map_or(String::new(), |e| format!(", energy excess {e:.2e}")),
                    if r.outcome == Outcome::Completed {
                        ""
                    } else {
                        &r.message
                    }
                );
                if let (Job::Seed { seed, .. }, true, Some(dir)) =
                    (job, r.outcome != Outcome::Completed, &cases_dir)
                {
                    let _ = std::fs::create_dir_all(dir);
                    let from = scene_dir.join(format!("seed_{seed}.json"));
                    let _ = std::fs::copy(from, dir.join(format!("seed_{seed}.json")));
                }
                results.lock().unwrap()[i] = Some(r);
            });
        }
    });
    let _ = std::fs::remove_dir_all(&scene_dir);
    results
        .into_inner()
        .unwrap()
        .into_iter()
        .map(|r| r.expect("every job ran"))
        .collect()
}

fn count(rs: &[RunResult], o: Outcome) -> usize {
    rs.iter().filter(|r| r.outcome == o).count()
}

/// One line: the counts by outcome.
pub fn counts_line(rs: &[RunResult]) -> String {
    format!(
        "{} runs: {} completed, {} discarded, {} step errors, {} rejected at initialisation, {} initialisation errors, {} FAILED, {} over the time budget",
        rs.len(),
        count(rs, Outcome::Completed),
        count(rs, Outcome::Discarded),
        count(rs, Outcome::StepError),
        count(rs, Outcome::Rejected),
        count(rs, Outcome::InitError),
        count(rs, Outcome::Failed),
        count(rs, Outcome::OverBudget),
    )
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

/// The runs that did not complete, grouped by the kind of their message (the message with
/// numbers, times and step indices blanked), most frequent first.
fn kinds(rs: &[RunResult]) -> String {
    let blank = |m: &str| {
        let mut out = String::new();
        let mut in_num = false;
        for ch in m.chars() {
            let numeric = ch.is_ascii_digit() || (in_num && matches!(ch, '.' | 'e' | '-' | '+'));
            if numeric {
                if !in_num {
                    out.push('#');
                }
                in_num = true;
            } else {
                in_num = false;
                out.push(ch);
            }
        }
        out.chars().take(140).collect::<String>()
    };
    let mut groups: Vec<(String, Outcome, Vec<String>)> = Vec::new();
    for r in rs.iter().filter(|r| r.outcome != Outcome::Completed) {
        let k = blank(&r.message);
        match groups.iter_mut().find(|g| g.0 == k && g.1 == r.outcome) {
            Some(g) => g.2.push(r.name.clone()),
            None => groups.push((k, r.outcome, vec![r.name.clone()])),
        }
    }
    if groups.is_empty() {
        return String::new();
    }
    groups.sort_by_key(|g| std::cmp::Reverse(g.2.len()));
    let mut md = String::from(
        "## Runs that did not complete, by kind of message\n\n| outcome | message (numbers blanked) | runs | which |\n|---|---|---|---|\n",
    );
    for (k, o, names) in &groups {
        let which: Vec<&str> = names
            .iter()
            .take(12)
            .map(|n| n.strip_prefix("seed ").unwrap_or(n))
            .collect();
        let more = if names.len() > 12 { ", …" } else { "" };
        md += &format!(
            "| {o:?} | {} | {} | {}{more} |\n",
            cell(k),
            names.len(),
            which.join(", ")
        );
    }
    md + "\n"
}

fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// The Markdown report: counts, failures with seeds, the other non-completed runs with their
/// messages, the energy checks, wall times, then every run.
pub fn report(title: &str, preamble: &str, rs: &[RunResult], total_wall: f64) -> String {
    let mut md = format!(
        "# {title}\n\n{preamble}\n\n## Counts\n\n{}\n\n",
        counts_line(rs)
    );
    md += &format!("Wall time {total_wall:.0} s in all.\n\n");
    let row = |r: &RunResult| {
        format!(
            "| {} | {} | {:?} | {}/{} | {:.4e} / {:.4e} | {:.2} / {:.2} | {} |\n",
            r.name,
            cell(&r.summary),
            r.outcome,
            r.steps_done,
            r.steps_planned,
            r.t_reached,
            r.t_planned,
            r.cpu,
            r.wall,
            cell(&r.message)
        )
    };
    let head = "| run | case | outcome | steps | t reached / planned [s] | CPU / wall [s] | message |\n|---|---|---|---|---|---|---|\n";
    md += "## Failures and runs over the time budget\n\n";
    let failed: Vec<&RunResult> = rs.iter().filter(|r| r.outcome.is_failure()).collect();
    if failed.is_empty() {
        md += "None.\n\n";
    } else {
        md += "Reproduce one with `STRESS_SEEDS=<seed> cargo test --release --test stress stress_full -- --ignored --nocapture` (`STRESS_CASES_DIR=dir` keeps its scene file).\n\n";
        md += head;
        for r in &failed {
            md += &row(r);
        }
        md += "\n";
    }
    md += &kinds(rs);
    md += "## Discarded, step errors, rejected and initialisation errors (accepted outcomes, with the FMU's message)\n\n";
    let other: Vec<&RunResult> = rs
        .iter()
        .filter(|r| !r.outcome.is_failure() && r.outcome != Outcome::Completed)
        .collect();
    if other.is_empty() {
        md += "None.\n\n";
    } else {
        md += head;
        for r in &other {
            md += &row(r);
        }
        md += "\n";
    }
    let energy: Vec<f64> = rs.iter().filter_map(|r| r.energy_excess).collect();
    md += &format!(
        "## Energy\n\n{} conservative runs had their energy balance checked (μ = 0, no wall or structural damping; E − E0 − W ≤ {} of the energy scale). Worst excess: {:.3e}; median {:.3e}.\n\n",
        energy.len(),
        master::ENERGY_TOLERANCE,
        energy.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        {
            let mut e = energy.clone();
            e.sort_by(f64::total_cmp);
            percentile(&e, 0.5)
        }
    );
    let notes: Vec<String> = rs
        .iter()
        .flat_map(|r| r.notes.iter().map(move |n| format!("* {}: {n}", r.name)))
        .collect();
    if !notes.is_empty() {
        md += &format!("## Long run\n\n{}\n\n", notes.join("\n"));
    }
    let stats = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        format!(
            "median {:.2} s, 90th percentile {:.2} s, max {:.2} s, sum {:.0} s",
            percentile(&v, 0.5),
            percentile(&v, 0.9),
            v.last().copied().unwrap_or(0.0),
            v.iter().sum::<f64>()
        )
    };
    md += &format!(
        "## Time per run\n\nCPU: {}. Wall: {}.\n\nSlowest (CPU):\n\n{head}",
        stats(rs.iter().map(|r| r.cpu).collect()),
        stats(rs.iter().map(|r| r.wall).collect()),
    );
    let mut by_wall: Vec<&RunResult> = rs.iter().collect();
    by_wall.sort_by(|a, b| b.cpu.total_cmp(&a.cpu));
    for r in by_wall.iter().take(10) {
        md += &row(r);
    }
    md += "\n## Every run\n\n";
    md += head;
    for r in rs {
        md += &row(r);
    }
    md
}
