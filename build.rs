//! Build script: only with the `mujoco` feature, locate MuJoCo 4.0.1 (shared library and headers), generate
//! bindings with bindgen into `$OUT_DIR/mujoco_bindings.rs` and link `libmujoco` with an rpath.
//!
//! MuJoCo is found, in this order:
//! 1. `MUJOCO_DIR`: a directory holding `libmujoco.so*` and `include/mujoco/mujoco.h` (the PyPI package directory
//!    `.../site-packages/mujoco` has this layout, as does an unpacked release with `lib/` beside `include/`).
//! 2. The `mujoco` package of the Python named by `MUJOCO_PYTHON` (default: the repository's `.venv/bin/python`
//!    when it exists, else `python3`), installed by `pip install mujoco-core==4.0.1` (see
//!    `scripts/setup`). The package is located without importing it (`importlib.util.find_spec`,
//!    then a scan of the site-packages directories).
//!
//! The PyPI wheel ships only `libmujoco.so.4.0.1` (no unversioned `libmujoco.so`), so a `libmujoco.so` symlink is
//! made in `OUT_DIR` for the linker; the binary records the SONAME (`libmujoco.so.4.0.1`) and finds it through the
//! rpath set to the library's real directory, so tests run without `LD_LIBRARY_PATH`.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    if std::env::var_os("CARGO_FEATURE_MUJOCO").is_some() {
        #[cfg(feature = "mujoco")]
        mujoco::build();
    }
}

#[cfg(feature = "mujoco")]
mod mujoco {
    use std::path::{Path, PathBuf};
    use std::process::Command;

    /// The MuJoCo version the bindings and the safe wrapper are written against.
    const EXPECTED_VERSION_HEADER: &str = "4000001";

    const HOW_TO_INSTALL: &str = "install MuJoCo 4.0.1 with `bash scripts/setup` (a .venv with \
         `pip install mujoco-core==4.0.1`, used by default; elsewhere set MUJOCO_PYTHON to that venv's python), or \
         set MUJOCO_DIR to a directory containing libmujoco.so* and include/mujoco/mujoco.h; bindgen also needs \
         libclang (`apt-get install libclang-dev`)";

    struct Found {
        lib_file: PathBuf,
        include_dir: PathBuf,
    }

    pub fn build() {
        println!("cargo:rerun-if-env-changed=MUJOCO_DIR");
        println!("cargo:rerun-if-env-changed=MUJOCO_PYTHON");
        let found = locate();
        let lib_dir = found
            .lib_file
            .parent()
            .expect("library file has a directory")
            .to_path_buf();
        let header = found.include_dir.join("mujoco").join("mujoco.h");
        println!("cargo:rerun-if-changed={}", header.display());
        println!("cargo:rerun-if-changed={}", found.lib_file.display());
        check_version(&found.include_dir);

        let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));

        // Link: a `libmujoco.so` symlink in OUT_DIR pointing at the versioned file.
        let link_dir = out_dir.join("mujoco-link");
        std::fs::create_dir_all(&link_dir).expect("create OUT_DIR/mujoco-link");
        let link = link_dir.join("libmujoco.so");
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink(&found.lib_file, &link)
            .unwrap_or_else(|e| panic!("cannot symlink {} -> {}: {e}", link.display(), found.lib_file.display()));
        println!("cargo:rustc-link-search=native={}", link_dir.display());
        println!("cargo:rustc-link-lib=dylib=mujoco");
        // The loader finds libmujoco.so.<version> (its SONAME) in the real directory.
        println!("cargo:rustc-link-arg=-Wl,-rpath,{}", lib_dir.display());
        println!("cargo:rustc-env=IMPEDANCE_LAB_MUJOCO_LIB={}", found.lib_file.display());

        let bindings = bindgen::Builder::default()
            .header(header.to_string_lossy())
            .clang_arg(format!("-I{}", found.include_dir.display()))
            .parse_callbacks(Box::new(bindgen::CargoCallbacks::new()))
            // Only what src/mujoco uses; types they reference come along.
            .allowlist_function("mj_version")
            .allowlist_function("mj_versionString")
            .allowlist_function("mj_parseXML")
            .allowlist_function("mj_compile")
            .allowlist_function("mj_deleteSpec")
            .allowlist_function("mjs_setString")
            .allowlist_function("mjs_getError")
            .allowlist_function("mj_deleteModel")
            .allowlist_function("mj_makeData")
            .allowlist_function("mj_deleteData")
            .allowlist_function("mj_resetData")
            .allowlist_function("mj_forward")
            .allowlist_function("mj_step")
            .allowlist_function("mj_step1")
            .allowlist_function("mj_step2")
            .allowlist_function("mj_jacSite")
            .allowlist_function("mj_jacBody")
            .allowlist_function("mj_fullM")
            .allowlist_function("mj_name2id")
            .allowlist_function("mj_contactForce")
            .allowlist_function("mj_rnePostConstraint")
            .allowlist_function("mj_id2name")
            .allowlist_type("mjModel")
            .allowlist_type("mjData")
            .allowlist_type("mjSpec")
            .allowlist_type("mjtObj")
            .allowlist_type("mjtJoint")
            .allowlist_var("mjVERSION_HEADER")
            .allowlist_var("mjCOLLISIONFUNC")
            .allowlist_type("mjPreContact")
            .derive_debug(false)
            .layout_tests(true)
            .generate()
            .unwrap_or_else(|e| panic!("bindgen failed on {}: {e}; {HOW_TO_INSTALL}", header.display()));
        let out = out_dir.join("mujoco_bindings.rs");
        bindings
            .write_to_file(&out)
            .unwrap_or_else(|e| panic!("cannot write {}: {e}", out.display()));
    }

    fn locate() -> Found {
        if let Some(dir) = std::env::var_os("MUJOCO_DIR") {
            let dir = PathBuf::from(dir);
            return probe(&dir).unwrap_or_else(|| {
                panic!(
                    "MUJOCO_DIR={} does not contain libmujoco.so* (directly or in lib/) and include/mujoco/mujoco.h; \
                     {HOW_TO_INSTALL}",
                    dir.display()
                )
            });
        }
        let python = std::env::var("MUJOCO_PYTHON").unwrap_or_else(|_| default_python());
        match python_package_dirs(&python) {
            Ok(dirs) => {
                for dir in &dirs {
                    if let Some(found) = probe(dir) {
                        return found;
                    }
                }
                panic!(
                    "MuJoCo not found: MUJOCO_DIR is unset and `{python}` has no `mujoco` package with libmujoco.so* \
                     and include/mujoco (looked in: {dirs:?}); {HOW_TO_INSTALL}"
                );
            }
            Err(e) => panic!(
                "MuJoCo not found: MUJOCO_DIR is unset and asking `{python}` (MUJOCO_PYTHON) failed: {e}; \
                 {HOW_TO_INSTALL}"
            ),
        }
    }

    /// Without `MUJOCO_PYTHON`: the repository's `.venv` (made by `scripts/setup`) if present, else
    /// `python3`.
    fn default_python() -> String {
        let manifest = std::env::var_os("CARGO_MANIFEST_DIR")
            .map(PathBuf::from)
            .unwrap_or_default();
        let venv = manifest.join(".venv").join("bin").join("python");
        println!("cargo:rerun-if-changed={}", venv.display());
        if venv.exists() {
            venv.to_string_lossy().into_owned()
        } else {
            "python3".to_string()
        }
    }

    /// Candidate `mujoco` package directories of a Python, found without importing the package (importing needs
    /// numpy and may fail; `mujoco-core` installs into the same `mujoco` directory as the full bindings).
    fn python_package_dirs(python: &str) -> Result<Vec<PathBuf>, String> {
        const SCRIPT: &str = r#"
import importlib.util, os, site, sys
seen = []
def add(p):
    p = os.path.abspath(p)
    if p not in seen:
        seen.append(p)
try:
    spec = importlib.util.find_spec("mujoco")
except Exception:
    spec = None
if spec is not None:
    for p in (spec.submodule_search_locations or []):
        add(p)
    if spec.origin:
        add(os.path.dirname(spec.origin))
dirs = list(sys.path)
try:
    dirs += site.getsitepackages() + [site.getusersitepackages()]
except Exception:
    pass
for d in dirs:
    if d and os.path.isdir(os.path.join(d, "mujoco")):
        add(os.path.join(d, "mujoco"))
for p in seen:
    print(p)
"#;
        let out = Command::new(python)
            .args(["-c", SCRIPT])
            .output()
            .map_err(|e| format!("cannot run it: {e}"))?;
        if !out.status.success() {
            return Err(format!(
                "it exited with {}: {}",
                out.status,
                String::from_utf8_lossy(&out.stderr).trim()
            ));
        }
        Ok(String::from_utf8_lossy(&out.stdout)
            .lines()
            .filter(|l| !l.trim().is_empty())
            .map(|l| PathBuf::from(l.trim()))
            .collect())
    }

    /// `dir` holds `include/mujoco/mujoco.h` and `libmujoco.so*` (in `dir` or `dir/lib`).
    fn probe(dir: &Path) -> Option<Found> {
        let include_dir = dir.join("include");
        if !include_dir.join("mujoco").join("mujoco.h").is_file() {
            return None;
        }
        let lib_file = [dir.to_path_buf(), dir.join("lib")].iter().find_map(|d| find_lib(d))?;
        let lib_file = lib_file.canonicalize().unwrap_or(lib_file);
        let include_dir = include_dir.canonicalize().unwrap_or(include_dir);
        Some(Found { lib_file, include_dir })
    }

    /// `libmujoco.so` if present, else the `libmujoco.so.<version>` with the longest name (most specific).
    fn find_lib(dir: &Path) -> Option<PathBuf> {
        let plain = dir.join("libmujoco.so");
        if plain.is_file() {
            return Some(plain);
        }
        let mut candidates: Vec<PathBuf> = std::fs::read_dir(dir)
            .ok()?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.is_file()
                    && p.file_name()
                        .and_then(|n| n.to_str())
                        .is_some_and(|n| n.starts_with("libmujoco.so."))
            })
            .collect();
        candidates.sort_by_key(|p| p.as_os_str().len());
        candidates.pop()
    }

    /// Warn (not fail) when the headers are not the 4.0.1 the wrapper was written against.
    fn check_version(include_dir: &Path) {
        let header = include_dir.join("mujoco").join("mujoco.h");
        let text = std::fs::read_to_string(&header).unwrap_or_default();
        let version = text
            .lines()
            .find_map(|l| l.trim().strip_prefix("#define mjVERSION_HEADER"))
            .map(str::trim);
        if version != Some(EXPECTED_VERSION_HEADER) {
            println!(
                "cargo:warning=MuJoCo headers at {} report mjVERSION_HEADER {:?}; the wrapper is written for {}",
                header.display(),
                version,
                EXPECTED_VERSION_HEADER
            );
        }
    }
}
