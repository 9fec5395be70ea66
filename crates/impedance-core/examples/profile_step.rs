//! Profiling driver (callgrind / perf): `cargo run --release -p impedance-core --example profile_step -- MODE N`
//! from the repository root. MODE `fig3`: N whole fig3 runs (4000 steps each, rows only at the ends); `physics`:
//! N × 4000 bare steps of fig3's engine (step1 + step2, controls zero), the physics part of the same run;
//! `kinematics`, `crba`, `bias`, `jacobian`: N × 4000 calls of that kernel at fig3's start state.
use impedance_core::dynamics;
use impedance_core::sim::Simulator;
use impedance_core::simulation::Simulation;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mode = args.get(1).map_or("fig3", |s| s.as_str());
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let mut sim = Simulation::preset("fig3").expect("fig3 preset (run from the repository root)");
    let steps = sim.total_steps();
    let mut check = 0.0;
    let mut hash = 0u64;
    match mode {
        "fig3" => {
            for _ in 0..n {
                let mut sim = Simulation::preset("fig3").expect("fig3");
                let (_, summary) = sim.run(usize::MAX / 2, |_| {});
                check += sim.engine.data.qpos[1];
                hash = sim
                    .engine
                    .data
                    .qpos
                    .iter()
                    .chain(&sim.engine.data.qvel)
                    .fold(hash, |h, x| h.rotate_left(5) ^ x.to_bits());
                hash ^= format!("{summary:?}")
                    .bytes()
                    .fold(0u64, |h, b| h.rotate_left(7) ^ b as u64);
            }
        }
        "physics" => {
            for _ in 0..n * steps {
                sim.engine.step1();
                sim.engine.step2();
            }
            check += sim.engine.data.qpos[1];
        }
        "info" => {
            sim.control();
            let (m, d) = (&sim.engine.model, &sim.engine.data);
            println!(
                "nv {} nq {} bodies {} moving {} dof_bodies {} efc rows {} packed {} kinds {:?}",
                m.nv,
                m.nq,
                m.bodies.len(),
                d.moving.len(),
                d.dof_bodies.len(),
                d.efc.n,
                d.paths.packed_len(),
                &d.efc.kind[..d.efc.n]
            );
            for i in 0..m.nv {
                print!("{:?} ", d.paths.path(i));
            }
            println!();
            let mut hist = std::collections::BTreeMap::new();
            for _ in 0..steps {
                sim.step();
                let d = &sim.engine.data;
                *hist
                    .entry((d.efc.n, format!("{:?}", &d.efc.kind[..d.efc.n])))
                    .or_insert(0) += 1;
            }
            println!("rows over fig3: {hist:?}");
        }
        kernel => {
            let (m, d) = (&sim.engine.model, &mut sim.engine.data);
            let site = m.site_id("right_ee").unwrap();
            let (mut jp, mut jr) = (vec![0.0; 3 * m.nv], vec![0.0; 3 * m.nv]);
            for _ in 0..n * steps {
                match kernel {
                    "kinematics" => dynamics::body_kinematics(m, d),
                    "crba" => dynamics::crba(m, d),
                    "bias" => dynamics::bias_forces(m, d),
                    "jacobian" => dynamics::jacobian_site(m, d, site, &mut jp, &mut jr),
                    _ => panic!("unknown mode {kernel}"),
                }
                std::hint::black_box(&mut *d);
            }
        }
    }
    println!("{mode} x{n}: {steps} steps per run, check {check}, state+summary hash {hash:016x}");
}
