//! A loopback static server (127.0.0.1, port 0) for `../shared/assets/baxter/meshes/`, std only: a thread that
//! answers a bounded number of requests and stops by itself (also after a deadline), optionally corrupting or
//! refusing one file.
#![allow(dead_code)]

use std::io::{BufRead, BufReader, Write};
use std::net::TcpListener;
use std::path::Path;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

pub const MESHES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/baxter/meshes");

#[derive(Clone, Copy)]
pub enum Fault {
    None,
    /// Serve this file with one byte changed (same length).
    Corrupt(&'static str),
    /// Answer 404 for this file.
    Missing(&'static str),
}

/// Serves `MESHES` on 127.0.0.1 for at most `max_requests` requests or 60 s; returns the base URL and the thread
/// (which returns the number of requests it answered).
pub fn serve(max_requests: usize, fault: Fault) -> (String, JoinHandle<usize>) {
    serve_dir(MESHES, max_requests, fault)
}

/// [`serve`] for another directory (`root`, e.g. the shared Menagerie folders).
pub fn serve_dir(root: &'static str, max_requests: usize, fault: Fault) -> (String, JoinHandle<usize>) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    listener.set_nonblocking(true).unwrap();
    let base = format!("http://{}", listener.local_addr().unwrap());
    let handle = std::thread::spawn(move || {
        let deadline = Instant::now() + Duration::from_secs(60);
        let mut served = 0;
        while served < max_requests && Instant::now() < deadline {
            let (stream, _) = match listener.accept() {
                Ok(s) => s,
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                    std::thread::sleep(Duration::from_millis(5));
                    continue;
                }
                Err(e) => panic!("accept: {e}"),
            };
            stream.set_nonblocking(false).unwrap();
            stream.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
            let mut reader = BufReader::new(stream);
            let mut request_line = String::new();
            if reader.read_line(&mut request_line).is_err() {
                continue;
            }
            loop {
                let mut header = String::new();
                match reader.read_line(&mut header) {
                    Ok(0) | Err(_) => break,
                    Ok(_) if header == "\r\n" || header == "\n" => break,
                    Ok(_) => {}
                }
            }
            served += 1;
            let path = request_line
                .split_whitespace()
                .nth(1)
                .unwrap_or("/")
                .trim_start_matches('/')
                .to_string();
            let file = (!path.contains(".."))
                .then(|| std::fs::read(Path::new(root).join(&path)).ok())
                .flatten();
            let (status, body) = match (fault, file) {
                (Fault::Missing(p), _) if p == path => ("404 Not Found", b"not found".to_vec()),
                (_, None) => ("404 Not Found", b"not found".to_vec()),
                (Fault::Corrupt(p), Some(mut bytes)) if p == path => {
                    let mid = bytes.len() / 2;
                    bytes[mid] ^= 0xff;
                    ("200 OK", bytes)
                }
                (_, Some(bytes)) => ("200 OK", bytes),
            };
            let mut stream = reader.into_inner();
            let head = format!(
                "HTTP/1.1 {status}\r\nContent-Length: {}\r\nContent-Type: application/octet-stream\r\n\
                 Connection: close\r\n\r\n",
                body.len()
            );
            let _ = stream.write_all(head.as_bytes()).and_then(|_| stream.write_all(&body));
        }
        served
    });
    (base, handle)
}

/// No temporary (`.part`) file anywhere under `dir`.
pub fn no_temp_files(dir: &Path) -> bool {
    std::fs::read_dir(dir).map_or(true, |rd| {
        rd.flatten().all(|e| {
            let p = e.path();
            if p.is_dir() {
                no_temp_files(&p)
            } else {
                !e.file_name().to_string_lossy().contains(".part")
            }
        })
    })
}
