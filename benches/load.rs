//! Load time of generated MJCF models as they grow: N bodies with one hinge and one geom each, as a flat list
//! under the world (a wide tree: diagonal mass matrix) and as chains of 100 bodies (a forest of deep chains),
//! N = 1k, 5k, 20k. Loading is linear in N (issue: 20k flat bodies took 15 s before), so the per-body time
//! should stay about the same across sizes.
//!
//! `cargo bench --bench load`

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use impedance_lab::mjcf::{LoadOptions, load_str};
use std::hint::black_box;
use std::path::Path;

/// `n` bodies with one hinge each, in chains of `depth` bodies under the world (1: a flat list).
fn model_text(n: usize, depth: usize) -> String {
    let mut s = String::from("<mujoco><worldbody>\n");
    let mut open = 0;
    for _ in 0..n {
        s.push_str("<body><joint type=\"hinge\"/><geom size=\".01\"/>");
        open += 1;
        if open == depth {
            s.push_str(&"</body>".repeat(open));
            s.push('\n');
            open = 0;
        }
    }
    s.push_str(&"</body>".repeat(open));
    s.push_str("</worldbody></mujoco>\n");
    s
}

fn load(c: &mut Criterion) {
    let mut group = c.benchmark_group("load");
    group.sample_size(10);
    for (shape, depth) in [("flat", 1), ("chains_of_100", 100)] {
        for n in [1_000, 5_000, 20_000] {
            let xml = model_text(n, depth);
            group.throughput(Throughput::Elements(n as u64));
            group.bench_with_input(BenchmarkId::new(shape, n), &xml, |b, xml| {
                b.iter(|| {
                    let loaded = load_str(black_box(xml), "generated.xml", Path::new("."), &LoadOptions::default())
                        .expect("the generated model loads");
                    black_box(loaded.model.nv)
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, load);
criterion_main!(benches);
