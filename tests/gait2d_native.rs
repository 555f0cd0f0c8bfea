//! The README's main job: `problems/gait2d/predict.toml` (predictive walking on sinew's own
//! sagittal model, from the data-free guess of `tools::walking_guess`) solved to convergence
//! through the command line, and the result checked for the marks of walking:
//!
//! * converged (exit 0, `Solved` in summary.json);
//! * vertical momentum closes over the periodic step, so the mean vertical ground force over
//!   the step equals body weight, `(1/T) ∫ (F_y,r + F_y,l) dt = m g` (75 kg model), within 5 %
//!   (trapezoidal quadrature on the coarse solution grid);
//! * over the gait cycle (the step and its mirror image) a foot has a stance (carries ≥ 0.8 m g
//!   at some instant) and a swing (< 1 % of m g — clear of the ground — at some instant), and
//!   there is single support: an instant where one foot carries ≥ 0.8 m g while the other is in
//!   the air;
//! * the vertical GRF of a foot over its stance has the double hump of walking: a
//!   weight-acceptance peak in the first 30 % of stance (1.0–1.6 BW, heel transient included),
//!   a mid-stance valley (0.4–0.9 BW, at least 0.15 BW below both peaks) and a push-off peak in
//!   the second half (0.95–1.4 BW); stance 55–70 % of the cycle (normal walking: first peak
//!   ≈ 1.1–1.3 BW, valley ≈ 0.6–0.8 BW, second peak ≈ 1.0–1.2 BW, stance ≈ 60 %; Winter 2009,
//!   Perry & Burnfield 2010);
//! * joint ranges within normal walking (Winter 2009, *Biomechanics and Motor Control of Human
//!   Movement*, Fig. 4.3, with the OpenSim 2D-gait sign conventions): peak knee flexion of the
//!   swinging leg 45–75° (the problem bounds it at 50°), hip flexion excursion 25–55°, pelvis
//!   forward speed equal to the 1.2 m/s constraint.
#![cfg(feature = "ipopt")]

mod common;

use common::cli::root;
use std::process::Command;

/// Column `name` (suffix match) of an OpenSim storage file: (time, values).
fn column(file: &std::path::Path, name: &str) -> (Vec<f64>, Vec<f64>) {
    let text = std::fs::read_to_string(file).unwrap();
    let body = text.split("endheader").nth(1).expect("storage header");
    let mut lines = body.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<&str> = lines.next().unwrap().split('\t').collect();
    let j = header
        .iter()
        .position(|h| h.ends_with(name))
        .unwrap_or_else(|| panic!("no column {name} in {}", file.display()));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split('\t').map(|v| v.parse().unwrap()).collect())
        .collect();
    (
        rows.iter().map(|r| r[0]).collect(),
        rows.iter().map(|r| r[j]).collect(),
    )
}

fn trapezoid(t: &[f64], y: &[f64]) -> f64 {
    (1..t.len())
        .map(|k| 0.5 * (t[k] - t[k - 1]) * (y[k] + y[k - 1]))
        .sum()
}

fn range(v: &[f64]) -> (f64, f64) {
    let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    (lo, hi)
}

#[test]
fn native_gait_prediction_converges_and_walks() {
    let out = std::env::temp_dir().join(format!("sinew-native-gait-{}", std::process::id()));
    let o = Command::new(env!("CARGO_BIN_EXE_sinew"))
        .args(["solve", "problems/gait2d/predict.toml", "--out"])
        .arg(&out)
        .current_dir(root())
        .output()
        .expect("run sinew");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "not solved:\n{err}");
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"Solved\""), "{summary}");

    let weight = 75.0 * 9.80665;
    let grf = out.join("grf.sto");
    let (t, fr) = column(&grf, "ground_force_r_vy");
    let (_, fl) = column(&grf, "ground_force_l_vy");
    let duration = t[t.len() - 1] - t[0];
    let total: Vec<f64> = fr.iter().zip(&fl).map(|(a, b)| a + b).collect();
    let mean = trapezoid(&t, &total) / duration;
    assert!(
        (mean / weight - 1.0).abs() < 0.05,
        "mean vertical GRF {mean:.1} N vs body weight {weight:.1} N"
    );
    // Over the whole cycle each foot's force is `fr` then `fl` (symmetry: the right foot's
    // second step is the left foot's first).
    let cycle: Vec<f64> = fr.iter().chain(&fl).cloned().collect();
    let (lo, hi) = range(&cycle);
    assert!(hi > 0.8 * weight, "no stance: peak foot force {hi:.1} N");
    assert!(
        lo < 0.01 * weight,
        "no swing clear of the ground: min {lo:.1} N"
    );
    // One foot over the cycle from its heel strike (the left's first sample repeats the
    // right's last): stance = the samples above 2 % BW.
    let foot: Vec<f64> = fr.iter().chain(&fl[1..]).map(|f| f / weight).collect();
    let n = foot.len();
    let strike = (0..n)
        .find(|&k| foot[k] > 0.02 && foot[(k + n - 1) % n] <= 0.02)
        .expect("a heel strike");
    let stance: Vec<f64> = (0..n)
        .map(|k| foot[(strike + k) % n])
        .take_while(|&f| f > 0.02)
        .collect();
    let len = stance.len();
    let share = len as f64 / n as f64;
    assert!(
        (0.55..=0.70).contains(&share),
        "stance {share:.2} of the cycle"
    );
    let argmax =
        |r: std::ops::Range<usize>| r.max_by(|&a, &b| stance[a].total_cmp(&stance[b])).unwrap();
    let i1 = argmax(0..len * 3 / 10 + 1);
    let i2 = argmax(len / 2..len);
    let valley = stance[i1..=i2]
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    let (p1, p2) = (stance[i1], stance[i2]);
    eprintln!(
        "vGRF: first peak {p1:.2} BW, valley {valley:.2}, second peak {p2:.2}, stance {share:.2}"
    );
    assert!((1.0..=1.6).contains(&p1), "first peak {p1:.2} BW");
    assert!(
        (0.95..=1.4).contains(&p2),
        "second (push-off) peak {p2:.2} BW"
    );
    assert!(
        (0.4..=0.9).contains(&valley) && valley < p1.min(p2) - 0.15,
        "no mid-stance valley: {p1:.2} / {valley:.2} / {p2:.2} BW"
    );
    let single = fr
        .iter()
        .zip(&fl)
        .any(|(r, l)| (r.min(*l) < 0.01 * weight) && r.max(*l) > 0.8 * weight);
    assert!(single, "no single-support instant");

    let sol = out.join("solution.sto");
    let deg = 180.0 / std::f64::consts::PI;
    let (_, kr) = column(&sol, "knee_angle_r/value");
    let (_, kl) = column(&sol, "knee_angle_l/value");
    let swing_knee = -range(&kr).0.min(range(&kl).0) * deg;
    assert!(
        (45.0..=75.0).contains(&swing_knee),
        "peak knee flexion {swing_knee:.1}°"
    );
    let (_, hr) = column(&sol, "hip_flexion_r/value");
    let (lo, hi) = range(&hr);
    let excursion = (hi - lo) * deg;
    assert!(
        (25.0..=55.0).contains(&excursion),
        "hip excursion {excursion:.1}°"
    );
    let (ts, x) = column(&sol, "pelvis_tx/value");
    let speed = (x[x.len() - 1] - x[0]) / (ts[ts.len() - 1] - ts[0]);
    assert!((speed - 1.2).abs() < 1e-3, "average speed {speed}");
    std::fs::remove_dir_all(out).ok();
}

/// SIGTERM (what a batch scheduler sends before it kills a job) stops the solve as Ctrl-C does:
/// after the current iteration, exit code 3, with the summary, solution, iteration history and
/// Ipopt's log written from the best iterate.
#[test]
fn sigterm_stops_the_solve_and_keeps_the_best_iterate() {
    use std::io::{BufRead, BufReader, Read};
    if common::shared::shared("opensim/example2DWalking").is_none() {
        return;
    }
    let out = std::env::temp_dir().join(format!("sinew-sigterm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let mut child = Command::new(env!("CARGO_BIN_EXE_sinew"))
        .args(["solve", "problems/gait2d/predict.toml", "--out"])
        .arg(&out)
        .current_dir(root())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run sinew");
    let mut err = BufReader::new(child.stderr.take().unwrap());
    let mut log = String::new();
    // The first iteration row of the progress table (the solve needs ~100 more).
    loop {
        let mut line = String::new();
        assert!(err.read_line(&mut line).unwrap() > 0, "no progress:\n{log}");
        log.push_str(&line);
        let first = line.split_whitespace().next();
        if first
            .and_then(|w| w.parse::<usize>().ok())
            .is_some_and(|k| k >= 1)
        {
            break;
        }
    }
    let pid = child.id().to_string();
    let k = Command::new("kill").args(["-TERM", &pid]).status().unwrap();
    assert!(k.success(), "kill -TERM {pid}");
    err.read_to_string(&mut log).unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(3), "{log}");
    assert!(log.contains("stopping after this iteration"), "{log}");
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"UserStop\""), "{summary}");
    for f in ["solution.sto", "grf.sto", "iterations.csv", "solver.log"] {
        assert!(out.join(f).is_file(), "{f} missing after SIGTERM:\n{log}");
    }
    let _ = std::fs::remove_dir_all(&out);
}
