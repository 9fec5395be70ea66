//! From what a scenario (or a command) names as its model to the loaded [`Model`], once for every command and the
//! app: `model = "baxter"` is the embedded model, a built-in robot's name (`panda`, …) its `scene.xml` found or
//! downloaded ([`super::obtain_robot_with_progress`]: `--robots DIR`, `IMPEDANCE_LAB_ROBOTS`, the cache, the pinned
//! download), anything else an MJCF path relative to the scenario file. The drawn meshes of whatever was loaded
//! are [`crate::meshes::draw_meshes_for`]'s: every model here is on disk, so its own files are
//! [`crate::meshes::ModelFiles::Disk`].

use super::{FetchReport, RobotError, RobotId, RobotOptions, obtain_robot_with_progress};
use crate::Model;
use crate::scenario::Scenario;
use crate::simulation::{Simulation, SimulationError};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// What a scenario's `model` names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ModelRef {
    /// The embedded Baxter model (`model = "baxter"`).
    Baxter,
    /// A built-in Menagerie robot (`model = "panda"`, …).
    Robot(RobotId),
    /// An MJCF file, relative to the scenario file's directory.
    File(PathBuf),
}

impl ModelRef {
    /// What `model` names: a built-in robot's name, else a path.
    pub fn of(model: &str) -> ModelRef {
        match RobotId::from_name(model) {
            Some(RobotId::Baxter) => ModelRef::Baxter,
            Some(robot) => ModelRef::Robot(robot),
            None => ModelRef::File(PathBuf::from(model)),
        }
    }
}

/// Why a scenario's model could not be had.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// A built-in robot's folder could not be found or downloaded.
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// A built-in robot's `scene.xml` did not load.
    #[error("{file}: model `{robot}` ({}): {source}", scene.display())]
    RobotModel {
        file: String,
        robot: RobotId,
        scene: PathBuf,
        #[source]
        source: Box<crate::mjcf::MjcfError>,
    },
    /// The model file or the scenario on it is wrong (naming the file and field).
    #[error(transparent)]
    Simulation(#[from] SimulationError),
}

/// Called while a robot downloads: the robot, files done, files in all.
pub type RobotProgress = Box<dyn Fn(RobotId, usize, usize) + Send + Sync>;

/// Called once a robot's download finished: the robot, what was downloaded, its `scene.xml`.
pub type RobotDownloaded = Box<dyn Fn(RobotId, &FetchReport, &Path) + Send + Sync>;

/// Resolves scenario models (see the module doc) with one set of [`RobotOptions`], each built-in robot obtained
/// once per resolver (later scenarios on it reuse the path). Shared between threads (`figures` runs presets in
/// parallel).
pub struct ModelResolver {
    pub options: RobotOptions,
    progress: Option<RobotProgress>,
    downloaded: Option<RobotDownloaded>,
    scenes: Mutex<BTreeMap<RobotId, PathBuf>>,
}

impl ModelResolver {
    pub fn new(options: RobotOptions) -> Self {
        ModelResolver {
            options,
            progress: None,
            downloaded: None,
            scenes: Mutex::new(BTreeMap::new()),
        }
    }

    /// Reports downloads: `progress` while files arrive, `downloaded` when a robot's download is complete.
    pub fn with_progress(mut self, progress: RobotProgress, downloaded: RobotDownloaded) -> Self {
        self.progress = Some(progress);
        self.downloaded = Some(downloaded);
        self
    }

    /// A built-in Menagerie robot's `scene.xml` (found, or downloaded and verified), obtained once.
    pub fn robot_scene(&self, robot: RobotId) -> Result<PathBuf, RobotError> {
        if let Some(p) = self.scenes.lock().ok().and_then(|s| s.get(&robot).cloned()) {
            return Ok(p);
        }
        let (path, report) = obtain_robot_with_progress(robot, &self.options, |done, total, _| {
            if let Some(p) = &self.progress {
                p(robot, done, total)
            }
        })?;
        if let (Some(report), Some(downloaded)) = (&report, &self.downloaded) {
            downloaded(robot, report, &path);
        }
        if let Ok(mut s) = self.scenes.lock() {
            s.insert(robot, path.clone());
        }
        Ok(path)
    }

    /// The model `scenario` names, loaded (`file` names the scenario in messages, `base_dir` resolves a path).
    pub fn model(&self, scenario: &Scenario, file: &str, base_dir: &Path) -> Result<Model, ModelError> {
        match ModelRef::of(&scenario.model) {
            ModelRef::Robot(robot) => {
                let scene = self.robot_scene(robot)?;
                crate::mjcf::load_file(&scene, &crate::mjcf::LoadOptions::default())
                    .map(|l| l.model)
                    .map_err(|source| ModelError::RobotModel {
                        file: file.to_string(),
                        robot,
                        scene,
                        source: Box::new(source),
                    })
            }
            ModelRef::Baxter | ModelRef::File(_) => Ok(crate::simulation::load_model(scenario, file, base_dir)?),
        }
    }

    /// The simulation of `scenario` on the model it names ([`Self::model`]).
    pub fn simulation(&self, scenario: Scenario, file: &str, base_dir: &Path) -> Result<Simulation, ModelError> {
        let model = self.model(&scenario, file, base_dir)?;
        Ok(Simulation::with_model(scenario, file, model)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_paths() {
        assert_eq!(ModelRef::of("baxter"), ModelRef::Baxter);
        assert_eq!(ModelRef::of("panda"), ModelRef::Robot(RobotId::Panda));
        assert_eq!(ModelRef::of("../r/x.xml"), ModelRef::File(PathBuf::from("../r/x.xml")));
    }
}
