//! A gain sweep's point is exactly the scenario run with those gains; its CSV is in grid order whatever the
//! threads or shards (shards merged in any order give the same bytes as one run); a diverging point is a
//! result with its time; bad parameters, ranges, metrics and shard sets are refused naming the flag or directory.

use impedance_lab::cli::Cli;
use impedance_lab::mjcf::{LoadOptions, load_str};
use impedance_lab::scenario::{BAXTER_XML, PRESETS, Scenario};
use impedance_lab::simulation::{RunLimits, Simulation};
use impedance_lab::sweep::merge::merge_to_dir;
use impedance_lab::sweep::spec::MAX_POINTS;
use impedance_lab::sweep::{Axis, Grid, Metric, Shard, Sweep, SweepBase, SweepRecord, csv_text, run_to_dir};
use std::path::{Path, PathBuf};

const FIG3: &str = "assets/scenarios/fig3.toml";

fn fig3_text() -> &'static str {
    PRESETS.iter().find(|(f, _)| *f == "fig3.toml").expect("fig3 preset").1
}

fn fig3_base() -> SweepBase {
    let scenario = Scenario::from_toml(fig3_text(), FIG3).expect("fig3 parses");
    let model = load_str(
        BAXTER_XML,
        "assets/baxter/baxter.xml",
        Path::new("assets/baxter"),
        &LoadOptions::default(),
    )
    .expect("Baxter loads")
    .model;
    SweepBase::new(scenario, FIG3, fig3_text(), model)
}

fn axes(specs: &[&str]) -> Vec<Axis> {
    specs.iter().map(|s| Axis::parse(s).expect(s)).collect()
}

/// fig3 shortened to `duration_s` (each point a few hundred steps: the tests stay a few seconds in debug).
fn sweep(specs: &[&str], metrics: &[Metric], duration_s: f64) -> Sweep {
    Sweep::prepare(
        fig3_base(),
        axes(specs),
        metrics.to_vec(),
        Some(duration_s),
        &RunLimits::default(),
    )
    .expect("the sweep is valid")
}

/// fig3's text with the right arm's position gains and the duration replaced, run directly as `run` does.
fn direct_run(k: f64, b: f64, duration_s: f64) -> impedance_lab::simulation::Summary {
    let text = fig3_text()
        .replacen(
            "stiffness = 500.0\ndamping = 10.0",
            &format!("stiffness = {k:?}\ndamping = {b:?}"),
            1,
        )
        .replace("duration = 4.0", &format!("duration = {duration_s:?}"));
    assert_ne!(text, fig3_text(), "the gains were replaced");
    let scenario = Scenario::from_toml(&text, "edited fig3").expect("edited fig3 parses");
    assert_eq!(scenario.arms["right"].terms.len(), 1);
    let mut sim = Simulation::new(scenario, "edited fig3", Path::new(".")).expect("edited fig3 builds");
    sim.run(1000, |_| {}).1
}

fn no_progress() {}

#[test]
fn a_point_equals_a_direct_run_with_its_gains_and_rows_are_in_grid_order() {
    let s = sweep(
        &["right.position.k=100,300,1000", "right.position.b=5..20:lin:3"],
        &[Metric::TaskRms, Metric::MaxTorque, Metric::Diverged],
        0.3,
    );
    let rows = s.run_points(None, Some(2), &no_progress).expect("runs");
    assert_eq!(rows.len(), 9);
    let csv = csv_text(&s.spec, &rows);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "index,right.position.k,right.position.b,task_rms_m,max_torque_nm,diverged,diverged_at_s"
    );
    assert_eq!(lines.len(), 10);
    // the last axis changes fastest: point 4 is k = 300 (second), b = 12.5 (second of 5, 12.5, 20)
    assert!(lines[5].starts_with("4,300,12.5,"), "{}", lines[5]);
    assert!(lines[9].starts_with("8,1000,20,"), "{}", lines[9]);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r.index, i);
        assert!(
            lines[i + 1].ends_with(",0,"),
            "fig3's gains near its own do not diverge: {}",
            lines[i + 1]
        );
    }
    // exact: the same scenario, the same arithmetic in the same order, whether the gains came from the file
    // or from the sweep
    for i in [0, 4, 8] {
        let (k, b) = (rows[i].values[0], rows[i].values[1]);
        let direct = direct_run(k, b, 0.3);
        let right = &direct.arms["right"];
        assert_eq!(
            rows[i].metrics[0],
            right.task_error.expect("a task target").rms,
            "point {i}"
        );
        assert_eq!(rows[i].metrics[1], right.max_abs_torque_nm, "point {i}");
        assert!(direct.unstable.is_none());
    }
    // stiffer tracks the circle's start better: task RMS falls as k rises at b = 12.5
    let rms: Vec<f64> = [1, 4, 7].iter().map(|&i| rows[i].metrics[0]).collect();
    assert!(rms[0] > rms[1] && rms[1] > rms[2], "{rms:?}");
}

#[test]
fn an_unstable_corner_diverges_and_says_when() {
    let s = sweep(
        &["right.position.k=500,10000000", "right.position.b=10"],
        &[Metric::MaxTorque, Metric::Diverged],
        0.3,
    );
    let rows = s.run_points(None, Some(1), &no_progress).expect("runs");
    assert_eq!(rows[0].diverged_at_s, None);
    let t = rows[1]
        .diverged_at_s
        .expect("k = 1e7 N/m at a 1 ms Euler step diverges");
    assert!(t > 0.0 && t < 0.3, "diverged at {t} s");
    let direct = direct_run(1e7, 10.0, 0.3);
    let d = direct.unstable.expect("the direct run diverges too");
    assert_eq!(d.time_s, t, "the same run, the same step");
    let csv = csv_text(&s.spec, &rows);
    let last = csv.lines().nth(2).expect("row 1");
    assert!(
        last.ends_with(&format!(",1,{}", impedance_lab::sweep::csv_num(t))),
        "{last}"
    );
}

#[test]
fn threads_and_shards_do_not_change_the_csv() {
    let s = sweep(
        &["right.position.k=100..1000:log:3", "right.position.b=5,20"],
        &[Metric::TaskRms, Metric::Diverged],
        0.1,
    );
    let one = csv_text(&s.spec, &s.run_points(None, Some(1), &no_progress).expect("runs"));
    let two = csv_text(&s.spec, &s.run_points(None, Some(2), &no_progress).expect("runs"));
    assert_eq!(one, two);

    let tmp = tempfile::tempdir().expect("temp dir");
    let whole = tmp.path().join("whole");
    let outcome = run_to_dir(&s, &whole, None, Some(2), &no_progress).expect("whole sweep");
    assert_eq!(outcome.points, 6);
    assert_eq!(std::fs::read_to_string(whole.join("sweep.csv")).expect("csv"), one);
    for m in ["task_rms", "diverged"] {
        let png = std::fs::read(whole.join(format!("heatmap_{m}.png"))).expect("heatmap");
        let info = png::Decoder::new(std::io::Cursor::new(png)).read_info().expect("a PNG");
        assert_eq!((info.info().width, info.info().height), (900, 640));
    }
    let shard_dir = |i: usize| tmp.path().join(format!("shard{i}"));
    let mut seen = Vec::new();
    for i in 1..=3 {
        let shard = Shard { index: i, count: 3 };
        let o = run_to_dir(&s, &shard_dir(i), Some(shard), Some(1), &no_progress).expect("shard");
        assert_eq!(o.points, 2);
        assert!(
            !shard_dir(i).join("heatmap_task_rms.png").exists(),
            "a shard draws no heatmaps"
        );
        seen.extend(shard.indices(6));
    }
    seen.sort_unstable();
    assert_eq!(seen, (0..6).collect::<Vec<_>>());
    for (k, order) in [[3, 1, 2], [1, 2, 3]].iter().enumerate() {
        let merged = tmp.path().join(format!("merged{k}"));
        let dirs: Vec<PathBuf> = order.iter().map(|&i| shard_dir(i)).collect();
        let o = merge_to_dir(&dirs, &merged).expect("merge");
        assert_eq!(o.points, 6);
        assert_eq!(
            std::fs::read(merged.join("sweep.csv")).expect("merged csv"),
            std::fs::read(whole.join("sweep.csv")).expect("whole csv"),
            "byte-identical"
        );
        assert!(merged.join("heatmap_task_rms.png").exists());
        let record = |d: &Path| -> SweepRecord {
            serde_json::from_str(&std::fs::read_to_string(d.join("sweep.json")).expect("json")).expect("record")
        };
        assert_eq!(record(&merged), record(&whole));
    }

    // what a merge refuses, naming the directory
    let text = |r: Result<_, impedance_lab::sweep::SweepError>| r.expect_err("refused").to_string();
    let e = text(merge_to_dir(&[shard_dir(1), shard_dir(2)], &tmp.path().join("m1")));
    assert!(e.contains("shard1") && e.contains("missing: 3/3"), "{e}");
    let e = text(merge_to_dir(
        &[shard_dir(1), shard_dir(2), shard_dir(2), shard_dir(3)],
        &tmp.path().join("m2"),
    ));
    assert!(e.contains("shard2") && e.contains("given twice"), "{e}");
    let e = text(merge_to_dir(std::slice::from_ref(&whole), &tmp.path().join("m3")));
    assert!(e.contains("whole") && e.contains("not a shard"), "{e}");
    // a shard of another sweep (another duration)
    let other = sweep(
        &["right.position.k=100..1000:log:3", "right.position.b=5,20"],
        &[Metric::TaskRms, Metric::Diverged],
        0.05,
    );
    let odd = tmp.path().join("odd");
    run_to_dir(&other, &odd, Some(Shard { index: 2, count: 3 }), Some(1), &no_progress).expect("odd shard");
    let e = text(merge_to_dir(
        &[shard_dir(1), odd.clone(), shard_dir(3)],
        &tmp.path().join("m4"),
    ));
    assert!(e.contains("odd") && e.contains("duration_s"), "{e}");
    // a shard whose rows were tampered with
    let csv = std::fs::read_to_string(shard_dir(3).join("sweep.csv")).expect("csv");
    std::fs::write(shard_dir(3).join("sweep.csv"), csv.replacen("\n2,", "\n5,", 1)).expect("write");
    let e = text(merge_to_dir(
        &[shard_dir(1), shard_dir(2), shard_dir(3)],
        &tmp.path().join("m5"),
    ));
    assert!(e.contains("shard3") && e.contains("sweep.csv line 2"), "{e}");
}

#[test]
fn shards_are_disjoint_and_cover_the_grid() {
    for total in [1, 2, 7, 100, 101] {
        for count in 1..=total.min(12) {
            let mut all: Vec<usize> = (1..=count)
                .flat_map(|index| Shard { index, count }.indices(total))
                .collect();
            assert_eq!(all.len(), total, "{count} shards of {total}: no point twice");
            all.sort_unstable();
            assert_eq!(all, (0..total).collect::<Vec<_>>());
        }
    }
    let g = Grid::new(axes(&["right.position.k=1..4:lin:4", "right.position.b=1,2,3"])).expect("grid");
    for i in 0..g.len() {
        assert_eq!(g.index(&g.coords(i)), i);
    }
    assert_eq!(g.values(5), vec![2.0, 3.0]);
}

#[test]
fn values_are_spaced_as_asked() {
    let a = Axis::parse("right.position.k=10..1000:log:5").expect("log");
    let want = [10.0, 31.622776601683793, 100.0, 316.22776601683796, 1000.0];
    for (v, w) in a.values.iter().zip(want) {
        // 10^(1 + i/2) by exp/ln: within a few ulps of the decimal value
        assert!((v - w).abs() <= 1e-12 * w, "{v} vs {w}");
    }
    assert_eq!((a.values[0], a.values[4]), (10.0, 1000.0), "the ends exact");
    let l = Axis::parse("right.position.b=1..2:lin:5").expect("lin");
    assert_eq!(l.values, vec![1.0, 1.25, 1.5, 1.75, 2.0]);
}

#[test]
fn bad_specs_are_refused_naming_what_is_wrong() {
    for (spec, says) in [
        ("right.position.k", "expected PATH=VALUES"),
        ("right.position.q=1,2", "fields are k, b"),
        ("right.gravity.k=1,2", "no gains to vary"),
        ("right.grip.k=1,2", "not a term"),
        ("right.k=1,2", "<arm>.<term>.<field>"),
        ("right.position.k=1000..10:log:5", "must be below the end"),
        ("right.position.k=0..10:log:3", "needs a start > 0"),
        ("right.position.k=1..10:log:1001", "from 2 to 1000"),
        ("right.position.k=1..10:log:1", "from 2 to 1000"),
        ("right.position.k=1..10:cubic:4", "not a spacing"),
        ("right.position.k=1..10", "not a number"),
        ("right.position.k=-1,2", "must be finite and > 0"),
        ("right.position.k=0,2", "must be finite and > 0"),
        ("right.position.k=3,2", "increasing order"),
        ("right.position.k=1,nan", "not finite"),
    ] {
        let e = Axis::parse(spec).err().unwrap_or_else(|| panic!("{spec} accepted"));
        assert!(e.contains(says), "{spec}: {e}");
    }
    assert!(Axis::parse("right.orientation.b=0,1").is_ok(), "b_θ may be 0");
    let e = Grid::new(axes(&[
        "right.position.k=1..2:lin:1000",
        "right.position.b=1..2:lin:11",
    ]))
    .unwrap_err();
    assert!(e.contains("11000 points") && e.contains(&MAX_POINTS.to_string()), "{e}");
    let e = Grid::new(axes(&["right.position.k=1,2", "right.position.k=3"])).unwrap_err();
    assert!(e.contains("varied twice"), "{e}");

    let prepare = |specs: &[&str], metrics: &[Metric]| {
        Sweep::prepare(
            fig3_base(),
            axes(specs),
            metrics.to_vec(),
            Some(0.01),
            &RunLimits::default(),
        )
        .expect_err("refused")
        .to_string()
    };
    let e = prepare(&["middle.position.k=1,2"], &[]);
    assert!(
        e.starts_with("--vary") && e.contains("no arm `middle`") && e.contains("left, right"),
        "{e}"
    );
    let e = prepare(&["right.joint.k=1,2"], &[]);
    assert!(e.contains("has no joint term") && e.contains("position"), "{e}");
    let e = prepare(&["right.position.k=1,2"], &[Metric::FinalJointError]);
    assert!(e.starts_with("--metric") && e.contains("final_joint_error"), "{e}");
    let e = prepare(&["right.position.k=1,2"], &[Metric::MaxTorque, Metric::MaxTorque]);
    assert!(e.contains("named twice"), "{e}");
    let limits = RunLimits {
        max_steps: 100,
        ..RunLimits::default()
    };
    let e = Sweep::prepare(fig3_base(), axes(&["right.position.k=1,2"]), vec![], None, &limits)
        .expect_err("4000 steps > 100")
        .to_string();
    assert!(e.contains("4000 steps") && e.contains("--max-steps"), "{e}");
    // a --duration beyond the step limit is the flag's fault, named as such (not the file's `duration`)
    let e = Sweep::prepare(
        fig3_base(),
        axes(&["right.position.k=1,2"]),
        vec![],
        Some(1e9),
        &RunLimits::default(),
    )
    .expect_err("1e12 steps")
    .to_string();
    assert!(e.starts_with("--duration: 1e9 s") && e.contains("--max-steps"), "{e}");
    assert!(!e.contains(".toml: duration"), "{e}");

    for (shard, ok) in [
        ("1/1", true),
        ("3/8", true),
        ("0/3", false),
        ("4/3", false),
        ("a/b", false),
        ("2", false),
    ] {
        assert_eq!(Shard::parse(shard).is_ok(), ok, "{shard}");
    }
    let g = Grid::new(axes(&["right.position.k=1,2"])).expect("grid");
    assert!(
        g.check_shard(Shard { index: 1, count: 3 })
            .unwrap_err()
            .contains("more shards")
    );

    // on the command line the flag is named (clap's usage error, exit 2)
    use clap::Parser;
    let e = Cli::try_parse_from([
        "impedance-lab",
        "sweep",
        "fig3",
        "--vary",
        "right.position.k=0..1:log:3",
        "--out",
        "x",
    ])
    .expect_err("refused")
    .to_string();
    assert!(e.contains("--vary") && e.contains("start > 0"), "{e}");
    let e = Cli::try_parse_from([
        "impedance-lab",
        "sweep",
        "fig3",
        "--vary",
        "right.position.k=1,2",
        "--metric",
        "speed",
        "--out",
        "x",
    ])
    .expect_err("refused")
    .to_string();
    assert!(e.contains("--metric") && e.contains("task_rms"), "{e}");
    let e = Cli::try_parse_from([
        "impedance-lab",
        "sweep",
        "fig3",
        "--vary",
        "right.position.k=1,2",
        "--shard",
        "5/4",
        "--out",
        "x",
    ])
    .expect_err("refused")
    .to_string();
    assert!(e.contains("--shard"), "{e}");
}
