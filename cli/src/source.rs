//! Loading the scene: a scene file, or a MoveIt scene and request pair.

use crate::args::Source;
use mgp_core::moveit::{MoveItError, MoveItRobot, import_with};
use mgp_core::scene_file::{
    ErrorKind, Invalid, Loaded, SceneFileError, UrdfSpec, load_str, locate_error,
};
use mgp_core::urdf::{ImportOptions, LinkFidelity};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What the URDF import of a MoveIt source took and gave.
pub struct ImportReport {
    /// Wall-clock time of the robot import (ms).
    pub ms: f64,
    /// How far every link's parts depart from its meshes.
    pub links: Vec<LinkFidelity>,
}

/// A loaded scene and where it came from.
pub struct Input {
    /// The runtime scene.
    pub loaded: Loaded,
    /// The scene file's text (TOML sources), for error lines.
    pub text: Option<String>,
    /// The file errors about tasks name (the scene file, or the MoveIt request).
    pub path: PathBuf,
    /// The URDF import, for MoveIt sources.
    pub import: Option<ImportReport>,
}

impl Input {
    /// An error about the value at key path `at`, with its line where the source has lines.
    pub fn error(&self, kind: ErrorKind, at: &str, message: String) -> SceneFileError {
        match &self.text {
            Some(t) => locate_error(t, &self.path, &Invalid::of(kind, at, message)),
            None => SceneFileError::new(kind, &self.path, message),
        }
    }
}

/// Loads `src`.
pub fn load(src: &Source) -> Result<Input, SceneFileError> {
    match src {
        Source::Toml(path) => {
            let text = std::fs::read_to_string(path).map_err(|e| {
                SceneFileError::new(ErrorKind::Io, path, format!("cannot read: {e}"))
            })?;
            let loaded = load_str(&text, path)?;
            Ok(Input {
                loaded,
                text: Some(text),
                path: path.clone(),
                import: None,
            })
        }
        Source::MoveIt {
            scene,
            request,
            urdf,
            srdf,
            package_root,
        } => {
            let root = package_root
                .clone()
                .or_else(|| urdf.parent().map(Path::to_path_buf));
            let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_owned());
            let spec = UrdfSpec {
                urdf: abs(urdf),
                srdf: srdf.as_deref().map(abs),
                package_root: root.as_deref().map(abs),
                ..UrdfSpec::default()
            };
            let options = ImportOptions {
                package_root: spec.package_root.clone(),
                ..ImportOptions::default()
            };
            // The robot is imported once, for the MoveIt names and for planning.
            let t0 = Instant::now();
            let robot = MoveItRobot::import(&spec.urdf, spec.srdf.as_deref(), &options)
                .map_err(moveit_error)?;
            let import = ImportReport {
                ms: t0.elapsed().as_secs_f64() * 1e3,
                links: robot.robot.link_fidelity(),
            };
            let plain = robot
                .robot
                .robot()
                .map_err(|e| SceneFileError::new(ErrorKind::Robot, urdf, e.to_string()))?;
            let d = import_with(scene, request, &robot, spec)
                .map_err(moveit_error)?
                .description;
            let mut loaded = Loaded::with_robot(d, plain)
                .map_err(|e| SceneFileError::new(e.kind, request, e.message))?;
            loaded.name_bodies(&mgp_core::scene_file::urdf_body_names(&robot.robot));
            Ok(Input {
                loaded,
                text: None,
                path: request.clone(),
                import: Some(import),
            })
        }
    }
}

fn moveit_error(e: MoveItError) -> SceneFileError {
    SceneFileError {
        kind: ErrorKind::Invalid,
        file: e.file.clone(),
        line: e.line,
        column: None,
        message: if e.element.is_empty() {
            e.message.clone()
        } else {
            format!("{}: {}", e.element, e.message)
        },
    }
}
