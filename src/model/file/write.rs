//! [`Model`] → model-file TOML. Every float is written with Rust's shortest round-trip
//! formatting (`{:?}`), so loading the text gives back the same `f64`s bit for bit; frames are
//! written as rotation matrices (not Euler angles) and DGF tendons as `tendon_stiffness` (kT),
//! for the same reason. Custom joints are written with all six axes.

use super::ModelFileError;
use crate::model::contact::HalfSpace;
use crate::model::function::Function;
use crate::model::muscle::activation::ActivationKind;
use crate::model::muscle::curves::CurveModel;
use crate::model::muscle::path::{CoordinateDriven, MusclePath, PathPoint};
use crate::model::muscle::{DampingInversion, TendonModel};
use crate::model::skeleton::{JointModel, Offset, TransformAxis};
use crate::model::Model;
use nalgebra::{Matrix3, Vector3};
use std::fmt::Write as _;
use std::path::Path;

/// Write `model` to `path` (`header` becomes leading `#` comment lines).
pub fn write(model: &Model, path: &Path, header: &str) -> Result<(), ModelFileError> {
    let text = to_toml(model, header).map_err(|message| ModelFileError::Invalid {
        path: path.into(),
        message,
    })?;
    std::fs::write(path, text).map_err(|source| ModelFileError::Io {
        path: path.into(),
        source,
    })
}

fn f(x: f64) -> String {
    format!("{x:?}")
}

fn arr(xs: &[f64]) -> String {
    let v: Vec<String> = xs.iter().map(|x| f(*x)).collect();
    format!("[{}]", v.join(", "))
}

fn v3(v: &Vector3<f64>) -> String {
    arr(v.as_slice())
}

fn s(x: &str) -> String {
    serde_json::to_string(x).expect("strings serialise")
}

/// The model as model-file text. Fails for what the format cannot hold (polynomial paths).
pub fn to_toml(m: &Model, header: &str) -> Result<String, String> {
    let mut o = String::new();
    for l in header.lines() {
        let _ = writeln!(o, "# {l}");
    }
    let g = m.skeleton.gravity();
    let _ = writeln!(o, "[model]\nname = {}\ngravity = {}\n", s(&m.name), v3(&g));
    skeleton(m, &mut o);
    let qname = q_names(m);
    for (mu, p) in m.muscles.muscles.iter().zip(&m.paths) {
        muscle(m, mu, p, &qname, &mut o)?;
    }
    let cname = |i: usize| s(&m.skeleton.coordinates()[i].name);
    for a in &m.actuators {
        let b = a.control_bounds;
        let _ = writeln!(
            o,
            "[[actuator]]\nname = {}\ncoordinate = {}\noptimal_force = {}\ncontrol_bounds = {}\n",
            s(&a.name),
            cname(a.coordinate),
            f(a.optimal_force),
            arr(&[b.0, b.1])
        );
    }
    contacts(m, &mut o);
    for l in &m.limits {
        let p = l.params();
        let _ = writeln!(
            o,
            "[[limit]]\ncoordinate = {}\nupper_limit = {}\nlower_limit = {}\nupper_stiffness = {}\nlower_stiffness = {}\ndamping = {}\ntransition = {}\n",
            cname(l.coordinate_index()),
            f(p.upper_limit),
            f(p.lower_limit),
            f(p.upper_stiffness),
            f(p.lower_stiffness),
            f(p.damping),
            f(p.transition)
        );
    }
    Ok(o)
}

/// Coordinate name per `q` index (empty for quaternion slots).
fn q_names(m: &Model) -> Vec<String> {
    let sk = &m.skeleton;
    let mut names = vec![String::new(); sk.nq()];
    for b in 1..sk.n_bodies() {
        let (qs, nq, vs, nv) = sk.joint_range(b);
        if nq == nv {
            for k in 0..nv {
                names[qs + k] = sk.coordinates()[vs + k].name.clone();
            }
        }
    }
    names
}

fn frame(o: &Offset) -> String {
    let mut t = format!("{{ translation = {}", v3(&o.translation));
    if o.rotation != Matrix3::identity() {
        let rows: Vec<String> = (0..3)
            .map(|i| arr(&[o.rotation[(i, 0)], o.rotation[(i, 1)], o.rotation[(i, 2)]]))
            .collect();
        let _ = write!(t, ", rotation = [{}]", rows.join(", "));
    }
    t + " }"
}

fn skeleton(m: &Model, o: &mut String) {
    let sk = &m.skeleton;
    for b in 1..sk.n_bodies() {
        let body = sk.body(b);
        let i = &body.inertia;
        let _ = writeln!(
            o,
            "[[body]]\nname = {}\nmass = {}\ncom = {}\ninertia = {}\n",
            s(&body.name),
            f(body.mass),
            v3(&body.com),
            arr(&[
                i[(0, 0)],
                i[(1, 1)],
                i[(2, 2)],
                i[(0, 1)],
                i[(0, 2)],
                i[(1, 2)]
            ])
        );
    }
    for b in 1..sk.n_bodies() {
        joint(m, b, o);
    }
}

/// One `[[joint]]` table (the joint moving body `b`).
fn joint(m: &Model, b: usize, o: &mut String) {
    let sk = &m.skeleton;
    {
        let n = &sk.nodes[b];
        let (kind, axis_line) = match &n.joint {
            JointModel::Weld => ("weld", String::new()),
            JointModel::Revolute(a) => ("pin", format!("\naxis = {}", v3(a))),
            JointModel::Prismatic(a) => ("slider", format!("\naxis = {}", v3(a))),
            JointModel::Ball => ("ball", String::new()),
            JointModel::Free => ("free", String::new()),
            JointModel::Custom(..) => ("custom", String::new()),
        };
        let _ = writeln!(o, "[[joint]]\nname = {}\ntype = \"{kind}\"{axis_line}\nparent = {}\nchild = {}\nparent_frame = {}\nchild_frame = {}", s(&n.joint_name), s(&sk.body(n.parent).name), s(&n.body.name), frame(&n.parent_offset), frame(&n.child_offset));
        let (_, _, vs, nv) = sk.joint_range(b);
        let _ = writeln!(o, "coordinates = [");
        for c in &sk.coordinates()[vs..vs + nv] {
            let _ = writeln!(
                o,
                "  {{ name = {}, range = {}, default = {}, locked = {}, clamped = {} }},",
                s(&c.name),
                arr(&[c.range.0, c.range.1]),
                f(c.default_value),
                c.locked,
                c.clamped
            );
        }
        let _ = writeln!(o, "]");
        if let JointModel::Custom(t, _) = &n.joint {
            let names: Vec<&str> = sk.coordinates()[vs..vs + nv]
                .iter()
                .map(|c| c.name.as_str())
                .collect();
            for (key, axes) in [
                ("rotations", &t.rotations),
                ("translations", &t.translations),
            ] {
                let _ = writeln!(o, "{key} = [");
                for a in axes.iter() {
                    let _ = writeln!(o, "  {},", axis(a, &names));
                }
                let _ = writeln!(o, "]");
            }
        }
        o.push('\n');
    }
}

fn axis(a: &TransformAxis, names: &[&str]) -> String {
    let c = a
        .coordinate
        .map_or(String::new(), |c| format!(", coordinate = {}", s(names[c])));
    format!(
        "{{ axis = {}{c}, function = {} }}",
        v3(&a.axis),
        function(&a.function)
    )
}

fn function(fun: &Function) -> String {
    match fun {
        Function::Constant(v) => format!("{{ type = \"constant\", value = {} }}", f(*v)),
        Function::Linear { slope, intercept } => format!(
            "{{ type = \"linear\", slope = {}, intercept = {} }}",
            f(*slope),
            f(*intercept)
        ),
        Function::Spline(sp) => format!(
            "{{ type = \"spline\", x = {}, y = {} }}",
            arr(sp.x()),
            arr(sp.y())
        ),
        Function::PiecewiseLinear(p) => format!(
            "{{ type = \"piecewise-linear\", x = {}, y = {} }}",
            arr(p.x()),
            arr(p.y())
        ),
        Function::Polynomial(c) => {
            format!("{{ type = \"polynomial\", coefficients = {} }}", arr(c))
        }
        Function::Multiplier { f: inner, scale } => format!(
            "{{ type = \"multiplier\", scale = {}, function = {} }}",
            f(*scale),
            function(inner)
        ),
    }
}

fn muscle(
    m: &Model,
    mu: &crate::model::muscle::Muscle,
    path: &MusclePath,
    qname: &[String],
    o: &mut String,
) -> Result<(), String> {
    let p = &mu.params;
    let MusclePath::Points(pp) = path else {
        return Err(format!(
            "muscle '{}': polynomial paths cannot be written to a model file",
            p.name
        ));
    };
    let (model, curves) = match &p.curves {
        CurveModel::DeGrooteFregly2016(c) => ("degroote-fregly", format!("{{ active_force_width_scale = {}, passive_fiber_strain_at_one_norm_force = {}, tendon_stiffness = {}, ignore_passive_fiber_force = {} }}", f(c.active_force_width_scale), f(c.passive_fiber_strain_at_one_norm_force), f(c.kt), c.ignore_passive_fiber_force)),
        CurveModel::Thelen2003(c) => ("thelen", format!("{{ gamma = {}, af = {}, flen = {}, kpe = {}, e0 = {}, tendon_strain_at_one_norm_force = {}, tendon_shape = {} }}", f(c.gamma), f(c.af), f(c.flen), f(c.kpe), f(c.e0), f(c.tendon_strain_at_one_norm_force), f(c.tendon_shape))),
    };
    let tendon = match p.tendon {
        TendonModel::Rigid => "rigid",
        TendonModel::CompliantTendonForce => "compliant",
        TendonModel::CompliantFiberLength => "compliant-fiber-length",
    };
    let a = &p.activation;
    let (law, smoothing) = match a.kind {
        ActivationKind::Smooth { smoothing } => (
            "smooth",
            format!("\nactivation_smoothing = {}", f(smoothing)),
        ),
        ActivationKind::Piecewise => ("piecewise", String::new()),
        ActivationKind::None => ("none", String::new()),
    };
    let inversion = match p.damping_inversion {
        DampingInversion::OpenSim => "opensim",
        DampingInversion::Exact => "exact",
    };
    let _ = writeln!(
        o,
        "[[muscle]]\nname = {}\nmodel = \"{model}\"\nmax_isometric_force = {}\noptimal_fiber_length = {}\ntendon_slack_length = {}\npennation_angle = {}\nmax_contraction_velocity = {}\nfiber_damping = {}\ndamping_inversion = \"{inversion}\"\ntendon = \"{tendon}\"\nactivation_time_constant = {}\ndeactivation_time_constant = {}\nactivation = \"{law}\"{smoothing}\nexcitation_bounds = {}\ncurves = {curves}\npath = [",
        s(&p.name),
        f(p.max_isometric_force),
        f(p.optimal_fiber_length),
        f(p.tendon_slack_length),
        f(p.pennation_angle_at_optimal),
        f(p.max_contraction_velocity),
        f(p.fiber_damping),
        f(a.activation_time_constant),
        f(a.deactivation_time_constant),
        arr(&[a.min_excitation, a.max_excitation])
    );
    for pt in &pp.points {
        let _ = writeln!(o, "  {},", point(m, pt, qname));
    }
    let _ = writeln!(o, "]\n");
    Ok(())
}

/// One path point as an inline table.
fn point(m: &Model, pt: &PathPoint, qname: &[String]) -> String {
    let body = |b: usize| s(&m.skeleton.body(b).name);
    match pt {
        PathPoint::Fixed { body: b, location } => {
            format!("{{ body = {}, location = {} }}", body(*b), v3(location))
        }
        PathPoint::Conditional {
            body: b,
            location,
            coordinate,
            range,
        } => format!(
            "{{ body = {}, location = {}, coordinate = {}, range = {} }}",
            body(*b),
            v3(location),
            s(&qname[*coordinate]),
            arr(&[range.0, range.1])
        ),
        PathPoint::Moving { body: b, location } => {
            let c: Vec<String> = location.iter().map(|c| moving(c, qname)).collect();
            format!("{{ body = {}, moving = [{}] }}", body(*b), c.join(", "))
        }
    }
}

fn moving(c: &CoordinateDriven, qname: &[String]) -> String {
    if c.function.is_constant() {
        return format!("{{ function = {} }}", function(&c.function));
    }
    format!(
        "{{ coordinate = {}, function = {} }}",
        s(&qname[c.coordinate]),
        function(&c.function)
    )
}

fn contacts(m: &Model, o: &mut String) {
    let mut planes: Vec<HalfSpace> = Vec::new();
    for c in &m.contacts {
        if !planes.contains(&c.plane) {
            planes.push(c.plane);
        }
    }
    for (k, p) in planes.iter().enumerate() {
        let _ = writeln!(
            o,
            "[[ground]]\nname = \"plane{k}\"\npoint = {}\nnormal = {}\n",
            v3(&p.point),
            v3(&p.normal)
        );
    }
    for c in &m.contacts {
        let k = planes
            .iter()
            .position(|p| *p == c.plane)
            .expect("collected");
        let p = &c.params;
        let _ = writeln!(
            o,
            "[[contact]]\nname = {}\nbody = {}\ncenter = {}\nradius = {}\nground = \"plane{k}\"\nstiffness = {}\ndissipation = {}\nstatic_friction = {}\ndynamic_friction = {}\nviscous_friction = {}\ntransition_velocity = {}\nconstant_contact_force = {}\nhertz_smoothing = {}\nhunt_crossley_smoothing = {}\n",
            s(&c.name),
            s(&m.skeleton.body(c.body).name),
            v3(&c.center),
            f(c.radius),
            f(p.stiffness),
            f(p.dissipation),
            f(p.static_friction),
            f(p.dynamic_friction),
            f(p.viscous_friction),
            f(p.transition_velocity),
            f(p.constant_contact_force),
            f(p.hertz_smoothing),
            f(p.hunt_crossley_smoothing)
        );
    }
}
