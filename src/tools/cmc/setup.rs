//! OpenSim CMC input files: the `CMCTool` setup (`walk_Setup_CMC.xml`), its tracking tasks
//! (`CMC_TaskSet` of `CMC_Joint`s) and control constraints (`ControlSet` of `ControlLinear`s).
//! Relative paths are resolved from the setup file's folder, as OpenSim does; empty elements
//! and `Unassigned` mean "not given".
//!
//! Read but not used: `optimizer_algorithm`, `numerical_derivative_step_size`,
//! `optimization_convergence_tolerance`, `optimizer_max_iterations` (sinew's per-interval
//! problem is a QP solved by Clarabel with its own tolerances), `desired_points_file`,
//! `rra_controls_file`, analyses and controllers (reported in [`CmcSetup::notes`]).

use super::CmcError;
use roxmltree::Node;
use std::path::{Path, PathBuf};

/// One `CMC_Joint` task: track coordinate `coordinate` with gains `kp` (1/s²), `kv` (1/s).
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    /// Task name.
    pub name: String,
    /// Coordinate tracked.
    pub coordinate: String,
    /// Relative weight (used by OpenSim's slow target only; kept for reports).
    pub weight: f64,
    /// Position gain kp.
    pub kp: f64,
    /// Velocity gain kv.
    pub kv: f64,
}

/// Bounds on one control from a `ControlSet` (`default_min`/`default_max`).
#[derive(Clone, Debug, PartialEq)]
pub struct ControlBound {
    /// Actuator name (the control name without its `.excitation` suffix).
    pub actuator: String,
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
}

/// A parsed `CMCTool` setup with absolute paths.
#[derive(Clone, Debug, PartialEq)]
pub struct CmcSetup {
    /// Tool name (prefix of the output files).
    pub name: String,
    /// `.osim` model.
    pub model_file: PathBuf,
    /// Actuator (reserve) files appended to the model's forces.
    pub force_set_files: Vec<PathBuf>,
    /// `replace_force_set` (unsupported when true: the muscles would disappear).
    pub replace_force_set: bool,
    /// Results folder.
    pub results_directory: PathBuf,
    /// Time range (s).
    pub initial_time: f64,
    /// End time (s).
    pub final_time: f64,
    /// ExternalLoads XML.
    pub external_loads_file: Option<PathBuf>,
    /// Desired kinematics `.sto`/`.mot`.
    pub desired_kinematics_file: PathBuf,
    /// Tasks XML.
    pub task_set_file: PathBuf,
    /// Control constraints XML.
    pub constraints_file: Option<PathBuf>,
    /// Low-pass cutoff of the desired kinematics (Hz); `None` = no filtering.
    pub lowpass_cutoff: Option<f64>,
    /// Control interval Δt (s), `cmc_time_window`.
    pub time_window: f64,
    /// `use_fast_optimization_target`.
    pub use_fast_target: bool,
    /// Integrator tolerances and limits.
    pub integrator: super::integrator::IntegratorSettings,
    /// Things read but not acted on.
    pub notes: Vec<String>,
}

fn err(path: &Path, message: String) -> CmcError {
    CmcError::Setup {
        file: path.display().to_string(),
        message,
    }
}

fn child<'a>(n: Node<'a, 'a>, tag: &str) -> Option<&'a str> {
    n.children()
        .find(|c| c.has_tag_name(tag))
        .and_then(|c| c.text())
        .map(str::trim)
        .filter(|s| !s.is_empty() && *s != "Unassigned")
}

fn number(path: &Path, n: Node, tag: &str, default: f64) -> Result<f64, CmcError> {
    match child(n, tag) {
        None => Ok(default),
        Some("Inf" | "inf" | "+Inf") => Ok(f64::INFINITY),
        Some("-Inf" | "-inf") => Ok(f64::NEG_INFINITY),
        Some(t) => t
            .parse()
            .map_err(|_| err(path, format!("<{tag}> '{t}' is not a number"))),
    }
}

fn read_doc(path: &Path) -> Result<String, CmcError> {
    std::fs::read_to_string(path).map_err(|e| err(path, e.to_string()))
}

impl CmcSetup {
    /// Read a `CMCTool` setup file.
    pub fn read(path: &Path) -> Result<Self, CmcError> {
        let text = read_doc(path)?;
        let doc = roxmltree::Document::parse(&text)
            .map_err(|e| err(path, format!("malformed XML: {e}")))?;
        let tool = doc
            .descendants()
            .find(|n| n.has_tag_name("CMCTool"))
            .ok_or_else(|| err(path, "no <CMCTool> element".into()))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let file = |tag: &str| child(tool, tag).map(|f| dir.join(f));
        let need = |tag: &str| file(tag).ok_or_else(|| err(path, format!("<{tag}> is missing")));
        let flag = |tag: &str, default: bool| child(tool, tag).map_or(default, |t| t == "true");
        let cutoff = number(path, tool, "lowpass_cutoff_frequency", -1.0)?;
        let mut notes = Vec::new();
        for tag in ["desired_points_file", "rra_controls_file"] {
            if let Some(f) = child(tool, tag) {
                notes.push(format!("<{tag}> '{f}' is not used by sinew"));
            }
        }
        let s = CmcSetup {
            name: tool.attribute("name").unwrap_or("cmc").to_string(),
            model_file: need("model_file")?,
            force_set_files: child(tool, "force_set_files")
                .map(|t| t.split_whitespace().map(|f| dir.join(f)).collect())
                .unwrap_or_default(),
            replace_force_set: flag("replace_force_set", false),
            results_directory: dir.join(child(tool, "results_directory").unwrap_or("Results")),
            initial_time: number(path, tool, "initial_time", 0.0)?,
            final_time: number(path, tool, "final_time", 1.0)?,
            external_loads_file: file("external_loads_file"),
            desired_kinematics_file: need("desired_kinematics_file")?,
            task_set_file: need("task_set_file")?,
            constraints_file: file("constraints_file"),
            lowpass_cutoff: (cutoff >= 0.0).then_some(cutoff),
            time_window: number(path, tool, "cmc_time_window", 0.01)?,
            use_fast_target: flag("use_fast_optimization_target", true),
            integrator: super::integrator::IntegratorSettings {
                rtol: number(path, tool, "integrator_error_tolerance", 1e-5)?,
                atol: number(path, tool, "integrator_error_tolerance", 1e-5)?,
                min_step: number(path, tool, "minimum_integrator_step_size", 1e-8)?,
                max_step: number(path, tool, "maximum_integrator_step_size", 1.0)?,
                max_steps: number(path, tool, "maximum_number_of_integrator_steps", 20000.0)?
                    as usize,
            },
            notes,
        };
        s.validate(path)?;
        Ok(s)
    }

    fn validate(&self, path: &Path) -> Result<(), CmcError> {
        if !(self.final_time > self.initial_time) {
            return Err(err(
                path,
                format!(
                    "final_time {} must exceed initial_time {}",
                    self.final_time, self.initial_time
                ),
            ));
        }
        if !(self.time_window > 0.0 && self.time_window.is_finite()) {
            return Err(err(
                path,
                format!("cmc_time_window must be > 0, got {}", self.time_window),
            ));
        }
        if self.replace_force_set {
            return Err(err(
                path,
                "replace_force_set = true would remove the muscles; not supported".into(),
            ));
        }
        Ok(())
    }
}

/// Read the enabled `CMC_Joint` tasks of a `CMC_TaskSet` file. Other task kinds are errors
/// naming them (sinew tracks coordinates only).
pub fn read_tasks(path: &Path) -> Result<Vec<Task>, CmcError> {
    let text = read_doc(path)?;
    let doc =
        roxmltree::Document::parse(&text).map_err(|e| err(path, format!("malformed XML: {e}")))?;
    let objects = doc
        .descendants()
        .find(|n| n.has_tag_name("CMC_TaskSet"))
        .and_then(|s| s.children().find(|c| c.has_tag_name("objects")))
        .ok_or_else(|| err(path, "no <CMC_TaskSet><objects> element".into()))?;
    let mut tasks = Vec::new();
    for n in objects.children().filter(|c| c.is_element()) {
        let name = n.attribute("name").unwrap_or("").to_string();
        if !n.has_tag_name("CMC_Joint") {
            return Err(err(
                path,
                format!(
                    "task '{name}': {} is not supported (only CMC_Joint)",
                    n.tag_name().name()
                ),
            ));
        }
        if child(n, "on") == Some("false") {
            continue;
        }
        let first = |tag: &str| -> Result<f64, CmcError> {
            let t = child(n, tag)
                .ok_or_else(|| err(path, format!("task '{name}': <{tag}> missing")))?;
            t.split_whitespace()
                .next()
                .and_then(|w| w.parse().ok())
                .ok_or_else(|| {
                    err(
                        path,
                        format!("task '{name}': <{tag}> '{t}' is not a number"),
                    )
                })
        };
        tasks.push(Task {
            coordinate: child(n, "coordinate").unwrap_or(&name).to_string(),
            weight: first("weight").unwrap_or(1.0),
            kp: first("kp")?,
            kv: first("kv")?,
            name,
        });
    }
    Ok(tasks)
}

/// Read `default_min`/`default_max` of every `ControlLinear` of a `ControlSet` file.
pub fn read_control_bounds(path: &Path) -> Result<Vec<ControlBound>, CmcError> {
    let text = read_doc(path)?;
    let doc =
        roxmltree::Document::parse(&text).map_err(|e| err(path, format!("malformed XML: {e}")))?;
    let mut out = Vec::new();
    for n in doc
        .descendants()
        .filter(|n| n.has_tag_name("ControlLinear"))
    {
        let name = n.attribute("name").unwrap_or("");
        out.push(ControlBound {
            actuator: name.trim_end_matches(".excitation").to_string(),
            min: number(path, n, "default_min", 0.0)?,
            max: number(path, n, "default_max", 1.0)?,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_setup_tasks_and_constraints() {
        let dir = std::env::temp_dir().join(format!("sinew-cmcsetup-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let setup = "<OpenSimDocument><CMCTool name='w'><model_file> ../m.osim </model_file>\
            <force_set_files>a.xml b.xml</force_set_files><initial_time>0.6</initial_time>\
            <final_time>1.9</final_time><desired_kinematics_file>q.sto</desired_kinematics_file>\
            <task_set_file>t.xml</task_set_file><constraints_file /><external_loads_file>g.xml\
            </external_loads_file><lowpass_cutoff_frequency>-1</lowpass_cutoff_frequency>\
            <cmc_time_window>0.005</cmc_time_window><integrator_error_tolerance>1e-005\
            </integrator_error_tolerance></CMCTool></OpenSimDocument>";
        std::fs::write(dir.join("s.xml"), setup).unwrap();
        let s = CmcSetup::read(&dir.join("s.xml")).unwrap();
        assert_eq!(s.model_file, dir.join("../m.osim"));
        assert_eq!(s.force_set_files, [dir.join("a.xml"), dir.join("b.xml")]);
        assert_eq!(
            (s.initial_time, s.final_time, s.time_window),
            (0.6, 1.9, 0.005)
        );
        assert_eq!((s.lowpass_cutoff, s.constraints_file.clone()), (None, None));
        assert_eq!(s.integrator.rtol, 1e-5);
        let tasks = "<OpenSimDocument><CMC_TaskSet><objects><CMC_Joint name='knee'><on>true</on>\
            <weight> 2 </weight><kp> 100 </kp><kv> 20 </kv><coordinate>knee_r</coordinate>\
            </CMC_Joint><CMC_Joint name='off'><on>false</on></CMC_Joint></objects></CMC_TaskSet>\
            </OpenSimDocument>";
        std::fs::write(dir.join("t.xml"), tasks).unwrap();
        let t = read_tasks(&dir.join("t.xml")).unwrap();
        assert_eq!(t.len(), 1);
        assert_eq!(
            (t[0].coordinate.as_str(), t[0].kp, t[0].kv, t[0].weight),
            ("knee_r", 100.0, 20.0, 2.0)
        );
        std::fs::write(
            dir.join("bad.xml"),
            tasks.replace("<kp> 100 </kp>", "<kp>x</kp>"),
        )
        .unwrap();
        let e = read_tasks(&dir.join("bad.xml")).unwrap_err().to_string();
        assert!(e.contains("task 'knee'") && e.contains("<kp>"), "{e}");
        let c = "<OpenSimDocument><ControlSet><objects><ControlLinear name='soleus_r.excitation'>\
            <default_min>0.02</default_min><default_max>0.5</default_max></ControlLinear>\
            </objects></ControlSet></OpenSimDocument>";
        std::fs::write(dir.join("c.xml"), c).unwrap();
        let b = read_control_bounds(&dir.join("c.xml")).unwrap();
        assert_eq!(
            b,
            [ControlBound {
                actuator: "soleus_r".into(),
                min: 0.02,
                max: 0.5
            }]
        );
        std::fs::write(dir.join("s2.xml"), setup.replace("1.9", "0.1")).unwrap();
        let e = CmcSetup::read(&dir.join("s2.xml")).unwrap_err().to_string();
        assert!(e.contains("final_time"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
