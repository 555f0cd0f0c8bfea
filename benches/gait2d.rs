//! Moco's example2DWalking in sinew (issue #6 item 8): tracking on `N` mesh intervals
//! (Hermite–Simpson, tolerances 1e-4 as the Moco peer), then prediction from that solution.
//! Prints one JSON object per problem on stdout and writes the solutions and GRF tables.
//!
//! `cargo bench --bench gait2d -- [--intervals N] [--out DIR] [--problem tracking|both]
//! [--ipopt NAME=VALUE ...] [--ordering-seed K]`
//! (default 50 intervals, `results/gait2d/sinew`). Needs `../shared`. The Moco side:
//! `benches/peers/moco_gait2d.py`. `-- --scaling` instead times one full derivative
//! evaluation (f, ∇f, g, Jacobian, Hessian) of the tracking NLP at 25, 50, 100, 200 intervals
//! and prints the fitted exponent of time vs intervals; `--prediction` does the same for the
//! prediction NLP (free duration) at the reference motion.

use sinew::backends::ipopt::{IpoptSettings, IpoptSolver, MuStrategy, OptionValue};
use sinew::model::import::osim::load_osim;
use sinew::nlp::Nlp;
use sinew::observe::ProgressLine;
use sinew::ocp::{Bounds, Ocp};
use sinew::tools::walking::{self, Feet, TrackingInputs, WalkingOptions};
use sinew::trajectory::{storage, write_atomic, Trajectory};
use sinew::transcription::{Collocation, CollocationSettings, Scheme};
use std::path::{Path, PathBuf};
use std::sync::Arc;

const USAGE: &str = "usage: cargo bench --bench gait2d -- [--intervals N] [--out DIR] \
[--problem tracking|both] [--ipopt NAME=VALUE ...] [--ordering-seed K] \
| --scaling [--prediction] [--generic-hessian]";

/// Reject unknown flags and bad values before any work (and before anything is written into
/// `results/`); `--help` prints the usage.
fn check_args() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let fail = |msg: String| -> ! {
        eprintln!("gait2d bench: {msg}\n{USAGE}");
        std::process::exit(2)
    };
    let mut i = 0;
    while i < a.len() {
        match a[i].as_str() {
            "--help" | "-h" => {
                println!("{USAGE}");
                std::process::exit(0)
            }
            // `cargo bench` passes `--bench` to every bench binary.
            "--bench" | "--scaling" | "--prediction" | "--generic-hessian" => i += 1,
            f @ ("--intervals" | "--out" | "--problem" | "--ipopt" | "--ordering-seed") => {
                let Some(v) = a.get(i + 1) else {
                    fail(format!("{f} needs a value"))
                };
                let ok = match f {
                    "--intervals" => v.parse::<usize>().is_ok_and(|n| n > 0),
                    "--problem" => v == "tracking" || v == "both",
                    "--ipopt" => v.contains('='),
                    "--ordering-seed" => v.parse::<u32>().is_ok(),
                    _ => true,
                };
                if !ok {
                    fail(format!("bad value '{v}' for {f}"));
                }
                i += 2;
            }
            other => fail(format!("unknown argument '{other}'")),
        }
    }
}

fn arg(name: &str) -> Option<String> {
    let a: Vec<String> = std::env::args().collect();
    a.iter()
        .position(|x| x == name)
        .and_then(|i| a.get(i + 1).cloned())
}

fn ipopt(log: PathBuf) -> IpoptSettings {
    let mut s = IpoptSettings {
        tol: 1e-4,
        constr_viol_tol: 1e-4,
        dual_inf_tol: 1e-4,
        max_iter: 1000,
        print_level: 0,
        log_file: Some(log),
        // Moco's CasADi solver runs Ipopt with the adaptive barrier update (its log's μ
        // rises and falls); the monotone default took 276 iterations at 50 intervals.
        mu_strategy: MuStrategy::Adaptive,
        ..IpoptSettings::default()
    };
    s.options
        .insert("compl_inf_tol".into(), OptionValue::Num(1e-4));
    // As problems/moco2d/*.toml: MUMPS without its matching-based permutation and scaling
    // (results/gait2d/README.md, "eighth session"); `--ipopt mumps_permuting_scaling=7`
    // restores Ipopt's default for an A/B run.
    s.options
        .insert("mumps_permuting_scaling".into(), OptionValue::Int(0));
    // `--ordering-seed K`: another seed of MUMPS's ordering, for the spread of iterations
    // that rounding alone gives.
    if let Some(k) = arg("--ordering-seed") {
        s.ordering_seed = k.parse().expect("--ordering-seed K");
    }
    // `--ipopt NAME=VALUE` (repeatable): an extra raw Ipopt option, for A/B runs.
    let a: Vec<String> = std::env::args().collect();
    for w in a.windows(2).filter(|w| w[0] == "--ipopt") {
        let (k, v) = w[1].split_once('=').expect("--ipopt NAME=VALUE");
        let v = match (v.parse::<i64>(), v.parse::<f64>()) {
            (Ok(i), _) => OptionValue::Int(i),
            (_, Ok(x)) => OptionValue::Num(x),
            _ => OptionValue::Str(v.to_string()),
        };
        s.options.insert(k.to_string(), v);
    }
    s
}

fn write(path: &Path, t: &Trajectory) {
    write_atomic(path, t.to_sto(&t.name).as_bytes()).expect("write");
}

fn solve(
    name: &str,
    nlp: &mut Collocation<sinew::dynamics::musculoskeletal::MuscleDriven, sinew::ocp::NoTerms>,
    out: &Path,
    n: usize,
) -> Trajectory {
    let (nv, nc) = (nlp.num_variables(), nlp.num_constraints());
    let mut progress = ProgressLine::new(std::io::stderr());
    let t = std::time::Instant::now();
    let sol = IpoptSolver::new(ipopt(out.join(format!("{name}_solver.log"))))
        .solve(nlp, &mut progress)
        .expect("solve");
    let wall = t.elapsed().as_secs_f64();
    let goals: serde_json::Map<String, serde_json::Value> = nlp
        .goal_values(&sol.x)
        .into_iter()
        .map(|(k, v)| (k, v.into()))
        .collect();
    let traj = nlp.trajectory(&sol.x);
    write(&out.join(format!("{name}_solution.sto")), &traj);
    write(
        &out.join(format!("{name}_grf.sto")),
        &walking::grf_table(nlp.dynamics(), &traj),
    );
    let line = serde_json::json!({
        "problem": name, "intervals": n, "tool": "sinew",
        "status": sol.status.to_string(), "success": sol.converged(),
        "iterations": sol.iterations, "objective": sol.objective, "terms": goals,
        "wall_s": wall, "evaluation_s": sol.timing.evaluation,
        "evaluation_share": sol.timing.evaluation / sol.timing.total.max(1e-12),
        "final_time": nlp.times_of(&sol.x).1,
        "variables": nv, "constraints": nc,
        "threads": CollocationSettings::default().threads,
        "versions": {
            "sinew": env!("CARGO_PKG_VERSION"),
            "ipopt": sinew::backends::ipopt::ipopt_version(),
            "blas": sinew::backends::ipopt::loaded_blas(),
        },
    });
    println!("{line}");
    traj
}

fn main() {
    check_args();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let dir = root.join("../shared/opensim/example2DWalking");
    if !dir.exists() {
        eprintln!("gait2d bench: {} not found; skipping", dir.display());
        return;
    }
    let n: usize = arg("--intervals").map_or(50, |v| v.parse().expect("--intervals N"));
    let out = arg("--out").map_or(root.join("results/gait2d/sinew"), PathBuf::from);
    std::fs::create_dir_all(&out).expect("out dir");
    let both = arg("--problem").is_none_or(|p| p == "both");
    if std::env::args().any(|a| a == "--scaling") {
        return scaling(&dir);
    }
    let model = Arc::new(load_osim(dir.join("2D_gait.osim")).expect("model"));
    let opts = WalkingOptions::gait2d();
    let inputs = TrackingInputs {
        coordinates: storage::read(&dir.join("referenceCoordinates.sto")).expect("coords"),
        cutoff: 6.0,
        state_weight: 1.0,
        grf: Some((
            storage::read(&dir.join("referenceGRF.sto")).expect("grf"),
            1.0,
        )),
    };
    let dynamics = walking::dynamics(model.clone(), &Feet::gait2d()).expect("dynamics");
    let (phase, reference) = walking::tracking_phase(dynamics, &inputs, &opts).expect("phase");
    let settings = CollocationSettings::new(Scheme::HermiteSimpson, n);
    let mut track = Collocation::new(Ocp::new(phase), settings.clone()).expect("transcribe");
    track.set_guess_trajectory(&reference).expect("guess");
    let guess = solve("tracking", &mut track, &out, n);
    if !both {
        return;
    }
    let dynamics = walking::dynamics(model, &Feet::gait2d()).expect("dynamics");
    let phase =
        walking::prediction_phase(dynamics, 1.2, Bounds::new(0.4, 0.6), &opts).expect("phase");
    let mut pred = Collocation::new(Ocp::new(phase), settings).expect("transcribe");
    pred.set_guess_trajectory(&guess).expect("guess");
    solve("prediction", &mut pred, &out, n);
}

/// One evaluation of every NLP callback at the guess (best of three), per mesh size; fitted
/// exponent.
fn scaling(dir: &Path) {
    let generic = std::env::args().any(|a| a == "--generic-hessian");
    let prediction = std::env::args().any(|a| a == "--prediction");
    let model = Arc::new(load_osim(dir.join("2D_gait.osim")).expect("model"));
    let inputs = TrackingInputs {
        coordinates: storage::read(&dir.join("referenceCoordinates.sto")).expect("coords"),
        cutoff: 6.0,
        state_weight: 1.0,
        grf: Some((
            storage::read(&dir.join("referenceGRF.sto")).expect("grf"),
            1.0,
        )),
    };
    let mut pts = Vec::new();
    for n in [25usize, 50, 100, 200] {
        let dynamics = walking::dynamics(model.clone(), &Feet::gait2d()).expect("dynamics");
        let opts = WalkingOptions::gait2d();
        let (mut phase, reference) =
            walking::tracking_phase(dynamics, &inputs, &opts).expect("phase");
        if prediction {
            let dynamics = walking::dynamics(model.clone(), &Feet::gait2d()).expect("dynamics");
            phase = walking::prediction_phase(dynamics, 1.2, Bounds::new(0.4, 0.6), &opts)
                .expect("phase");
        }
        let settings = CollocationSettings {
            structured_hessian: !generic,
            ..CollocationSettings::new(Scheme::HermiteSimpson, n)
        };
        let mut nlp = Collocation::new(Ocp::new(phase), settings).expect("transcribe");
        nlp.set_guess_trajectory(&reference).expect("guess");
        let mut x = vec![0.0; nlp.num_variables()];
        nlp.initial_guess(&mut x);
        let (nv, nc) = (nlp.num_variables(), nlp.num_constraints());
        let (mut g, mut grad) = (vec![0.0; nc], vec![0.0; nv]);
        let mut jv = vec![0.0; nlp.jacobian_structure().nnz()];
        let mut hv = vec![0.0; nlp.hessian_structure().nnz()];
        let lam = vec![0.1; nc];
        // Best of three, so one slow run on a noisy machine does not set the figure.
        let (mut t_first, mut t_hess) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..3 {
            let t = std::time::Instant::now();
            nlp.objective(&x).expect("f");
            nlp.gradient(&x, &mut grad).expect("grad");
            nlp.constraints(&x, &mut g).expect("g");
            nlp.jacobian_values(&x, &mut jv).expect("J");
            t_first = t_first.min(t.elapsed().as_secs_f64());
            let t = std::time::Instant::now();
            nlp.hessian_values(&x, 1.0, &lam, &mut hv).expect("H");
            t_hess = t_hess.min(t.elapsed().as_secs_f64());
        }
        let total = t_first + t_hess;
        println!(
            "{}",
            serde_json::json!({"intervals": n, "variables": nv, "first_order_s": t_first,
                "hessian_s": t_hess, "evaluation_s": total,
                "hessian": if generic { "generic" } else { "structured" },
                "problem": if prediction { "prediction" } else { "tracking" }})
        );
        pts.push(((n as f64).ln(), total.ln()));
    }
    let k = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / k,
        pts.iter().map(|p| p.1).sum::<f64>() / k,
    );
    let slope = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    println!("{}", serde_json::json!({"fitted_exponent": slope}));
}
