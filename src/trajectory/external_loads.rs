//! OpenSim ExternalLoads: an XML file naming, per applied force, the body it acts on and the
//! column prefixes of its force, point and torque in a data table (usually a GRF `.mot`).
//!
//! Column names are the identifiers with `x`, `y`, `z` appended (OpenSim's convention:
//! `ground_force_v` → `ground_force_vx`, …). Forces and points must be expressed in ground
//! (as every force-plate export is); other frames are rejected with a message naming the
//! force. The data file is found relative to the XML file. Loads are interpolated linearly in
//! time; callers low-pass them as they need.

use super::storage::{self, StorageError};
use super::Trajectory;
use std::path::{Path, PathBuf};

/// One force applied to a body: columns of force, point and torque in the data table.
#[derive(Clone, Debug, PartialEq)]
pub struct ExternalForce {
    /// Name of the force (`right`, `left`, ...).
    pub name: String,
    /// Body it acts on (OpenSim body name).
    pub body: String,
    /// Columns of force x, y, z (N, ground frame).
    pub force_columns: [usize; 3],
    /// Columns of the point of application x, y, z (m, ground frame), if given.
    pub point_columns: Option<[usize; 3]>,
    /// Columns of the torque x, y, z (N·m, ground frame), if given.
    pub torque_columns: Option<[usize; 3]>,
}

/// A load at one instant, in ground: force `force` applied at `point`, plus a free `torque`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AppliedLoad {
    /// Index into [`ExternalLoads::forces`].
    pub force: usize,
    /// Force (N).
    pub f: [f64; 3],
    /// Point of application (m); the body's origin convention is left to the caller when absent.
    pub point: [f64; 3],
    /// Torque (N·m).
    pub torque: [f64; 3],
}

/// Forces plus the table that drives them.
#[derive(Clone, Debug, PartialEq)]
pub struct ExternalLoads {
    /// Name of the ExternalLoads object.
    pub name: String,
    /// Enabled forces.
    pub forces: Vec<ExternalForce>,
    /// The data table.
    pub data: Trajectory,
    /// Where the data came from.
    pub data_file: PathBuf,
}

fn xml_err(
    path: &Path,
    doc: Option<&roxmltree::Document>,
    node: Option<roxmltree::Node>,
    message: String,
) -> StorageError {
    let line = match (doc, node) {
        (Some(d), Some(n)) => d.text_pos_at(n.range().start).row as usize,
        _ => 1,
    };
    StorageError::Parse {
        path: path.into(),
        line,
        message,
    }
}

fn child_text<'a>(n: roxmltree::Node<'a, 'a>, tag: &str) -> Option<&'a str> {
    n.children()
        .find(|c| c.has_tag_name(tag))
        .and_then(|c| c.text())
        .map(str::trim)
}

/// Read an ExternalLoads XML file and its data table.
pub fn read(path: &Path) -> Result<ExternalLoads, StorageError> {
    read_with_data(path, None)
}

/// [`read`], with the data table from `data` instead of the XML's `<datafile>` when given.
pub fn read_with_data(path: &Path, data: Option<&Path>) -> Result<ExternalLoads, StorageError> {
    let text = std::fs::read_to_string(path).map_err(|source| StorageError::Io {
        path: path.into(),
        source,
    })?;
    let doc = roxmltree::Document::parse(&text).map_err(|e| StorageError::Parse {
        path: path.into(),
        line: e.pos().row as usize,
        message: format!("malformed XML: {e}"),
    })?;
    let root = doc
        .descendants()
        .find(|n| n.has_tag_name("ExternalLoads"))
        .ok_or_else(|| xml_err(path, None, None, "no <ExternalLoads> element".into()))?;
    let data_file = match data {
        Some(d) => d.to_path_buf(),
        None => {
            let datafile = child_text(root, "datafile")
                .filter(|s| !s.is_empty() && *s != "Unassigned")
                .ok_or_else(|| {
                    xml_err(path, Some(&doc), Some(root), "<datafile> is missing".into())
                })?;
            path.parent().unwrap_or(Path::new(".")).join(datafile)
        }
    };
    let data = storage::read(&data_file)?;
    let mut forces = Vec::new();
    for f in root
        .descendants()
        .filter(|n| n.has_tag_name("ExternalForce"))
    {
        if child_text(f, "isDisabled") == Some("true")
            || child_text(f, "appliesForce") == Some("false")
        {
            continue;
        }
        forces.push(parse_force(path, &doc, f, &data, &data_file)?);
    }
    Ok(ExternalLoads {
        name: root.attribute("name").unwrap_or("").to_string(),
        forces,
        data,
        data_file,
    })
}

fn parse_force(
    path: &Path,
    doc: &roxmltree::Document,
    f: roxmltree::Node,
    data: &Trajectory,
    data_file: &Path,
) -> Result<ExternalForce, StorageError> {
    let name = f.attribute("name").unwrap_or("?").to_string();
    let fail = |m: String| {
        xml_err(
            path,
            Some(doc),
            Some(f),
            format!("ExternalForce '{name}': {m}"),
        )
    };
    let body = child_text(f, "applied_to_body")
        .ok_or_else(|| fail("<applied_to_body> is missing".into()))?
        .to_string();
    for frame in ["force_expressed_in_body", "point_expressed_in_body"] {
        let v = child_text(f, frame).unwrap_or("ground");
        if v != "ground" {
            return Err(fail(format!(
                "<{frame}> is '{v}'; only 'ground' is supported"
            )));
        }
    }
    let cols = |tag: &str| -> Result<Option<[usize; 3]>, StorageError> {
        let Some(id) = child_text(f, tag).filter(|s| !s.is_empty() && *s != "Unassigned") else {
            return Ok(None);
        };
        let mut out = [0; 3];
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            let label = format!("{id}{axis}");
            out[k] = data
                .labels
                .iter()
                .position(|l| *l == label)
                .ok_or_else(|| {
                    fail(format!(
                        "<{tag}> '{id}': column '{label}' not in {}",
                        data_file.display()
                    ))
                })?;
        }
        Ok(Some(out))
    };
    let force_columns =
        cols("force_identifier")?.ok_or_else(|| fail("<force_identifier> is missing".into()))?;
    let (point_columns, torque_columns) = (cols("point_identifier")?, cols("torque_identifier")?);
    Ok(ExternalForce {
        name: name.clone(),
        body,
        force_columns,
        point_columns,
        torque_columns,
    })
}

impl ExternalLoads {
    /// Every force at time `t` (linear interpolation of the table).
    pub fn at(&self, t: f64) -> Vec<AppliedLoad> {
        let mut row = vec![0.0; self.data.labels.len()];
        self.data.interpolate(t, &mut row);
        let pick =
            |c: Option<[usize; 3]>| c.map_or([0.0; 3], |c| [row[c[0]], row[c[1]], row[c[2]]]);
        self.forces
            .iter()
            .enumerate()
            .map(|(i, f)| AppliedLoad {
                force: i,
                f: pick(Some(f.force_columns)),
                point: pick(f.point_columns),
                torque: pick(f.torque_columns),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_loads_and_names_missing_columns() {
        let dir = std::env::temp_dir().join(format!("sinew-xload-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mot = "grf\nversion=1\nnRows=2\nnColumns=7\ninDegrees=no\nendheader\n\
                   time\tF_vx\tF_vy\tF_vz\tF_px\tF_py\tF_pz\n0\t0\t100\t0\t0.1\t0\t0\n1\t0\t300\t0\t0.3\t0\t0\n";
        std::fs::write(dir.join("grf.mot"), mot).unwrap();
        let xml = |id: &str| {
            format!(
                "<OpenSimDocument><ExternalLoads name='L'><objects><ExternalForce name='right'>\
                 <applied_to_body>calcn_r</applied_to_body><force_identifier>{id}</force_identifier>\
                 <point_identifier>F_p</point_identifier></ExternalForce></objects>\
                 <datafile>grf.mot</datafile></ExternalLoads></OpenSimDocument>"
            )
        };
        std::fs::write(dir.join("ok.xml"), xml("F_v")).unwrap();
        let l = read(&dir.join("ok.xml")).unwrap();
        assert_eq!(l.forces[0].body, "calcn_r");
        let a = l.at(0.5);
        assert_eq!(a[0].f, [0.0, 200.0, 0.0]);
        assert!((a[0].point[0] - 0.2).abs() < 1e-15);
        std::fs::write(dir.join("bad.xml"), xml("G_v")).unwrap();
        let e = read(&dir.join("bad.xml")).unwrap_err().to_string();
        assert!(
            e.contains("ExternalForce 'right'") && e.contains("'G_vx'"),
            "{e}"
        );
        std::fs::write(dir.join("broken.xml"), "<OpenSimDocument><ExternalLoads>").unwrap();
        assert!(read(&dir.join("broken.xml"))
            .unwrap_err()
            .to_string()
            .contains("malformed XML"));
        std::fs::remove_dir_all(&dir).ok();
    }
}
