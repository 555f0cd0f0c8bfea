//! sinew vs OpenSim 4.6 on both shared models. Fixtures: tests/data/osim/*.csv, written by
//! tests/oracle/osim_oracle.py (see its docstring). Tolerances (issue 5): lengths and moment
//! arms 1e-6 m; mass matrix and inverse dynamics 1e-6 relative with a 1e-6 absolute floor;
//! muscle outputs and contact forces 1e-6 relative (1e-6 absolute floor).
#![cfg(feature = "osim")]

#[path = "common/shared.rs"]
mod shared;

use sinew::model::import::osim::load_osim;
use sinew::model::muscle::TendonModel;
use sinew::model::Model;
use std::collections::HashMap;

struct Table {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Table {
    fn read(name: &str) -> Table {
        let p = format!("{}/tests/data/osim/{name}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{p}: {e}"));
        let mut lines = text.lines();
        let header = lines
            .next()
            .unwrap()
            .split(',')
            .map(str::to_string)
            .collect();
        let rows = lines
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        Table { header, rows }
    }
    fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    }
}

/// Worst error of one quantity: max |a − b| / max(1, |b|)·… expressed as excess over tolerance.
#[derive(Default)]
struct Worst {
    abs: f64,
    rel: f64,
    at: String,
}

impl Worst {
    /// Record; returns false when |a − b| > tol · max(|b|, floor/tol).
    fn check(
        &mut self,
        sinew: f64,
        osim: f64,
        rel_tol: f64,
        abs_floor: f64,
        what: impl Fn() -> String,
    ) -> bool {
        let e = (sinew - osim).abs();
        let scale = osim.abs().max(abs_floor / rel_tol);
        if e / scale > self.rel {
            self.rel = e / scale;
            self.abs = e;
            self.at = what();
        }
        e <= rel_tol * scale
    }
}

struct States {
    q: Vec<Vec<f64>>,
    u: Vec<Vec<f64>>,
    udot: Vec<Vec<f64>>,
    t: Table,
}

fn states(m: &Model, tag: &str) -> States {
    let t = Table::read(&format!("{tag}_states.csv"));
    let names: Vec<String> = m
        .skeleton
        .coordinates()
        .iter()
        .map(|c| c.name.clone())
        .collect();
    let pick = |p: &str| -> Vec<Vec<f64>> {
        let cols: Vec<usize> = names.iter().map(|n| t.col(&format!("{p}:{n}"))).collect();
        t.rows
            .iter()
            .map(|r| cols.iter().map(|&c| r[c]).collect())
            .collect()
    };
    States {
        q: pick("q"),
        u: pick("u"),
        udot: pick("udot"),
        t,
    }
}

fn model(tag: &str, rel: &str) -> Option<Model> {
    let _ = tag;
    let p = shared::shared(rel)?;
    Some(load_osim(&p).unwrap_or_else(|e| panic!("{e}")))
}

fn geometry_and_dynamics(m: &Model, tag: &str) {
    let s = states(m, tag);
    let (nq, nm) = (m.nq(), m.nm());
    let lt = Table::read(&format!("{tag}_lengths.csv"));
    let rt = Table::read(&format!("{tag}_moment_arms.csv"));
    let mt = Table::read(&format!("{tag}_mass_matrix.csv"));
    let it = Table::read(&format!("{tag}_id.csv"));
    let mut dd = m.create_data::<num_dual::Dual64>();
    let mut d = m.create_data::<f64>();
    let (mut len, mut r) = (vec![0.0; nm], vec![0.0; nm * nq]);
    let coords: Vec<&str> = m
        .skeleton
        .coordinates()
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    let muscles: Vec<&str> = m.muscles.muscles.iter().map(|x| x.name()).collect();
    let (mut wl, mut wr, mut wm, mut wi) = Default::default();
    let mut ok = true;
    for (k, q) in s.q.iter().enumerate() {
        m.moment_arms(&mut dd, q, &mut len, &mut r);
        for (i, mu) in muscles.iter().enumerate() {
            let o = lt.rows[k][lt.col(mu)];
            ok &= Worst::check(&mut wl, len[i], o, 1e-300, 1e-6, || {
                format!("{mu} state {k}")
            });
            for (j, c) in coords.iter().enumerate() {
                let o = rt.rows[k][rt.col(&format!("{mu}|{c}"))];
                ok &= Worst::check(&mut wr, r[i * nq + j], o, 1e-300, 1e-6, || {
                    format!("{mu}|{c} state {k}")
                });
            }
        }
        let mm = m.skeleton.mass_matrix(&mut d.skeleton, q).clone();
        for i in 0..nq {
            for j in i..nq {
                let o = mt.rows[k][mt.col(&format!("M|{}|{}", coords[i], coords[j]))];
                ok &= Worst::check(&mut wm, mm[(i, j)], o, 1e-6, 1e-6, || {
                    format!("M[{},{}] state {k}", coords[i], coords[j])
                });
            }
        }
        m.inverse_dynamics(&mut d, q, &s.u[k], &s.udot[k]);
        for (j, c) in coords.iter().enumerate() {
            let o = it.rows[k][it.col(c)];
            ok &= Worst::check(&mut wi, d.tau[j], o, 1e-6, 1e-6, || {
                format!("{c} state {k}")
            });
        }
    }
    for (n, w) in [("length (m)", &wl), ("moment arm (m)", &wr)] {
        println!("{tag} worst {n}: abs {:.3e} at {}", w.abs, w.at);
    }
    for (n, w) in [("mass matrix", &wm), ("inverse dynamics", &wi)] {
        println!(
            "{tag} worst {n}: abs {:.3e}, rel {:.3e} at {}",
            w.abs, w.rel, w.at
        );
    }
    assert!(
        ok,
        "{tag}: some geometry/dynamics values exceed tolerance (see worst errors above)"
    );
}

fn muscles(m: &Model, tag: &str) {
    let s = states(m, tag);
    let (nq, nm) = (m.nq(), m.nm());
    let t = Table::read(&format!("{tag}_muscle.csv"));
    let mut dd = m.create_data::<num_dual::Dual64>();
    let (mut len, mut r) = (vec![0.0; nm], vec![0.0; nm * nq]);
    let mut worst: HashMap<&str, Worst> = HashMap::new();
    let mut ok = true;
    for (k, q) in s.q.iter().enumerate() {
        m.moment_arms(&mut dd, q, &mut len, &mut r);
        for (i, mu) in m.muscles.muscles.iter().enumerate() {
            let vmt: f64 = -(0..nq).map(|j| r[i * nq + j] * s.u[k][j]).sum::<f64>();
            let a = s.t.rows[k][s.t.col(&format!("a:{}", mu.name()))];
            let ft = s.t.rows[k][s.t.col(&format!("ft:{}", mu.name()))];
            let o = match mu.params.tendon {
                TendonModel::Rigid => mu.rigid(a, len[i], vmt),
                _ => mu.tendon_force_explicit(a, ft, len[i], vmt).0,
            };
            let ours = [
                ("tendon_force", o.tendon_force),
                ("fiber_length", o.fiber_length),
                ("fiber_velocity", o.fiber_velocity),
                ("active_fiber_force", o.active_fiber_force),
            ];
            for (q_name, v) in ours {
                let ref_v = t.rows[k][t.col(&format!("{}|{q_name}", mu.name()))];
                let w = worst.entry(q_name).or_default();
                ok &= w.check(v, ref_v, 1e-6, 1e-6, || format!("{} state {k}", mu.name()));
            }
        }
    }
    for (n, w) in &worst {
        println!(
            "{tag} worst {n}: abs {:.3e}, rel {:.3e} at {}",
            w.abs, w.rel, w.at
        );
    }
    assert!(ok, "{tag}: muscle outputs exceed tolerance");
}

/// Bhargava et al. (2004) smoothed metabolic rates against OpenSim's
/// `Bhargava2004SmoothedMuscleMetabolics` (use_smoothing, both shortening-heat forms) at the
/// sampled states with random excitations (tests/oracle/metabolics_oracle.py): per muscle and
/// the whole-body total with the basal rate, 1e-6 relative with a 1e-6 W floor.
fn metabolics(m: &Model, tag: &str) {
    use sinew::model::muscle::metabolics::Bhargava2004;
    let s = states(m, tag);
    let (nq, nm) = (m.nq(), m.nm());
    let t = Table::read(&format!("{tag}_metabolics.csv"));
    let mut dd = m.create_data::<num_dual::Dual64>();
    let (mut len, mut r) = (vec![0.0; nm], vec![0.0; nm * nq]);
    let mut worst = Worst::default();
    let mut ok = true;
    let mut nonzero = 0;
    for (variant, force_dependent) in [("default", false), ("force_dependent", true)] {
        let mut met = Bhargava2004::new(m.muscles.muscles.iter().map(|mu| &mu.params));
        met.force_dependent_shortening = force_dependent;
        for (k, q) in s.q.iter().enumerate() {
            m.moment_arms(&mut dd, q, &mut len, &mut r);
            let mut total = met.basal_rate(m.skeleton.total_mass());
            for (i, mu) in m.muscles.muscles.iter().enumerate() {
                let vmt: f64 = -(0..nq).map(|j| r[i * nq + j] * s.u[k][j]).sum::<f64>();
                let a = s.t.rows[k][s.t.col(&format!("a:{}", mu.name()))];
                let ft = s.t.rows[k][s.t.col(&format!("ft:{}", mu.name()))];
                let e = t.rows[k][t.col(&format!("e:{}", mu.name()))];
                let o = match mu.params.tendon {
                    TendonModel::Rigid => mu.rigid(a, len[i], vmt),
                    _ => mu.tendon_force_explicit(a, ft, len[i], vmt).0,
                };
                let rate = met.rates(i, e, &o, mu.params.max_isometric_force).total;
                total += rate;
                let want = t.rows[k][t.col(&format!("{variant}|{}", mu.name()))];
                nonzero += usize::from(want.abs() > 1.0);
                ok &= worst.check(rate, want, 1e-6, 1e-6, || {
                    format!("{variant} {} state {k}", mu.name())
                });
            }
            let want = t.rows[k][t.col(&format!("{variant}|total"))];
            ok &= worst.check(total, want, 1e-6, 1e-6, || {
                format!("{variant} total state {k}")
            });
        }
    }
    println!(
        "{tag} worst metabolic rate: abs {:.3e} W, rel {:.3e} at {}",
        worst.abs, worst.rel, worst.at
    );
    assert!(
        nonzero > 100,
        "the fixture exercises too few active muscles ({nonzero})"
    );
    assert!(ok, "{tag}: metabolic rates exceed tolerance");
}

#[test]
fn gait2d_metabolic_rates_match_opensim() {
    if let Some(m) = model("gait2d", "opensim/example2DWalking/2D_gait.osim") {
        metabolics(&m, "gait2d");
    }
}

#[test]
fn gait2d_geometry_and_dynamics_match_opensim() {
    if let Some(m) = model("gait2d", "opensim/example2DWalking/2D_gait.osim") {
        geometry_and_dynamics(&m, "gait2d");
    }
}

#[test]
fn subject01_geometry_and_dynamics_match_opensim() {
    if let Some(m) = model("subject01", "opensim/Gait10dof18musc/subject01.osim") {
        geometry_and_dynamics(&m, "subject01");
    }
}

#[test]
fn gait2d_muscles_match_opensim() {
    if let Some(m) = model("gait2d", "opensim/example2DWalking/2D_gait.osim") {
        muscles(&m, "gait2d");
    }
}

#[test]
fn subject01_muscles_match_opensim_dgf_substitution() {
    if let Some(m) = model("subject01", "opensim/Gait10dof18musc/subject01.osim") {
        muscles(&m, "subject01");
    }
}

#[test]
fn gait2d_contact_forces_match_opensim() {
    let Some(m) = model("gait2d", "opensim/example2DWalking/2D_gait.osim") else {
        return;
    };
    let s = states(&m, "gait2d");
    let t = Table::read("gait2d_contact.csv");
    let ty = m.coordinate_index("pelvis_ty").unwrap();
    let mut d = m.create_data::<f64>();
    let mut w = Worst::default();
    let mut ok = true;
    for (k, q) in s.q.iter().enumerate() {
        let mut q = q.clone();
        q[ty] -= 0.01;
        m.contact_forces(&mut d, &q, &s.u[k]);
        for (c, f) in m.contacts.iter().zip(&d.contact_forces) {
            for (a, x) in ["x", "y", "z"].iter().enumerate() {
                let o = t.rows[k][t.col(&format!("{}|{x}", c.name))];
                ok &= w.check(f.force[a], o, 1e-6, 1e-6, || {
                    format!("{}|{x} state {k}", c.name)
                });
            }
        }
    }
    println!(
        "gait2d worst contact force: abs {:.3e}, rel {:.3e} at {}",
        w.abs, w.rel, w.at
    );
    assert!(ok, "contact forces exceed tolerance");
}

fn joint_zoo() -> Model {
    let p = format!(
        "{}/tests/data/osim/joint_zoo.osim.xml",
        env!("CARGO_MANIFEST_DIR")
    );
    load_osim(p).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn joint_zoo_geometry_and_dynamics_match_opensim() {
    geometry_and_dynamics(&joint_zoo(), "joint_zoo");
}

#[test]
fn joint_zoo_muscle_matches_opensim() {
    muscles(&joint_zoo(), "joint_zoo");
}

#[test]
fn joint_zoo_limit_force_matches_opensim() {
    let m = joint_zoo();
    let s = states(&m, "joint_zoo");
    let t = Table::read("joint_zoo_limits.csv");
    let mut w = Worst::default();
    let mut ok = true;
    for (k, q) in s.q.iter().enumerate() {
        let mut tau = vec![0.0; m.nv()];
        m.add_actuator_and_limit_forces(q, &s.u[k], &[], &mut tau);
        for l in &m.limits {
            let c = l.coordinate_index();
            let o = t.rows[k][t.col(&m.skeleton.coordinates()[c].name)];
            ok &= w.check(tau[c], o, 1e-6, 1e-6, || format!("state {k}"));
        }
    }
    println!(
        "joint_zoo worst limit force: abs {:.3e}, rel {:.3e} at {}",
        w.abs, w.rel, w.at
    );
    assert!(ok, "limit forces exceed tolerance");
}
