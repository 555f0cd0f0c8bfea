//! The inputs of an analysis file, read and checked: model, coordinates (gridded), external
//! loads, inverse-dynamics settings; errors point at the line of the offending value.

use crate::model::Model;
use crate::spec::analysis::AnalysisFile;
use crate::spec::diagnostics::line_col;
use crate::spec::SpecError;
use crate::tools::inverse_dynamics::setup::IdSetup;
use crate::tools::inverse_dynamics::IdSettings;
use crate::trajectory::external_loads::{self, ExternalLoads};
use crate::trajectory::{storage, Trajectory};
use crate::Error;
use std::path::{Path, PathBuf};

/// Resolved inputs of an analysis.
#[derive(Debug)]
pub struct Inputs {
    /// The problem file (for messages).
    pub file: PathBuf,
    /// Its text as on disk (for positions; empty if unreadable).
    pub source: String,
    /// The model.
    pub model: Model,
    /// Where it came from.
    pub model_path: PathBuf,
    /// Measured coordinates (rows off `grid_step` dropped).
    pub coordinates: Trajectory,
    /// Where they came from.
    pub coordinates_path: PathBuf,
    /// External loads.
    pub loads: Option<ExternalLoads>,
    /// Time range and cutoff.
    pub settings: IdSettings,
    /// File name of the generalised forces.
    pub id_file: String,
    /// Model coordinates without a column in the coordinates file (held at their default).
    pub missing_coordinates: Vec<String>,
}

/// `file:line:col: message` at the first occurrence of the quoted `needle` in `source`, or
/// `file: message` when it does not occur (e.g. a value set by `--set` or by the setup).
pub(crate) fn located(file: &Path, source: &str, needle: Option<&str>, message: String) -> Error {
    let at = needle.and_then(|n| {
        let q = format!("\"{n}\"");
        source
            .find(&q)
            .or_else(|| source.find(&format!("'{n}'")))
            .map(|o| o + 1)
    });
    Error::Spec(match at {
        Some(o) => {
            let (line, col) = line_col(source, o);
            SpecError::Parse {
                path: file.into(),
                line,
                col,
                message,
            }
        }
        None => SpecError::Invalid {
            path: file.into(),
            message,
        },
    })
}

/// `" (did you mean 'x'?)"` for the closest of `candidates`, or `""`.
pub(crate) fn did_you_mean<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> String {
    candidates
        .map(|c| (strsim::jaro_winkler(name, c), c))
        .filter(|(s, _)| *s > 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map_or(String::new(), |(_, c)| format!(" (did you mean '{c}'?)"))
}

impl Inputs {
    /// An error at the value `needle` of the problem file.
    pub(crate) fn at(&self, needle: &str, message: String) -> Error {
        located(&self.file, &self.source, Some(needle), message)
    }

    /// An error about the problem file as a whole.
    pub(crate) fn invalid(&self, message: String) -> Error {
        located(&self.file, &self.source, None, message)
    }

    /// Read everything the analysis file (and its `study.setup`) names.
    pub fn load(file: &Path, spec: &AnalysisFile) -> Result<Self, Error> {
        let cx = Ctx {
            file,
            source: std::fs::read_to_string(file).unwrap_or_default(),
        };
        let setup = match &spec.study.setup {
            Some(s) => {
                let p = cx.existing("study.setup", s)?;
                Some(IdSetup::read(&p).map_err(|e| cx.err(None, format!("study.setup: {e}")))?)
            }
            None => None,
        };
        // The model and the tables are independent reads: side by side (about half of the
        // load time of a whole-trial SO). Errors are reported in this order all the same.
        let (model, tables) = std::thread::scope(|sc| {
            let model = sc.spawn(|| cx.model(spec, setup.as_ref()));
            let tables = cx
                .coordinates(spec, setup.as_ref())
                .and_then(|c| Ok((c, cx.loads(spec, setup.as_ref())?)));
            (model.join().expect("model reader panicked"), tables)
        });
        let (model, model_path) = model?;
        let ((coordinates, coordinates_path), loads) = tables?;
        if let Some(l) = &loads {
            cx.check_bodies(&model, l)?;
        }
        let missing_coordinates = model
            .skeleton
            .coordinates()
            .iter()
            .filter(|c| coordinates.column_index(&c.name).is_none())
            .map(|c| c.name.clone())
            .collect();
        let id_file = spec
            .output
            .id_file
            .clone()
            .or_else(|| setup.as_ref().map(|s| s.output_gen_force_file.clone()))
            .unwrap_or_else(|| "inverse_dynamics.sto".into());
        Ok(Self {
            file: file.into(),
            settings: id_settings(spec, setup.as_ref()),
            source: cx.source,
            model,
            model_path,
            coordinates,
            coordinates_path,
            loads,
            id_file,
            missing_coordinates,
        })
    }
}

/// The problem file and its text, for resolving paths and placing errors.
struct Ctx<'a> {
    file: &'a Path,
    source: String,
}

impl Ctx<'_> {
    fn err(&self, needle: Option<&str>, m: String) -> Error {
        located(self.file, &self.source, needle, m)
    }

    /// `rel` relative to the problem file; an error at its value when it does not exist.
    fn existing(&self, key: &str, rel: &Path) -> Result<PathBuf, Error> {
        let p = self.file.parent().unwrap_or(Path::new(".")).join(rel);
        let shown = rel.display().to_string();
        if p.is_file() {
            return Ok(p);
        }
        let m = format!("{key}: file '{shown}' not found ({})", p.display());
        Err(self.err(Some(&shown), m))
    }

    /// A path the setup names (already resolved against the setup's folder).
    fn setup_file(&self, key: &str, p: &Path) -> Result<PathBuf, Error> {
        if p.is_file() {
            return Ok(p.to_path_buf());
        }
        let m = format!("study.setup {key}: file {} not found", p.display());
        Err(self.err(None, m))
    }

    fn model(
        &self,
        spec: &AnalysisFile,
        setup: Option<&IdSetup>,
    ) -> Result<(Model, PathBuf), Error> {
        let path = match (&spec.model, setup) {
            (Some(m), _) => self.existing("model.file", &m.file)?,
            (None, Some(s)) => self.setup_file("<model_file>", &s.model_file)?,
            (None, None) => unreachable!("validated"),
        };
        let model = load_model(&path).map_err(|e| {
            let shown = spec.model.as_ref().map(|m| m.file.display().to_string());
            self.err(shown.as_deref(), format!("model.file: {e}"))
        })?;
        Ok((model, path))
    }

    fn coordinates(
        &self,
        spec: &AnalysisFile,
        setup: Option<&IdSetup>,
    ) -> Result<(Trajectory, PathBuf), Error> {
        let path = match (&spec.motion.coordinates, setup) {
            (Some(c), _) => self.existing("motion.coordinates", c)?,
            (None, Some(s)) => self.setup_file("<coordinates_file>", &s.coordinates_file)?,
            (None, None) => unreachable!("validated"),
        };
        let shown = spec
            .motion
            .coordinates
            .as_ref()
            .map(|c| c.display().to_string());
        let mut t = storage::read(&path)
            .map_err(|e| self.err(shown.as_deref(), format!("motion.coordinates: {e}")))?;
        if let Some(h) = spec.motion.grid_step {
            t = on_grid(t, h);
        }
        Ok((t, path))
    }

    fn loads(
        &self,
        spec: &AnalysisFile,
        setup: Option<&IdSetup>,
    ) -> Result<Option<ExternalLoads>, Error> {
        if let Some(l) = &spec.external_loads {
            let xml = self.existing("external_loads.file", &l.file)?;
            let data = match &l.data_file {
                Some(d) => Some(self.existing("external_loads.data_file", d)?),
                None => None,
            };
            let shown = l.file.display().to_string();
            return external_loads::read_with_data(&xml, data.as_deref())
                .map(Some)
                .map_err(|e| self.err(Some(&shown), format!("external_loads: {e}")));
        }
        let Some(x) = setup.and_then(|s| s.external_loads_file.as_ref()) else {
            return Ok(None);
        };
        let xml = self.setup_file("<external_loads_file>", x)?;
        external_loads::read(&xml)
            .map(Some)
            .map_err(|e| self.err(None, format!("study.setup external loads: {e}")))
    }

    fn check_bodies(&self, model: &Model, loads: &ExternalLoads) -> Result<(), Error> {
        for f in &loads.forces {
            if model.body_index(&f.body).is_none() {
                let names = model.skeleton.nodes.iter().map(|n| n.body.name.as_str());
                return Err(self.err(
                    None,
                    format!(
                        "external_loads: force '{}' is applied to body '{}', which the model \
                         does not have{}",
                        f.name,
                        f.body,
                        did_you_mean(&f.body, names)
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// Time range and cutoff: the file's values, else the setup's.
fn id_settings(spec: &AnalysisFile, setup: Option<&IdSetup>) -> IdSettings {
    let s = setup.map(|s| s.settings).unwrap_or_default();
    IdSettings {
        lowpass_cutoff: match spec.motion.lowpass_hz {
            Some(fc) if fc > 0.0 => Some(fc),
            Some(_) => None,
            None => s.lowpass_cutoff,
        },
        time_range: spec.motion.time_range.map(|[a, b]| (a, b)).or(s.time_range),
    }
}

/// Load a model file by extension: `.toml` is a sinew model file, anything else `.osim`.
fn load_model(path: &Path) -> Result<Model, String> {
    if path.extension().is_some_and(|e| e == "toml") {
        return crate::model::file::load(path).map_err(|e| e.to_string());
    }
    #[cfg(feature = "osim")]
    return crate::model::import::osim::load_osim(path).map_err(|e| e.to_string());
    #[cfg(not(feature = "osim"))]
    Err("reading .osim models needs the `osim` feature".into())
}

/// Only the rows at multiples of `h` (s), strictly increasing in time.
fn on_grid(t: Trajectory, h: f64) -> Trajectory {
    let mut keep: Vec<usize> = Vec::with_capacity(t.time.len());
    for k in 0..t.time.len() {
        let x = t.time[k] / h;
        let after = keep.last().is_none_or(|&j| t.time[k] > t.time[j]);
        if (x - x.round()).abs() < 1e-6 && after {
            keep.push(k);
        }
    }
    Trajectory {
        time: keep.iter().map(|&k| t.time[k]).collect(),
        values: keep.iter().map(|&k| t.values[k].clone()).collect(),
        ..t
    }
}
