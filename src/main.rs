//! `impedance-lab` command line. For now: `info MODEL.xml` describes a model as our loader compiles it.

use anyhow::Context;
use clap::{Parser, Subcommand};
use impedance_lab::dynamics::Engine;
use impedance_lab::mjcf::{LoadOptions, load_file};
use impedance_lab::model::{JointKind, Model};
use impedance_lab::sim::Simulator;
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "impedance-lab",
    version,
    about = "Impedance control laboratory for the Baxter robot"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print a model's degrees of freedom, joints, bodies, sites, actuators and the loader's warnings.
    Info {
        /// MJCF file, e.g. assets/baxter/baxter.xml
        model: PathBuf,
        /// Directory to resolve mesh files against (overrides the model's meshdir)
        #[arg(long)]
        meshes: Option<PathBuf>,
    },
    /// Step a model with zero torque and print simulation steps per second (wall clock).
    Bench {
        /// MJCF file
        #[arg(default_value = "assets/baxter/baxter.xml")]
        model: PathBuf,
        /// Number of steps
        #[arg(long, default_value_t = 100_000)]
        steps: u64,
    },
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Info { model, meshes } => {
            let loaded = load_file(&model, &LoadOptions { mesh_dir: meshes })
                .with_context(|| format!("loading {}", model.display()))?;
            print!("{}", describe(&loaded.model));
            if loaded.warnings.is_empty() {
                println!("warnings: none");
            } else {
                println!("warnings ({}):", loaded.warnings.len());
                for w in &loaded.warnings {
                    println!("  {w}");
                }
            }
        }
        Command::Bench { model, steps } => {
            let loaded =
                load_file(&model, &LoadOptions::default()).with_context(|| format!("loading {}", model.display()))?;
            let mut engine = Engine::new(loaded.model);
            let start = std::time::Instant::now();
            for _ in 0..steps {
                engine.step();
            }
            let secs = start.elapsed().as_secs_f64();
            println!(
                "{steps} steps in {secs:.3} s: {:.0} steps/s ({:.3} µs/step)",
                steps as f64 / secs,
                1e6 * secs / steps as f64
            );
        }
    }
    Ok(())
}

fn describe(m: &Model) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(s, "model: {}", m.name);
    let _ = writeln!(
        s,
        "nq = {}, nv = {}, nu = {}, bodies = {} (with world), geoms = {}, timestep = {} s, integrator = {:?}, gravity = [{}, {}, {}]",
        m.nq,
        m.nv,
        m.nu(),
        m.bodies.len(),
        m.geoms.len(),
        m.opt.timestep_s,
        m.opt.integrator,
        m.opt.gravity_m_per_s2.x,
        m.opt.gravity_m_per_s2.y,
        m.opt.gravity_m_per_s2.z
    );
    let _ = writeln!(s, "joints ({}):", m.joints.len());
    for j in &m.joints {
        let kind = match j.kind {
            JointKind::Hinge => "hinge",
            JointKind::Slide => "slide",
        };
        let range = match j.range {
            Some((lo, hi)) => format!("[{lo}, {hi}]"),
            None => "unlimited".into(),
        };
        let _ = writeln!(
            s,
            "  {:<28} {kind:<6} dof {:>2}  body {:<24} range {range}",
            j.name, j.dof, m.bodies[j.body].name
        );
    }
    let _ = writeln!(s, "bodies ({}):", m.bodies.len());
    for (i, b) in m.bodies.iter().enumerate() {
        let parent = if i == 0 {
            "-".to_string()
        } else {
            m.bodies[b.parent].name.clone()
        };
        let _ = writeln!(
            s,
            "  {:<28} parent {parent:<24} mass {:.6} kg",
            b.name, b.inertial.mass_kg
        );
    }
    let _ = writeln!(s, "sites ({}):", m.sites.len());
    for st in &m.sites {
        let _ = writeln!(s, "  {:<28} body {}", st.name, m.bodies[st.body].name);
    }
    let _ = writeln!(s, "actuators ({}):", m.actuators.len());
    for a in &m.actuators {
        let range = match a.ctrlrange {
            Some((lo, hi)) => format!("ctrlrange [{lo}, {hi}]"),
            None => "unlimited".into(),
        };
        let _ = writeln!(
            s,
            "  {:<28} motor on {:<24} gear {} {range}",
            a.name, m.joints[a.joint].name, a.gear
        );
    }
    s
}
