//! Steps per second, measured the same way natively (`impedance-lab bench`) and in the browser (`?bench`), so
//! that the two figures compare: an untimed warm-up, then several rounds, each from a freshly made state (the same
//! sequence of states every round — Baxter's arms settling onto their joint limits, which costs the constraint
//! solve), and the best round as the figure (the steady-state speed: other work on the machine, or a JIT still
//! compiling, only ever slows a round down); the median is given beside it.
//!
//! The clock is passed in (`std::time::Instant` natively, `performance.now()` in the browser) so that this core
//! stays free of platform code.

/// The untimed warm-up both benches use: long enough for V8 to replace its baseline (Liftoff) code of the hot
/// functions with optimised code, which it compiles in the background and which takes a while for a large module.
pub const WARM_UP_S: f64 = 1.5;
/// Steps per round when none are asked for (`impedance-lab bench`, `?bench`).
pub const DEFAULT_STEPS: u64 = 100_000;
/// Timed rounds of both benches: the best is the figure.
pub const DEFAULT_ROUNDS: u32 = 5;

/// What [`time_steps`] measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Throughput {
    /// Steps per round.
    pub steps: u64,
    /// Timed rounds.
    pub rounds: u32,
    /// Steps per second of the fastest round.
    pub best_steps_per_s: f64,
    /// Steps per second of the median round.
    pub median_steps_per_s: f64,
}

impl Throughput {
    /// One line for a console: `{steps} steps, best of {rounds} rounds: N steps/s (x µs/step); median M steps/s`.
    pub fn line(&self) -> String {
        format!(
            "{} steps, best of {} rounds: {:.0} steps/s ({:.3} µs/step); median {:.0} steps/s",
            self.steps,
            self.rounds,
            self.best_steps_per_s,
            1e6 / self.best_steps_per_s,
            self.median_steps_per_s
        )
    }
}

/// Times `step` on states made by `make`: first at least `steps / 4` steps and `warm_up_s` seconds untimed, then
/// `rounds` rounds of `steps` steps, each on a new state. `now_s` is a monotonic clock in seconds. `steps` and
/// `rounds` of zero count as one.
pub fn time_steps<S>(
    make: impl Fn() -> S,
    mut step: impl FnMut(&mut S),
    steps: u64,
    rounds: u32,
    warm_up_s: f64,
    now_s: impl Fn() -> f64,
) -> Throughput {
    let steps = steps.max(1);
    let rounds = rounds.max(1);
    let mut state = make();
    let (t_warm, mut n) = (now_s(), 0);
    while n < steps / 4 || now_s() - t_warm < warm_up_s {
        step(&mut state);
        n += 1;
    }
    let mut rates: Vec<f64> = (0..rounds)
        .map(|_| {
            let mut state = make();
            let t0 = now_s();
            for _ in 0..steps {
                step(&mut state);
            }
            // a clock coarser than the round (the browser may round performance.now() to 0.1 ms) still gives a
            // finite figure
            steps as f64 / (now_s() - t0).max(1e-9)
        })
        .collect();
    rates.sort_by(f64::total_cmp);
    Throughput {
        steps,
        rounds,
        best_steps_per_s: rates[rates.len() - 1],
        median_steps_per_s: rates[rates.len() / 2],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    /// A fake clock that advances 1 ms per step and, in the second round only, 3 ms: the best round is 1000
    /// steps/s, the median of three rounds too, and every round starts from a fresh state.
    #[test]
    fn best_and_median_rounds_from_fresh_states() {
        let clock_ms = Cell::new(0u64);
        let made = Cell::new(0u32);
        let t = time_steps(
            || {
                made.set(made.get() + 1);
                0u64
            },
            |n: &mut u64| {
                *n += 1;
                let slow = made.get() == 3; // warm-up state is 1, the first round 2, the second 3
                clock_ms.set(clock_ms.get() + if slow { 3 } else { 1 });
            },
            100,
            3,
            0.0,
            || clock_ms.get() as f64 / 1000.0,
        );
        assert_eq!(made.get(), 4, "one warm-up state and one per round");
        assert_eq!((t.steps, t.rounds), (100, 3));
        assert!((t.best_steps_per_s - 1000.0).abs() < 1e-9, "{t:?}");
        assert!((t.median_steps_per_s - 1000.0).abs() < 1e-9, "{t:?}");
        assert!(
            t.line()
                .starts_with("100 steps, best of 3 rounds: 1000 steps/s (1000.000 µs/step)"),
            "{}",
            t.line()
        );
    }

    #[test]
    fn the_warm_up_runs_for_its_time_and_a_quarter_of_the_steps() {
        let clock_ms = Cell::new(0u64);
        let warm_steps = Cell::new(0u64);
        let in_round = Cell::new(false);
        time_steps(
            || {
                // the first call makes the warm-up state; every later one starts a round
                if warm_steps.get() > 0 || clock_ms.get() > 0 {
                    in_round.set(true);
                }
            },
            |_: &mut ()| {
                if !in_round.get() {
                    warm_steps.set(warm_steps.get() + 1);
                }
                clock_ms.set(clock_ms.get() + 1);
            },
            40,
            1,
            0.5,
            || clock_ms.get() as f64 / 1000.0,
        );
        assert_eq!(warm_steps.get(), 500, "0.5 s of 1 ms steps (more than 40 / 4)");
    }
}
