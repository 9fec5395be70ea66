//! The built-in robots: Baxter (the report's model, embedded) and five MuJoCo Menagerie arms, each a folder of
//! MJCF files and meshes that is not in the repository. Each Menagerie robot has a committed SHA-256 list
//! (`assets/robots/<robot>/FILES.sha256`: its `scene.xml`, the MJCFs that includes, the meshes — path and hash
//! only) of the files at the pinned Menagerie commit [`MENAGERIE_COMMIT`]; [`obtain_robot`] finds the folder or
//! downloads it on first use, verified, written atomically, into the user's cache, as [`crate::meshes`] does for
//! Baxter's meshes.
//!
//! Where a robot's folder is looked for, in order: [`RobotOptions::dir`] (`--robots DIR`), the environment
//! variable [`ROBOTS_DIR_ENV`] (each a directory holding Menagerie folders, e.g. `franka_emika_panda/scene.xml`),
//! then the cache ([`robots_cache_dir`]), downloading into it unless [`RobotOptions::offline`].

//!
//! On wasm32 only the names, the lists and [`RobotScene::posed`]/[`RobotScene::camera`] exist: the browser shell
//! brings a robot's files itself.

#[cfg(not(target_arch = "wasm32"))]
mod resolve;
#[cfg(not(target_arch = "wasm32"))]
pub use resolve::{ModelError, ModelRef, ModelResolver, RobotDownloaded, RobotProgress};

#[cfg(not(target_arch = "wasm32"))]
use crate::meshes::{FetchReport, fetch_files, file_sha256};
use crate::meshes::{MeshEntry, MeshError, default_cache_dir, parse_manifest};
#[cfg(not(target_arch = "wasm32"))]
use std::path::Path;
use std::path::PathBuf;

/// The Menagerie commit the lists were made from (google-deepmind/mujoco_menagerie, 2026-07-04).
pub const MENAGERIE_COMMIT: &str = "71f066ad0be9cd271f7ed58c030243ef157af9f4";

/// The pinned address of the Menagerie files: `<this>/<folder>/<path from the list>`.
pub const DEFAULT_ROBOTS_URL: &str =
    "https://raw.githubusercontent.com/google-deepmind/mujoco_menagerie/71f066ad0be9cd271f7ed58c030243ef157af9f4";

/// Environment variable overriding [`DEFAULT_ROBOTS_URL`] (a mirror, or a loopback server in tests).
pub const ROBOTS_URL_ENV: &str = "IMPEDANCE_LAB_ROBOTS_URL";

/// Environment variable naming a directory of robot folders (after `--robots DIR`, before the cache).
pub const ROBOTS_DIR_ENV: &str = "IMPEDANCE_LAB_ROBOTS";

/// A built-in robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RobotId {
    /// Rethink Baxter, the report's model (embedded; its meshes come from [`crate::meshes`]).
    Baxter,
    /// Franka Emika Panda with its hand (`franka_emika_panda/scene.xml`).
    Panda,
    /// KUKA LBR iiwa 14 (`kuka_iiwa_14/scene.xml`).
    Iiwa14,
    /// UFACTORY xArm7 with its gripper (`ufactory_xarm7/scene.xml`).
    Xarm7,
    /// Kinova Gen3 (`kinova_gen3/scene.xml`).
    Gen3,
    /// ALOHA 2, two ViperX arms on a table (`aloha/scene.xml`).
    Aloha,
}

impl RobotId {
    pub const ALL: [RobotId; 6] = [
        Self::Baxter,
        Self::Panda,
        Self::Iiwa14,
        Self::Xarm7,
        Self::Gen3,
        Self::Aloha,
    ];

    /// The name on the command line (`--robot panda`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Baxter => "baxter",
            Self::Panda => "panda",
            Self::Iiwa14 => "iiwa14",
            Self::Xarm7 => "xarm7",
            Self::Gen3 => "gen3",
            Self::Aloha => "aloha",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|r| r.name() == name)
    }

    /// The Menagerie folder (`None` for Baxter, which is embedded).
    pub fn menagerie_folder(self) -> Option<&'static str> {
        Some(match self {
            Self::Baxter => return None,
            Self::Panda => "franka_emika_panda",
            Self::Iiwa14 => "kuka_iiwa_14",
            Self::Xarm7 => "ufactory_xarm7",
            Self::Gen3 => "kinova_gen3",
            Self::Aloha => "aloha",
        })
    }

    /// The model file inside the robot's folder.
    pub fn scene_file(self) -> &'static str {
        match self {
            Self::Baxter => "baxter.xml",
            _ => "scene.xml",
        }
    }

    /// The committed SHA-256 list's text (empty for Baxter: see [`crate::meshes::MANIFEST_TEXT`]).
    pub fn manifest_text(self) -> &'static str {
        match self {
            Self::Baxter => "",
            Self::Panda => include_str!("../../assets/robots/panda/FILES.sha256"),
            Self::Iiwa14 => include_str!("../../assets/robots/iiwa14/FILES.sha256"),
            Self::Xarm7 => include_str!("../../assets/robots/xarm7/FILES.sha256"),
            Self::Gen3 => include_str!("../../assets/robots/gen3/FILES.sha256"),
            Self::Aloha => include_str!("../../assets/robots/aloha/FILES.sha256"),
        }
    }

    /// The files of the robot's folder that its scene needs, with their SHA-256 (checked by a unit test).
    pub fn manifest(self) -> Vec<MeshEntry> {
        parse_manifest(self.manifest_text()).expect("assets/robots/*/FILES.sha256 are valid (checked by a unit test)")
    }
}

impl std::fmt::Display for RobotId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How [`obtain_robot`] looks for a robot.
#[derive(Debug, Clone, Default)]
pub struct RobotOptions {
    /// A directory of robot folders (`--robots DIR`), first choice; a test points this at the shared copies.
    pub dir: Option<PathBuf>,
    /// Never download: a folder that is not found (or a cache that is incomplete) is an error.
    pub offline: bool,
    /// Where the cache is (default [`robots_cache_dir`]).
    pub cache_dir: Option<PathBuf>,
    /// Where to download from (default [`ROBOTS_URL_ENV`], else [`DEFAULT_ROBOTS_URL`]).
    pub base_url: Option<String>,
}

/// Why a robot's model is not on disk.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    /// Not found, and `--offline` forbids the download (or the cache is incomplete).
    #[error("robot `{robot}`: {why}, and --offline forbids downloading it")]
    Offline { robot: &'static str, why: String },
    /// No cache directory (HOME unset) to download into.
    #[error("robot `{robot}`: not found and no cache directory to download it into (HOME unset)")]
    NoCache { robot: &'static str },
    /// Downloading or verifying a file failed.
    #[error("robot `{robot}`: {source}")]
    Fetch {
        robot: &'static str,
        #[source]
        source: MeshError,
    },
    /// `--robots DIR` or [`ROBOTS_DIR_ENV`] names something that is not a directory (never skipped in silence).
    #[error("robot `{robot}`: {what} = {}: not a directory of robot folders", path.display())]
    NotADirectory {
        robot: &'static str,
        what: &'static str,
        path: PathBuf,
    },
    /// Writing Baxter's embedded model into the cache failed.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// Where downloaded robot folders go: beside the mesh cache, `<user cache>/impedance-lab/robots/`.
pub fn robots_cache_dir() -> Option<PathBuf> {
    default_cache_dir().and_then(|m| m.parent().map(|p| p.join("robots")))
}

/// [`ROBOTS_URL_ENV`] if set and non-empty, else [`DEFAULT_ROBOTS_URL`].
pub fn robots_base_url() -> String {
    std::env::var(ROBOTS_URL_ENV)
        .ok()
        .filter(|v| !v.is_empty())
        .unwrap_or_else(|| DEFAULT_ROBOTS_URL.to_string())
}

#[cfg(not(target_arch = "wasm32"))]
/// The robot's model file on disk ([`RobotId::scene_file`] in its folder): see the module doc for where it is
/// looked for. A folder in `options.dir` or [`ROBOTS_DIR_ENV`] is the user's and used as it is (it counts when
/// the scene file is there); the cache is verified against the committed list and completed by downloading
/// (unless offline, where an incomplete cache is an error). Baxter's embedded model is written into the cache
/// (its meshes are [`crate::meshes::obtain_meshes`]'s business).
pub fn obtain_robot(id: RobotId, options: &RobotOptions) -> Result<PathBuf, RobotError> {
    obtain_robot_with_progress(id, options, |_, _, _| {}).map(|(path, _)| path)
}

#[cfg(not(target_arch = "wasm32"))]
/// [`obtain_robot`], with `progress(done, total, path)` after each file checked or downloaded, and what was
/// downloaded (`None` when nothing had to be).
pub fn obtain_robot_with_progress(
    id: RobotId,
    options: &RobotOptions,
    progress: impl FnMut(usize, usize, &str),
) -> Result<(PathBuf, Option<FetchReport>), RobotError> {
    let robot = id.name();
    let cache = options.cache_dir.clone().or_else(robots_cache_dir);
    let Some(folder) = id.menagerie_folder() else {
        let dir = cache.ok_or(RobotError::NoCache { robot })?.join("baxter");
        let path = dir.join(id.scene_file());
        let text = crate::scenario::BAXTER_XML;
        if std::fs::read_to_string(&path).ok().as_deref() != Some(text) {
            write_atomic(&path, text.as_bytes())?;
        }
        return Ok((path, None));
    };
    let env = std::env::var_os(ROBOTS_DIR_ENV)
        .filter(|v| !v.is_empty())
        .map(PathBuf::from);
    for (what, dir) in [("--robots", options.dir.as_ref()), (ROBOTS_DIR_ENV, env.as_ref())] {
        if let Some(dir) = dir.filter(|d| !d.is_dir()) {
            return Err(RobotError::NotADirectory {
                robot,
                what,
                path: dir.clone(),
            });
        }
    }
    if let Some(found) = options
        .dir
        .iter()
        .cloned()
        .chain(env)
        .map(|d| d.join(folder).join(id.scene_file()))
        .find(|p| p.is_file())
    {
        return Ok((found, None));
    }
    let Some(cache) = cache else {
        return Err(if options.offline {
            RobotError::Offline {
                robot,
                why: "not found and no cache directory".into(),
            }
        } else {
            RobotError::NoCache { robot }
        });
    };
    let dest = cache.join(folder);
    let entries = id.manifest();
    if options.offline {
        let bad = entries
            .iter()
            .find(|e| file_sha256(&dest.join(&e.path)).as_deref() != Some(e.sha256.as_str()));
        return match bad {
            None => Ok((dest.join(id.scene_file()), None)),
            Some(e) => Err(RobotError::Offline {
                robot,
                why: format!("`{}` is missing or wrong in {}", e.path, dest.display()),
            }),
        };
    }
    let base = options.base_url.clone().unwrap_or_else(robots_base_url);
    let url = format!("{}/{folder}", base.trim_end_matches('/'));
    let report = fetch_files(&url, &entries, &dest, progress).map_err(|source| RobotError::Fetch { robot, source })?;
    let report = (!report.downloaded.is_empty()).then_some(report);
    Ok((dest.join(id.scene_file()), report))
}

#[cfg(not(target_arch = "wasm32"))]
/// `bytes` into `path` (its directory created) through a temporary file renamed into place.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RobotError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| RobotError::Io { path, source }
    };
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let tmp = dir.join(format!(".write-{}", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(io(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io(path))
}

/// A robot as drawn by `render --robot`: its model, posed at its first keyframe (else `qpos0`) with the geom
/// poses computed, and its meshes as drawn (`None`: the primitives stand in, `note` says why).
pub struct RobotScene {
    pub model: crate::Model,
    pub data: crate::dynamics::Data,
    pub meshes: Option<Vec<crate::meshes::TriangleMesh>>,
    /// Why there are no meshes, when there are none.
    pub note: Option<String>,
}

impl RobotScene {
    #[cfg(not(target_arch = "wasm32"))]
    /// The model at `scene` (an MJCF file whose meshes lie in its mesh directory, as in a Menagerie folder), with
    /// its meshes read from there ([`crate::meshes::load_draw_meshes`]), at its first keyframe or `qpos0`.
    pub fn load(scene: &Path) -> Result<Self, crate::mjcf::MjcfError> {
        let model = crate::mjcf::load_file(scene, &crate::mjcf::LoadOptions::default())?.model;
        let drawn = crate::meshes::draw_meshes_for(
            &model,
            crate::meshes::ModelFiles::Disk,
            &crate::meshes::NativeBaxterMeshes::default(),
        );
        let note = drawn.note();
        let meshes = drawn.meshes;
        let qpos = model.keyframes.first().map(|k| k.qpos.clone());
        Ok(Self {
            note,
            ..Self::posed(model, meshes, qpos)
        })
    }

    /// `model` with `meshes` at `qpos` (`None`: `qpos0`), geom poses computed.
    pub fn posed(
        model: crate::Model,
        meshes: Option<Vec<crate::meshes::TriangleMesh>>,
        qpos: Option<Vec<f64>>,
    ) -> Self {
        let mut data = crate::dynamics::Data::new(&model);
        if let Some(q) = qpos.filter(|q| q.len() == data.qpos.len()) {
            data.qpos.copy_from_slice(&q);
        }
        crate::dynamics::forward_kinematics(&model, &mut data);
        Self {
            model,
            data,
            meshes,
            note: None,
        }
    }

    /// The camera of `preset`'s direction framing every drawn geom (floor planes left out) in an image of
    /// `aspect`; `preset` itself when nothing is drawn.
    pub fn camera(&self, preset: crate::render::CameraPreset, aspect: f32) -> crate::render::OrbitCamera {
        let points = crate::render::scene::DrawList::model_points(&self.model, &self.data, self.meshes.as_deref());
        crate::render::OrbitCamera::framing(&points, preset, aspect)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_every_list_is_valid_and_starts_with_the_scene() {
        for id in RobotId::ALL {
            assert_eq!(RobotId::from_name(id.name()), Some(id));
            if id == RobotId::Baxter {
                continue;
            }
            let m = parse_manifest(id.manifest_text()).unwrap();
            assert_eq!(m[0].path, "scene.xml", "{id}");
            assert!(m.len() > 5, "{id}");
            assert!(
                m.iter()
                    .all(|e| e.path.ends_with(".xml") || e.path.starts_with("assets/")),
                "{id}"
            );
        }
        assert_eq!(RobotId::from_name("ur5e"), None);
    }
}
