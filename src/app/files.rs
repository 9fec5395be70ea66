//! Files in and out of the app, one interface over the two platforms.
//!
//! - Robots in ("Load robot…"): a user's own MJCF with its asset files — on the desktop an `.xml` dropped or typed
//!   (its folder holds its includes and meshes) or a `.zip` of the folder; in the browser a folder picked
//!   ([`pick_robot_folder`]), a `.zip` or several files picked together ([`pick_robot_files`]), a folder, several
//!   files or a `.zip` dropped (`crate::web::upload`), or a lone `.xml` dropped. A `.zip` is read by the core's
//!   one zip reader on both targets ([`crate::files::read_zip`]). They arrive as an [`IncomingRobot`]; the app
//!   loads the model and opens a generated playground on it ([`crate::scenario::playground`]).
//! - In: a scenario file dropped on the window (both platforms: egui gives its path on the desktop, its bytes in
//!   the browser), typed as a path (desktop), or picked with the browser's file chooser ("Upload scenario…",
//!   [`pick_scenario`]). Whatever the way, the app receives an [`Incoming`] and loads it the same way.
//! - Out: the plots' window as CSV and the window as PNG ([`Exporter`]): written into a directory on the desktop,
//!   offered as downloads in the browser (a Blob or a data URL on an `<a download>`; the PNG is encoded by the
//!   browser's own canvas, so the wasm carries no PNG encoder).

use std::sync::{Arc, Mutex};

/// A scenario file is a few kilobytes; anything much larger is not one (and is refused before it is parsed).
pub const MAX_SCENARIO_BYTES: usize = crate::files::FileKind::Scenario.limit_bytes() as usize;

/// A file that arrived: its name (for messages), its directory on the desktop (a scenario's model path is
/// relative to it), its text or why there is none.
#[derive(Debug, Clone, PartialEq)]
pub struct Incoming {
    pub name: String,
    pub dir: Option<std::path::PathBuf>,
    pub text: Result<String, String>,
}

impl Incoming {
    /// A file from its bytes (UTF-8 text of at most [`MAX_SCENARIO_BYTES`]).
    pub fn from_bytes(name: &str, dir: Option<std::path::PathBuf>, bytes: &[u8]) -> Incoming {
        let text = if bytes.len() > MAX_SCENARIO_BYTES {
            Err(too_large(name, bytes.len() as f64))
        } else {
            String::from_utf8(bytes.to_vec()).map_err(|e| {
                format!(
                    "{name}: not UTF-8 text (byte {}): a scenario is a TOML file",
                    e.utf8_error().valid_up_to()
                )
            })
        };
        Incoming {
            name: name.to_string(),
            dir,
            text,
        }
    }

    /// A file on disk (desktop), read as the headless commands read a scenario
    /// ([`crate::files::read_capped`]): only a regular file of at most [`MAX_SCENARIO_BYTES`], refused from its
    /// size without reading it.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn read(path: &std::path::Path) -> Incoming {
        let name = path.display().to_string();
        let dir = Some(path.parent().unwrap_or(std::path::Path::new(".")).to_path_buf());
        match crate::files::read_capped(path, crate::files::FileKind::Scenario) {
            Ok(bytes) => Incoming::from_bytes(&name, dir, &bytes),
            Err(crate::files::FileError::TooLarge { size, .. }) => Incoming {
                text: Err(too_large(&name, size as f64)),
                name,
                dir,
            },
            Err(e) => Incoming {
                name,
                dir,
                text: Err(e.to_string()),
            },
        }
    }
}

/// Largest `.zip` of a robot folder read (Menagerie's largest folder, the Panda's, is 34 MB unpacked).
pub const MAX_ROBOT_ZIP_BYTES: u64 = 256 << 20;

/// A robot's files that arrived ("Load robot…"): where they are, or why they cannot be read.
#[derive(Debug, Clone)]
pub struct IncomingRobot {
    /// For messages and the scenario's model label: the file or folder name.
    pub name: String,
    pub source: Result<RobotSource, String>,
}

/// Where a user's robot is.
#[derive(Debug, Clone)]
pub enum RobotSource {
    /// An MJCF file on disk (desktop): its includes and meshes are beside it, as the loader finds them.
    Disk(std::path::PathBuf),
    /// Files in memory (a zip, a folder picked in the browser): the main MJCF is chosen among
    /// [`crate::files::MemoryFiles::model_candidates`].
    Memory(crate::files::MemoryFiles),
}

/// Whether a file name is a robot's (an `.xml` MJCF or a `.zip` of a folder) rather than a scenario's.
pub fn is_robot_file(name: &str) -> bool {
    let lower = name.to_ascii_lowercase();
    lower.ends_with(".xml") || lower.ends_with(".zip")
}

impl IncomingRobot {
    /// A `.zip` of a robot folder from its bytes (the folder that wraps everything, if one does, is stripped).
    /// Desktop: inflated by flate2; the browser reads the same way with its own inflater
    /// (`crate::web::upload::zip_robot`).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn from_zip(name: &str, bytes: &[u8]) -> IncomingRobot {
        let source = if bytes.len() as u64 > MAX_ROBOT_ZIP_BYTES {
            Err(format!(
                "{name}: {} bytes, larger than a robot's .zip may be ({MAX_ROBOT_ZIP_BYTES})",
                bytes.len()
            ))
        } else {
            crate::files::MemoryFiles::from_zip(bytes)
                .map(|mut files| {
                    files.strip_common_folder();
                    RobotSource::Memory(files)
                })
                .map_err(|e| format!("{name}: {e}"))
        };
        IncomingRobot {
            name: name.to_string(),
            source,
        }
    }

    /// A robot file on disk (desktop): an MJCF as it is, a `.zip` read (at most [`MAX_ROBOT_ZIP_BYTES`]).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn read(path: &std::path::Path) -> IncomingRobot {
        let name = path.display().to_string();
        if !name.to_ascii_lowercase().ends_with(".zip") {
            return IncomingRobot {
                name,
                source: Ok(RobotSource::Disk(path.to_path_buf())),
            };
        }
        let too_large =
            |size: u64| format!("{name}: {size} bytes, larger than a robot's .zip may be ({MAX_ROBOT_ZIP_BYTES})");
        match std::fs::metadata(path) {
            Ok(m) if m.len() > MAX_ROBOT_ZIP_BYTES => IncomingRobot {
                source: Err(too_large(m.len())),
                name,
            },
            Ok(_) => match std::fs::read(path) {
                Ok(bytes) => IncomingRobot::from_zip(&name, &bytes),
                Err(e) => IncomingRobot {
                    source: Err(format!("{name}: {e}")),
                    name,
                },
            },
            Err(e) => IncomingRobot {
                source: Err(format!("{name}: {e}")),
                name,
            },
        }
    }
}

/// A file dropped on the window goes to `inbox`: at once on the desktop (read from its path, [`Incoming::read`]),
/// once the browser has read it on the web (asynchronously; then a repaint is asked of `ctx`).
pub fn receive_dropped(file: egui::DroppedFileHandle, inbox: &Inbox, ctx: &egui::Context) {
    #[cfg(not(target_arch = "wasm32"))]
    {
        let _ = ctx;
        if is_robot_file(&file.path().display().to_string()) {
            inbox.push_robot(IncomingRobot::read(file.path()));
        } else {
            inbox.push(Incoming::read(file.path()));
        }
    }
    #[cfg(target_arch = "wasm32")]
    {
        let name = file.path().display().to_string();
        let (inbox, ctx) = (inbox.clone(), ctx.clone());
        if is_robot_file(&name) {
            wasm_bindgen_futures::spawn_local(async move {
                let robot = match file.bytes_async().await {
                    Ok(bytes) if name.to_ascii_lowercase().ends_with(".zip") => {
                        if bytes.len() as u64 > MAX_ROBOT_ZIP_BYTES {
                            IncomingRobot {
                                source: Err(format!(
                                    "{name}: {} bytes, larger than a robot's .zip may be ({MAX_ROBOT_ZIP_BYTES})",
                                    bytes.len()
                                )),
                                name,
                            }
                        } else {
                            crate::web::upload::zip_robot(name, bytes).await
                        }
                    }
                    // a lone MJCF: no includes or meshes come with it (a zip or a picked folder brings them)
                    Ok(bytes) => {
                        let mut files = crate::files::MemoryFiles::new();
                        IncomingRobot {
                            source: files
                                .insert(&name, bytes)
                                .map(|()| RobotSource::Memory(files))
                                .map_err(|e| e.to_string()),
                            name,
                        }
                    }
                    Err(e) => IncomingRobot {
                        source: Err(format!("{name}: {e}")),
                        name,
                    },
                };
                inbox.push_robot(robot);
                ctx.request_repaint();
            });
            return;
        }
        wasm_bindgen_futures::spawn_local(async move {
            inbox.push(match file.bytes_async().await {
                Ok(bytes) => Incoming::from_bytes(&name, None, &bytes),
                Err(e) => Incoming {
                    text: Err(format!("{name}: {e}")),
                    name,
                    dir: None,
                },
            });
            ctx.request_repaint();
        });
    }
}

fn too_large(name: &str, size_bytes: f64) -> String {
    format!("{name}: {size_bytes} bytes, too large for a scenario file (at most {MAX_SCENARIO_BYTES})")
}

/// Where files that arrive asynchronously (the browser's file chooser) wait for the next frame: scenarios and
/// robots.
#[derive(Debug, Clone, Default)]
pub struct Inbox(Arc<Mutex<Vec<Incoming>>>, Arc<Mutex<Vec<IncomingRobot>>>);

impl Inbox {
    pub fn push(&self, file: Incoming) {
        if let Ok(mut files) = self.0.lock() {
            files.push(file);
        }
    }

    /// Everything that arrived since the last call, oldest first.
    pub fn take(&self) -> Vec<Incoming> {
        self.0.lock().map(|mut f| std::mem::take(&mut *f)).unwrap_or_default()
    }

    pub fn push_robot(&self, robot: IncomingRobot) {
        if let Ok(mut robots) = self.1.lock() {
            robots.push(robot);
        }
    }

    /// The robots that arrived since the last call, oldest first.
    pub fn take_robots(&self) -> Vec<IncomingRobot> {
        self.1.lock().map(|mut r| std::mem::take(&mut *r)).unwrap_or_default()
    }
}

/// Where exports go: a directory on the desktop, the browser's downloads on the web.
#[derive(Debug, Clone)]
#[cfg_attr(target_arch = "wasm32", derive(Default))]
pub struct Exporter {
    /// Desktop: the directory "Export CSV" and "Screenshot PNG" write into (the current directory by default).
    #[cfg(not(target_arch = "wasm32"))]
    pub dir: std::path::PathBuf,
}

#[cfg(not(target_arch = "wasm32"))]
impl Default for Exporter {
    fn default() -> Exporter {
        Exporter {
            dir: std::path::PathBuf::from("."),
        }
    }
}

impl Exporter {
    /// Saves `bytes` as `name` (`mime` is the download's type in the browser); returns the status line.
    pub fn save(&self, name: &str, mime: &str, bytes: &[u8]) -> Result<String, String> {
        #[cfg(not(target_arch = "wasm32"))]
        {
            let _ = mime;
            let path = self.dir.join(name);
            crate::files::write_atomic(&path, bytes).map_err(|e| format!("writing {}: {e}", path.display()))?;
            Ok(format!("written to {}", path.display()))
        }
        #[cfg(target_arch = "wasm32")]
        web::download_bytes(name, mime, bytes)
    }

    /// Saves an image as the PNG `name`; returns the status line.
    pub fn save_png(&self, name: &str, image: &egui::ColorImage) -> Result<String, String> {
        let [w, h] = image.size;
        let rgba: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
        #[cfg(not(target_arch = "wasm32"))]
        {
            let path = self.dir.join(name);
            crate::render::write_png(&path, w as u32, h as u32, &rgba).map_err(|e| e.to_string())?;
            Ok(format!("written to {}", path.display()))
        }
        #[cfg(target_arch = "wasm32")]
        web::download_png(name, w as u32, h as u32, &rgba)
    }
}

/// Opens the browser's file chooser for a scenario; the chosen file arrives in `inbox` (and a repaint is asked
/// of `ctx`). Must run shortly after a user's click (browsers open choosers only with "transient activation",
/// which lasts a few seconds in Chromium, long past the next frame).
#[cfg(target_arch = "wasm32")]
pub fn pick_scenario(inbox: Inbox, ctx: egui::Context) -> Result<(), String> {
    web::pick_file(".toml,text/plain,application/toml", inbox, ctx)
}

/// Opens the browser's folder chooser for a robot ("Load robot folder…"): every file of the chosen folder (with
/// its path inside it) arrives in `inbox` as one [`IncomingRobot`]. As [`pick_scenario`], right after a click.
#[cfg(target_arch = "wasm32")]
pub fn pick_robot_folder(inbox: Inbox, ctx: egui::Context) -> Result<(), String> {
    web::pick_robot_folder(inbox, ctx)
}

/// Opens the browser's file chooser for a robot's `.zip`, or several of its files picked together (an MJCF and
/// its meshes, by name only: the loader finds them by name, [`crate::files::MemoryFiles::resolve`]); they arrive
/// in `inbox` as one [`IncomingRobot`]. As [`pick_scenario`], right after a click.
#[cfg(target_arch = "wasm32")]
pub fn pick_robot_files(inbox: Inbox, ctx: egui::Context) -> Result<(), String> {
    web::pick_robot_files(inbox, ctx)
}

#[cfg(target_arch = "wasm32")]
mod web {
    use super::{Inbox, Incoming, IncomingRobot};
    use wasm_bindgen::JsCast;
    use wasm_bindgen::prelude::*;

    /// The id of the chooser's `<input type=file>` (one at a time: a new pick replaces a cancelled one).
    const INPUT_ID: &str = "impedance-lab-upload";

    fn js(e: JsValue) -> String {
        e.as_string()
            .or_else(|| js_sys::JSON::stringify(&e).ok().and_then(|s| s.as_string()))
            .unwrap_or_else(|| "unknown JavaScript error".into())
    }

    fn document() -> Result<web_sys::Document, String> {
        web_sys::window()
            .and_then(|w| w.document())
            .ok_or_else(|| "no document".into())
    }

    pub fn pick_file(accept: &str, inbox: Inbox, ctx: egui::Context) -> Result<(), String> {
        file_input(
            |input| input.set_accept(accept),
            move |list| {
                let Some(file) = list.get(0) else { return };
                wasm_bindgen_futures::spawn_local(async move {
                    let name = file.name();
                    let incoming = if file.size() > super::MAX_SCENARIO_BYTES as f64 {
                        Incoming {
                            text: Err(super::too_large(&name, file.size())),
                            name,
                            dir: None,
                        }
                    } else {
                        match read_file(&file).await {
                            Ok(bytes) => Incoming::from_bytes(&name, None, &bytes),
                            Err(e) => Incoming {
                                name,
                                dir: None,
                                text: Err(e),
                            },
                        }
                    };
                    inbox.push(incoming);
                    ctx.request_repaint();
                });
            },
        )
    }

    /// A hidden `<input type=file>` (replacing a cancelled one), clicked; `on_change` gets its files.
    fn file_input(
        configure: impl FnOnce(&web_sys::HtmlInputElement),
        on_change: impl FnOnce(web_sys::FileList) + 'static,
    ) -> Result<(), String> {
        let document = document()?;
        if let Some(old) = document.get_element_by_id(INPUT_ID) {
            old.remove();
        }
        let input: web_sys::HtmlInputElement = document
            .create_element("input")
            .map_err(js)?
            .dyn_into()
            .map_err(|_| "not an input element".to_string())?;
        input.set_type("file");
        input.set_id(INPUT_ID);
        configure(&input);
        input.style().set_property("display", "none").map_err(js)?;
        document.body().ok_or("no body")?.append_child(&input).map_err(js)?;
        let chosen = input.clone();
        let callback = Closure::once_into_js(move || {
            let files = chosen.files();
            chosen.remove();
            if let Some(files) = files {
                on_change(files);
            }
        });
        input
            .add_event_listener_with_callback("change", callback.unchecked_ref())
            .map_err(js)?;
        input.click();
        Ok(())
    }

    /// The bytes of a picked file.
    async fn read_file(file: &web_sys::File) -> Result<Vec<u8>, String> {
        let buffer = wasm_bindgen_futures::JsFuture::from(file.array_buffer())
            .await
            .map_err(|e| format!("{}: {}", file.name(), js(e)))?;
        Ok(js_sys::Uint8Array::new(&buffer).to_vec())
    }

    /// A robot folder: the chooser picks a directory.
    pub fn pick_robot_folder(inbox: Inbox, ctx: egui::Context) -> Result<(), String> {
        file_input(
            |input| {
                // Chromium, Firefox and Safari all take the (non-standard) webkitdirectory attribute
                let _ = input.set_attribute("webkitdirectory", "");
                input.set_multiple(true);
            },
            move |list| {
                wasm_bindgen_futures::spawn_local(async move {
                    let robot = read_list(&list, "robot folder").await;
                    inbox.push_robot(robot);
                    ctx.request_repaint();
                });
            },
        )
    }

    /// A robot's `.zip`, or several of its files: the chooser picks files.
    pub fn pick_robot_files(inbox: Inbox, ctx: egui::Context) -> Result<(), String> {
        file_input(
            |input| input.set_multiple(true),
            move |list| {
                wasm_bindgen_futures::spawn_local(async move {
                    let robot = read_list(&list, "picked files").await;
                    inbox.push_robot(robot);
                    ctx.request_repaint();
                });
            },
        )
    }

    /// Every file of a chooser's list at its `webkitRelativePath` (a picked folder's, its own name first) or its
    /// name, read as one robot (`crate::web::upload::read_files`).
    async fn read_list(list: &web_sys::FileList, fallback_name: &str) -> IncomingRobot {
        let files = (0..list.length())
            .filter_map(|i| list.get(i))
            .map(|file| {
                let path = js_sys::Reflect::get(&file, &JsValue::from_str("webkitRelativePath"))
                    .ok()
                    .and_then(|v| v.as_string())
                    .filter(|p| !p.is_empty())
                    .unwrap_or_else(|| file.name());
                (path, file)
            })
            .collect();
        crate::web::upload::read_files(files, fallback_name).await
    }

    /// Clicks a temporary `<a download=name href=url>`.
    fn click_download(name: &str, url: &str) -> Result<(), String> {
        let document = document()?;
        let a: web_sys::HtmlAnchorElement = document
            .create_element("a")
            .map_err(js)?
            .dyn_into()
            .map_err(|_| "not an anchor element".to_string())?;
        a.set_href(url);
        a.set_download(name);
        let body = document.body().ok_or("no body")?;
        body.append_child(&a).map_err(js)?;
        a.click();
        a.remove();
        Ok(())
    }

    pub fn download_bytes(name: &str, mime: &str, bytes: &[u8]) -> Result<String, String> {
        let array = js_sys::Uint8Array::from(bytes);
        let parts = js_sys::Array::of1(&array);
        let options = web_sys::BlobPropertyBag::new();
        options.set_type(mime);
        let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &options).map_err(js)?;
        let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(js)?;
        let clicked = click_download(name, &url);
        // the download has its own reference to the blob once started
        let _ = web_sys::Url::revoke_object_url(&url);
        clicked?;
        Ok(format!("downloaded {name}"))
    }

    /// The browser encodes the PNG: the pixels go into a 2-D canvas, which gives a `data:image/png` URL.
    pub fn download_png(name: &str, width: u32, height: u32, rgba: &[u8]) -> Result<String, String> {
        let canvas: web_sys::HtmlCanvasElement = document()?
            .create_element("canvas")
            .map_err(js)?
            .dyn_into()
            .map_err(|_| "not a canvas".to_string())?;
        canvas.set_width(width);
        canvas.set_height(height);
        let context: web_sys::CanvasRenderingContext2d = canvas
            .get_context("2d")
            .map_err(js)?
            .ok_or("no 2-D canvas context")?
            .dyn_into()
            .map_err(|_| "not a 2-D context".to_string())?;
        let image = web_sys::ImageData::new_with_u8_clamped_array_and_sh(wasm_bindgen::Clamped(rgba), width, height)
            .map_err(js)?;
        context.put_image_data(&image, 0.0, 0.0).map_err(js)?;
        let url = canvas.to_data_url_with_type("image/png").map_err(js)?;
        click_download(name, &url)?;
        Ok(format!("downloaded {name}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bytes_must_be_utf8_text_of_a_scenario_size() {
        let ok = Incoming::from_bytes("a.toml", None, b"name = \"a\"");
        assert_eq!(ok.text.as_deref(), Ok("name = \"a\""));
        let binary = Incoming::from_bytes("a.stl", None, &[b'a', 0xff, 0xfe]);
        let e = binary.text.unwrap_err();
        assert!(e.starts_with("a.stl: not UTF-8") && e.contains("byte 1"), "{e}");
        let big = Incoming::from_bytes("big.toml", None, &vec![b' '; MAX_SCENARIO_BYTES + 1]);
        assert!(big.text.unwrap_err().contains("too large"));
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("big.toml");
        std::fs::write(&path, vec![b' '; MAX_SCENARIO_BYTES + 1]).expect("write");
        let e = Incoming::read(&path).text.unwrap_err();
        assert!(e.contains("big.toml") && e.contains("too large"), "{e}");
    }

    #[derive(Debug)]
    struct Dropped(std::path::PathBuf);

    impl egui::DroppedFile for Dropped {
        fn path(&self) -> &std::path::Path {
            &self.0
        }
        fn bytes(&self) -> Result<Vec<u8>, String> {
            std::fs::read(&self.0).map_err(|e| e.to_string())
        }
    }

    #[test]
    fn a_dropped_file_arrives_with_its_text_and_directory_or_why_not() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("d.toml");
        std::fs::write(&path, "y = 2").expect("write");
        let (inbox, ctx) = (Inbox::default(), egui::Context::default());
        receive_dropped(Arc::new(Dropped(path)), &inbox, &ctx);
        receive_dropped(Arc::new(Dropped(dir.path().join("none.toml"))), &inbox, &ctx);
        let files = inbox.take();
        assert_eq!(files.len(), 2);
        assert_eq!(files[0].text.as_deref(), Ok("y = 2"));
        assert_eq!(files[0].dir.as_deref(), Some(dir.path()));
        let e = files[1].text.clone().unwrap_err();
        assert!(e.contains("none.toml"), "{e}");
    }

    #[test]
    fn the_inbox_hands_over_each_file_once_in_order() {
        let inbox = Inbox::default();
        let other = inbox.clone();
        other.push(Incoming::from_bytes("1", None, b"a"));
        other.push(Incoming::from_bytes("2", None, b"b"));
        let names: Vec<String> = inbox.take().into_iter().map(|f| f.name).collect();
        assert_eq!(names, ["1", "2"]);
        assert!(inbox.take().is_empty());
    }
}
