//! The native sagittal gait model `problems/gait2d/gait2d.model.toml` against published
//! references (ranges and sources in the comments and in problems/gait2d/MODEL.md).

use sinew::model::file;
use sinew::model::skeleton::anthropometry::{segment_properties, Segment, Sex};
use sinew::model::Model;
use std::f64::consts::PI;

const BODY_MASS: f64 = 75.0;
const HEIGHT: f64 = 1.8;

fn model() -> Model {
    let p =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/gait2d/gait2d.model.toml");
    file::load(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn q_of(m: &Model, set: &[(&str, f64)]) -> Vec<f64> {
    let mut q = m.skeleton.default_q();
    for (n, v) in set {
        q[m.coordinate_index(n).unwrap_or_else(|| panic!("{n}"))] = *v;
    }
    q
}

fn moment_arm(m: &Model, q: &[f64], muscle: &str, coord: &str) -> f64 {
    let (nq, nm) = (m.nq(), m.nm());
    let mut d = m.create_data::<num_dual::Dual64>();
    let (mut l, mut r) = (vec![0.0; nm], vec![0.0; nm * nq]);
    m.moment_arms(&mut d, q, &mut l, &mut r);
    r[m.muscle_index(muscle).unwrap() * nq + m.coordinate_index(coord).unwrap()]
}

#[test]
fn loads_without_warnings_and_has_the_stated_mass() {
    let m = model();
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    assert_eq!(
        (m.nq(), m.nm(), m.contacts.len(), m.actuators.len()),
        (10, 18, 4, 1)
    );
    // de Leva's male mass fractions sum to 100.00 %
    assert!(
        (m.skeleton.total_mass() - BODY_MASS).abs() < 1e-3 * BODY_MASS,
        "{}",
        m.skeleton.total_mass()
    );
}

#[test]
fn segment_lengths_follow_de_leva_and_sum_to_about_the_height() {
    let m = model();
    let len = |s| segment_properties(Sex::Male, s, BODY_MASS, HEIGHT).length;
    let mut d = m.skeleton.create_data::<f64>();
    m.skeleton.forward_kinematics(&mut d, &vec![0.0; m.nq()]);
    let origin = |b: &str| d.body_pose(m.body_index(b).unwrap()).p;
    let offset = |child: &str, parent: &str| (origin(child) - origin(parent)).norm();
    assert!((offset("tibia_r", "femur_r") - len(Segment::Thigh)).abs() < 1e-5);
    assert!((offset("calcn_r", "tibia_r") - len(Segment::Shank)).abs() < 1e-5);
    assert!((offset("torso", "pelvis") - len(Segment::LowerTrunk)).abs() < 1e-5);
    // ankle height (0.039 H, Winter 2009) + shank + thigh + trunk + head ≈ stature (within 5 %:
    // de Leva's landmarks leave gaps at the neck and hip)
    let chain = 0.0702
        + len(Segment::Shank)
        + len(Segment::Thigh)
        + len(Segment::Trunk)
        + len(Segment::Head);
    assert!((chain / HEIGHT - 1.0).abs() < 0.05, "{chain}");
}

/// Moment arms (m) at several postures within published ranges, with OpenSim's signs
/// (r = −∂ℓ/∂q: hip flexors +, knee extensors +, dorsiflexors +).
#[test]
fn moment_arms_are_physiological() {
    let m = model();
    let deg = PI / 180.0;
    // (muscle, coordinate, coordinate values in deg, [min, max] in m, source)
    let cases: &[(&str, &str, &[f64], [f64; 2])] = &[
        // quadriceps (patellar tendon) 3–5.5 cm: Herzog & Read 1993 (J Anat 182:213), Buford et al. 1997
        (
            "vasti_r",
            "knee_angle_r",
            &[0.0, -30.0, -60.0],
            [0.03, 0.055],
        ),
        (
            "rect_fem_r",
            "knee_angle_r",
            &[0.0, -30.0, -60.0],
            [0.03, 0.055],
        ),
        // hamstrings knee flexion 2–4.5 cm (Herzog & Read 1993); biceps short head similar
        (
            "hamstrings_r",
            "knee_angle_r",
            &[0.0, -30.0, -60.0],
            [-0.045, -0.015],
        ),
        (
            "bifemsh_r",
            "knee_angle_r",
            &[0.0, -30.0, -60.0],
            [-0.045, -0.015],
        ),
        // gastrocnemius at the knee 1–3 cm (Herzog & Read 1993)
        ("gastroc_r", "knee_angle_r", &[0.0, -30.0], [-0.035, -0.01]),
        // Achilles tendon 4–6.5 cm (Rugg et al. 1990; Maganaris et al. 1998)
        (
            "soleus_r",
            "ankle_angle_r",
            &[-20.0, 0.0, 10.0],
            [-0.065, -0.04],
        ),
        (
            "gastroc_r",
            "ankle_angle_r",
            &[-20.0, 0.0, 10.0],
            [-0.065, -0.04],
        ),
        // tibialis anterior 3–5.5 cm (Maganaris et al. 1999)
        (
            "tib_ant_r",
            "ankle_angle_r",
            &[-20.0, 0.0, 10.0],
            [0.03, 0.055],
        ),
        // hip (approximate ranges read from Delp et al. 1990's moment-arm figures)
        (
            "glut_max_r",
            "hip_flexion_r",
            &[-10.0, 0.0, 30.0],
            [-0.09, -0.04],
        ),
        (
            "hamstrings_r",
            "hip_flexion_r",
            &[-10.0, 0.0, 30.0],
            [-0.09, -0.04],
        ),
        (
            "iliopsoas_r",
            "hip_flexion_r",
            &[-10.0, 0.0, 30.0],
            [0.015, 0.05],
        ),
        (
            "rect_fem_r",
            "hip_flexion_r",
            &[-10.0, 0.0, 30.0],
            [0.02, 0.055],
        ),
    ];
    for (mus, coord, angles, [lo, hi]) in cases {
        for a in *angles {
            let q = q_of(&m, &[(coord, a * deg)]);
            let r = moment_arm(&m, &q, mus, coord);
            eprintln!("{mus} about {coord} at {a} deg: {r:.4} m");
            assert!(
                (*lo..=*hi).contains(&r),
                "{mus} about {coord} at {a} deg: {r} m not in [{lo}, {hi}]"
            );
            // left side mirrors the right
            let (ml, cl) = (mus.replace("_r", "_l"), coord.replace("_r", "_l"));
            let ql = q_of(&m, &[(&cl, a * deg)]);
            assert!((moment_arm(&m, &ql, &ml, &cl) - r).abs() < 1e-12);
        }
    }
    // single-joint muscles do not act on other joints
    let q = q_of(&m, &[]);
    assert!(moment_arm(&m, &q, "soleus_r", "knee_angle_r").abs() < 1e-12);
    assert!(moment_arm(&m, &q, "vasti_r", "hip_flexion_r").abs() < 1e-12);
}

/// Standing with all angles 0: the pelvis height at which the four spheres carry body weight
/// leaves a penetration of a few millimetres (contact sanity).
#[test]
fn standing_contact_carries_body_weight_at_small_penetration() {
    let m = model();
    let weight = BODY_MASS * 9.80665;
    let mut d = m.create_data::<f64>();
    let v = vec![0.0; m.nv()];
    let iy = m.coordinate_index("pelvis_ty").unwrap();
    let mut fy = |ty: f64| {
        let mut q = m.skeleton.default_q();
        q[iy] = ty;
        m.contact_forces(&mut d, &q, &v);
        let f: f64 = d.contact_forces.iter().map(|c| c.force[1]).sum();
        let pen = d
            .contact_forces
            .iter()
            .map(|c| c.penetration)
            .fold(f64::MIN, f64::max);
        (f, pen)
    };
    let (mut lo, mut hi) = (0.90, 1.0);
    assert!(fy(lo).0 > weight && fy(hi).0 < 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if fy(mid).0 > weight {
            lo = mid
        } else {
            hi = mid
        }
    }
    let (f, pen) = fy(lo);
    assert!((f / weight - 1.0).abs() < 1e-6);
    eprintln!("standing: pelvis_ty {lo:.5} m, max penetration {pen:.5} m");
    assert!((0.001..0.01).contains(&pen), "penetration {pen} m");
    // feet flat: the soles touch at pelvis_ty = thigh + shank + ankle height (0.9554 m)
    assert!((lo + pen - 0.95542).abs() < 2e-3, "{lo}");
}

/// Peak isometric joint torque Σ F0 f_L cos α r over the joint angle (activation 1, others 0)
/// is of the published order: knee extension 150–350 N·m, plantarflexion 80–300 N·m,
/// dorsiflexion 20–80 N·m, hip extension 100–400 N·m, hip flexion 80–250 N·m (~100 N·m and more
/// in young men; Delp 1990's iliopsoas F0 of 800 N gave ~50 N·m, so the model takes OpenSim's
/// 2342 N, see MODEL.md) (Anderson, Madigan & Nussbaum 2007, J Biomech 40:3105, young men;
/// order of magnitude only).
#[test]
fn isometric_torque_capacities_are_plausible() {
    let m = model();
    // (coordinate, muscles, angle range in deg, sign of the torque, [min, max] N·m)
    type Case<'a> = (&'a str, &'a [&'a str], [f64; 2], f64, [f64; 2]);
    let cases: &[Case] = &[
        (
            "knee_angle_r",
            &["vasti_r", "rect_fem_r"],
            [-100.0, 0.0],
            1.0,
            [150.0, 350.0],
        ),
        (
            "ankle_angle_r",
            &["soleus_r", "gastroc_r"],
            [-30.0, 20.0],
            -1.0,
            [80.0, 300.0],
        ),
        (
            "ankle_angle_r",
            &["tib_ant_r"],
            [-30.0, 20.0],
            1.0,
            [20.0, 80.0],
        ),
        (
            "hip_flexion_r",
            &["glut_max_r", "hamstrings_r"],
            [-20.0, 90.0],
            -1.0,
            [100.0, 400.0],
        ),
        (
            "hip_flexion_r",
            &["iliopsoas_r", "rect_fem_r"],
            [-20.0, 90.0],
            1.0,
            [80.0, 250.0],
        ),
    ];
    let mut d = m.create_data::<f64>();
    for (coord, muscles, [a0, a1], sign, [lo, hi]) in cases {
        let mut peak = 0.0f64;
        for k in 0..=50 {
            let a = (a0 + (a1 - a0) * k as f64 / 50.0) * PI / 180.0;
            let q = q_of(&m, &[(coord, a)]);
            m.muscle_lengths(&mut d, &q);
            let tau: f64 = muscles
                .iter()
                .map(|n| {
                    let i = m.muscle_index(n).unwrap();
                    let o = m.muscles.muscles[i].rigid(1.0, d.lengths[i], 0.0);
                    o.active_fiber_force * o.cos_pennation * moment_arm(&m, &q, n, coord)
                })
                .sum();
            peak = peak.max(sign * tau);
        }
        eprintln!("{coord} {muscles:?}: peak {peak:.1} N m");
        assert!(
            (*lo..=*hi).contains(&peak),
            "{coord} {muscles:?}: peak {peak} N m not in [{lo}, {hi}]"
        );
    }
}

#[test]
fn inspect_reports_the_model() {
    let p =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/gait2d/gait2d.model.toml");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_sinew"))
        .args(["model", "inspect", p.to_str().unwrap()])
        .output()
        .unwrap();
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for want in [
        "model 'gait2d'",
        "bodies (8)",
        "coordinates (10)",
        "muscles (18)",
        "contacts (4)",
        "lumbarAct",
        "warnings (0)",
    ] {
        assert!(s.contains(want), "{want} missing in\n{s}");
    }
}

/// The documented tendon-slack-length rule: with rigid tendons every fibre is at its optimal
/// length in the mid-range walking posture q_ref = (hip 10°, knee −30°, ankle −5°), both legs
/// (to the 5 decimals written in the file).
/// Also prints the normalised fibre-length range over typical walking angles (MODEL.md).
#[test]
fn fibres_are_optimal_in_the_reference_posture() {
    let m = model();
    let mut d = m.create_data::<f64>();
    let deg = PI / 180.0;
    let mut qref = Vec::new();
    for s in ["r", "l"] {
        qref.push((format!("hip_flexion_{s}"), 10.0 * deg));
        qref.push((format!("knee_angle_{s}"), -30.0 * deg));
        qref.push((format!("ankle_angle_{s}"), -5.0 * deg));
    }
    let qref: Vec<(&str, f64)> = qref.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    m.muscle_lengths(&mut d, &q_of(&m, &qref));
    for (i, mu) in m.muscles.muscles.iter().enumerate() {
        let o = mu.rigid(1.0, d.lengths[i], 0.0);
        assert!(
            (o.norm_fiber_length - 1.0).abs() < 2e-4,
            "{}: {}",
            mu.name(),
            o.norm_fiber_length
        );
    }
    let deg = PI / 180.0;
    for mu in m
        .muscles
        .muscles
        .iter()
        .filter(|x| x.name().ends_with("_r"))
    {
        let i = m.muscle_index(mu.name()).unwrap();
        let (mut lo, mut hi) = (f64::MAX, f64::MIN);
        for h in [-20.0, 0.0, 30.0] {
            for k in [-70.0, -30.0, 0.0] {
                for a in [-20.0, 0.0, 10.0] {
                    let q = q_of(
                        &m,
                        &[
                            ("hip_flexion_r", h * deg),
                            ("knee_angle_r", k * deg),
                            ("ankle_angle_r", a * deg),
                        ],
                    );
                    m.muscle_lengths(&mut d, &q);
                    let l = mu.rigid(1.0, d.lengths[i], 0.0).norm_fiber_length;
                    (lo, hi) = (lo.min(l), hi.max(l));
                }
            }
        }
        eprintln!("{}: normalised fibre length {lo:.2}..{hi:.2} over hip -20..30, knee -70..0, ankle -20..10 deg", mu.name());
    }
}

/// Exact (dual-number) moment arms equal central differences of the path lengths.
#[test]
fn moment_arms_match_numdiff_of_lengths() {
    let m = model();
    let (nq, nm) = (m.nq(), m.nm());
    let deg = PI / 180.0;
    let q = q_of(
        &m,
        &[
            ("hip_flexion_r", 25.0 * deg),
            ("knee_angle_r", -40.0 * deg),
            ("ankle_angle_r", 8.0 * deg),
            ("hip_flexion_l", -10.0 * deg),
            ("knee_angle_l", -5.0 * deg),
            ("ankle_angle_l", -15.0 * deg),
            ("pelvis_tilt", 0.1),
        ],
    );
    let mut dd = m.create_data::<num_dual::Dual64>();
    let (mut l, mut r) = (vec![0.0; nm], vec![0.0; nm * nq]);
    m.moment_arms(&mut dd, &q, &mut l, &mut r);
    let mut d = m.create_data::<f64>();
    for i in 0..nm {
        let g = sinew::numdiff::gradient(
            |x| {
                m.muscle_lengths(&mut d, x);
                d.lengths[i]
            },
            &q,
        );
        for j in 0..nq {
            assert!(
                (r[i * nq + j] + g[j]).abs() < 1e-6,
                "muscle {i} coordinate {j}: {} vs {}",
                r[i * nq + j],
                -g[j]
            );
        }
    }
}

/// The documented option: the same file with compliant tendons loads and has them.
#[test]
fn compliant_tendon_option_loads() {
    let p =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/gait2d/gait2d.model.toml");
    let text = std::fs::read_to_string(&p)
        .unwrap()
        .replace("tendon = \"rigid\"", "tendon = \"compliant\"");
    let m = file::parse(&text, &p).unwrap();
    assert!(m
        .muscles
        .muscles
        .iter()
        .all(|x| x.params.tendon == sinew::model::muscle::TendonModel::CompliantTendonForce));
}
