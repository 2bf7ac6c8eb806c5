//! Benchmark of the transfer block against the full model: one `fmi2DoStep` of 1 ms on the
//! default scene (the instance behind the exported function, as a master calls it), 2 s of three
//! inputs set with their first two derivatives: translation x_in = 20 mm·sin(2π·1 Hz·t),
//! rotation θ_in = (π/2)·sin(2π·2 Hz·t) (the identification's inputs, docs/transfer_block.md),
//! and both at once; the thread's CPU time and the wall time of each call, their medians and
//! percentiles, printed as the rows of docs/benchmarks.md (*Transfer block*).
//! `cargo bench --bench transfer_block` (on an otherwise idle core for the record).

use instrument_in_tube::fmi::instance::{Instance, ModelState};
use instrument_in_tube::fmi::variables as vars;
use std::time::Instant;

fn thread_cpu() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_THREAD_CPUTIME_ID is supported on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + 1e-9 * ts.tv_nsec as f64
}

/// A proximal motion: (x_in \[m\], θ_in \[rad\]) and their first and second derivatives at t.
#[derive(Clone, Copy)]
struct Motion {
    name: &'static str,
    translation: bool,
    rotation: bool,
}

impl Motion {
    /// ([x, ẋ, ẍ], [θ, θ̇, θ̈]) at t \[s\].
    fn at(&self, t: f64) -> ([f64; 3], [f64; 3]) {
        let sine = |amp: f64, hz: f64| {
            let w = std::f64::consts::TAU * hz;
            [
                amp * (w * t).sin(),
                amp * w * (w * t).cos(),
                -amp * w * w * (w * t).sin(),
            ]
        };
        (
            if self.translation {
                sine(0.02, 1.0)
            } else {
                [0.0; 3]
            },
            if self.rotation {
                sine(std::f64::consts::FRAC_PI_2, 2.0)
            } else {
                [0.0; 3]
            },
        )
    }
}

/// (CPU, wall) per call \[s\] of `n` steps of 1 ms of `motion`, and F_in after the last.
fn run(model: i32, ints: &[(u32, i32)], motion: Motion, n: usize) -> (Vec<f64>, Vec<f64>, f64) {
    let mut inst = Instance::new("bench".into(), None);
    inst.model_state = ModelState::InitializationMode;
    inst.set_integer(vars::VR_MODEL, model).unwrap();
    for &(vr, v) in ints {
        inst.set_integer(vr, v).unwrap();
    }
    inst.initialize().unwrap();
    inst.model_state = ModelState::StepComplete;
    let h = 1e-3;
    let (mut cpu, mut wall) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for k in 0..n {
        let t = k as f64 * h;
        let (x, th) = motion.at(t);
        for (vr, q) in [(vars::VR_X_IN, x), (vars::VR_THETA_IN, th)] {
            inst.set_real(vr, q[0]).unwrap();
            inst.set_input_derivative(vr, 1, q[1]).unwrap();
            inst.set_input_derivative(vr, 2, q[2]).unwrap();
        }
        let (c0, w0) = (thread_cpu(), Instant::now());
        inst.do_step(t, h).unwrap();
        wall.push(w0.elapsed().as_secs_f64());
        cpu.push(thread_cpu() - c0);
    }
    let f_in = inst.get_real(vars::VR_F_IN).unwrap();
    (cpu, wall, f_in)
}

/// (CPU, wall) per call of the default scene's chain advanced by 1 ms steps of `motion`, with
/// one workspace kept from step to step as the instance keeps it.
fn chain_alone(motion: Motion, n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut inst = Instance::new("bench".into(), None);
    inst.model_state = ModelState::InitializationMode;
    inst.set_integer(vars::VR_MODEL, 2).unwrap();
    inst.initialize().unwrap();
    let block = inst.block.take().unwrap();
    let mut st = block.state.clone();
    let mut ws = block.chain.workspace();
    let h = 1e-3;
    let (mut cpu, mut wall) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for k in 1..=n {
        let (x, th) = motion.at(k as f64 * h);
        let (c0, w0) = (thread_cpu(), Instant::now());
        block
            .chain
            .advance_in(&mut st, x[0], th[0], h, &mut ws)
            .unwrap();
        wall.push(w0.elapsed().as_secs_f64());
        cpu.push(thread_cpu() - c0);
    }
    (cpu, wall)
}

/// A benchmarked setup: its name, the `model` item and the Enumeration parameters set.
type Case = (&'static str, i32, &'static [(u32, i32)]);

fn percentile(v: &[f64], p: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[((s.len() - 1) as f64 * p).round() as usize]
}

fn main() {
    // `cargo bench` passes --bench; nothing else is read.
    let n = 2000;
    let motions = [
        Motion {
            name: "translation",
            translation: true,
            rotation: false,
        },
        Motion {
            name: "rotation",
            translation: false,
            rotation: true,
        },
        Motion {
            name: "both",
            translation: true,
            rotation: true,
        },
    ];
    let cases: [Case; 3] = [
        (
            "full model, default (`quasi_static = auto`: dynamic without a declared bandwidth)",
            1,
            &[],
        ),
        (
            "full model, `quasi_static = on`",
            1,
            &[(vars::VR_QUASI_STATIC, vars::FIDELITY_ON)],
        ),
        ("transfer block", 2, &[]),
    ];
    let us = |x: f64| x * 1e6;
    let mut ratios = Vec::new();
    println!(
        "| input | model | CPU median [µs] | p90 | p99 | max | wall median [µs] | F_in at 2 s [N] |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|");
    for motion in motions {
        let mut medians = Vec::new();
        for (name, model, ints) in cases {
            // Two runs: the first warms the caches; the second is reported.
            let _ = run(model, ints, motion, 200);
            let (cpu, wall, f_in) = run(model, ints, motion, n);
            let (med, wall_med) = (percentile(&cpu, 0.5), percentile(&wall, 0.5));
            medians.push((med, wall_med));
            println!(
                "| {} | {name} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {f_in:.3} |",
                motion.name,
                us(med),
                us(percentile(&cpu, 0.9)),
                us(percentile(&cpu, 0.99)),
                us(percentile(&cpu, 1.0)),
                us(wall_med),
            );
        }
        ratios.push((motion.name, medians));
    }
    // The block's solve alone (`Chain::advance_in`), without the instance around it.
    let (cpu, wall) = chain_alone(motions[0], n);
    println!(
        "\nthe chain's solve alone (`Chain::advance_in` with a kept workspace, the translation input): median {:.2} µs CPU, {:.2} µs wall",
        us(percentile(&cpu, 0.5)),
        us(percentile(&wall, 0.5))
    );
    println!("\n| input | speed-up over the default full model (CPU / wall) | over the quasi-static one (CPU / wall) |");
    println!("|---|---:|---:|");
    for (name, m) in ratios {
        println!(
            "| {name} | {:.0}× / {:.0}× | {:.0}× / {:.0}× |",
            m[0].0 / m[2].0,
            m[0].1 / m[2].1,
            m[1].0 / m[2].0,
            m[1].1 / m[2].1
        );
    }
}
