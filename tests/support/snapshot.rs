//! Golden images (`tests/snapshots/NAME.png`) and the one tolerance they are compared with.
//! `IMPEDANCE_LAB_UPDATE_SNAPSHOTS=1` rewrites the goldens; a failed comparison writes `NAME.new.png` and
//! `NAME.diff.png` (|difference| × 8) next to the golden.
#![allow(dead_code)]

use impedance_lab::render::{Frame, read_png};
use std::path::PathBuf;

/// Golden tolerance, from measurements on Debian 12's Mesa 22.3.6 (llvmpipe, LLVM 15), 480×270, MSAA 4×:
/// - run to run on one adapter: bit-identical (mean |Δ| 0, no pixel differs), GL and Vulkan alike, and with
///   `LP_NUM_THREADS` 1 or 8;
/// - llvmpipe GL (`WGPU_BACKEND=gl`) against lavapipe Vulkan (which wrote the goldens): mean |Δ| 0.0005 (fig3)
///   and 0.0004 (fig7) per channel, 1 pixel of 129 600 (7.7e-6) off by more than 24/255.
///
/// The limits sit ~30× above those and well below the smallest change the scene tests care about: turning the
/// right wrist by 0.5 rad changes ~340 pixels (2.6e-3) — asserted to fail this tolerance in `tests/render_offscreen.rs`.
pub const MAX_MEAN_ABS_DIFF: f64 = 0.02;
/// A pixel "differs" when one of its channels is off by more than this many 255ths.
pub const PIXEL_THRESHOLD: u8 = 24;
pub const MAX_DIFFERING_FRACTION: f64 = 2e-4;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diff {
    pub mean_abs: f64,
    pub differing_fraction: f64,
}

pub fn diff(a: &[u8], b: &[u8], threshold: u8) -> Diff {
    assert_eq!(a.len(), b.len());
    let (mut sum, mut differing) = (0u64, 0usize);
    for (pa, pb) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
        let d = (0..3).map(|c| pa[c].abs_diff(pb[c])).collect::<Vec<_>>();
        sum += d.iter().map(|&v| v as u64).sum::<u64>();
        differing += usize::from(d.iter().any(|&v| v > threshold));
    }
    let pixels = a.len() / 4;
    Diff {
        mean_abs: sum as f64 / (3 * pixels) as f64,
        differing_fraction: differing as f64 / pixels as f64,
    }
}

pub fn snapshot(frame: &Frame, name: &str) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots");
    let golden = dir.join(format!("{name}.png"));
    if std::env::var("IMPEDANCE_LAB_UPDATE_SNAPSHOTS").is_ok_and(|v| v == "1") {
        frame.save_png(&golden).unwrap();
        eprintln!("updated {}", golden.display());
        return;
    }
    let new = dir.join(format!("{name}.new.png"));
    let Ok((w, h, expected)) = read_png(&golden) else {
        frame.save_png(&new).unwrap();
        panic!(
            "{} is missing; wrote {} (IMPEDANCE_LAB_UPDATE_SNAPSHOTS=1 accepts it)",
            golden.display(),
            new.display()
        );
    };
    assert_eq!((w, h), (frame.width, frame.height), "{name}: golden size");
    let d = diff(&expected, &frame.rgba, PIXEL_THRESHOLD);
    eprintln!("{name}: {d:?}");
    if d.mean_abs > MAX_MEAN_ABS_DIFF || d.differing_fraction > MAX_DIFFERING_FRACTION {
        frame.save_png(&new).unwrap();
        let amplified: Vec<u8> = expected
            .chunks_exact(4)
            .zip(frame.rgba.chunks_exact(4))
            .flat_map(|(a, b)| {
                let c = |i: usize| a[i].abs_diff(b[i]).saturating_mul(8);
                [c(0), c(1), c(2), 255]
            })
            .collect();
        let diff_png = dir.join(format!("{name}.diff.png"));
        impedance_lab::render::write_png(&diff_png, w, h, &amplified).unwrap();
        panic!(
            "{name}: mean |Δ| {:.3} (max {MAX_MEAN_ABS_DIFF}), {:.4} of pixels differ by > {PIXEL_THRESHOLD}/255 \
             (max {MAX_DIFFERING_FRACTION}); see {} and {}",
            d.mean_abs,
            d.differing_fraction,
            new.display(),
            diff_png.display()
        );
    }
}
