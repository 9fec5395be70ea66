//! Real time for the physics: frames of any length feed an accumulator that is drained in whole fixed steps
//! (the model's timestep, 1 kHz for Baxter), scaled by the speed; a frame never runs more than
//! [`MAX_STEPS_PER_FRAME`] steps, and what it cannot catch up is dropped, so a slow machine runs slower than
//! real time instead of falling ever further behind (the "spiral of death").

/// Frames longer than this (a stall, a dragged window) count as this long. A quarter second keeps the simulation
/// real-time down to 4 fps, which a software renderer (llvmpipe, lavapipe: 0.1–0.2 s per 1400×900 frame) needs.
pub const MAX_FRAME_DT_S: f64 = 0.25;
/// At 1 kHz: 1/4 s of simulated time per frame, e.g. ×10 speed at 40 fps.
pub const MAX_STEPS_PER_FRAME: usize = 250;
pub const MIN_SPEED: f64 = 0.1;
pub const MAX_SPEED: f64 = 10.0;

#[derive(Debug, Clone, PartialEq)]
pub struct Clock {
    pub paused: bool,
    /// Simulated seconds per wall-clock second, in [`MIN_SPEED`], [`MAX_SPEED`].
    pub speed: f64,
    accumulator_s: f64,
    /// Steps requested by "single step" and not yet run.
    pending_single_steps: usize,
}

impl Default for Clock {
    fn default() -> Self {
        Clock {
            paused: false,
            speed: 1.0,
            accumulator_s: 0.0,
            pending_single_steps: 0,
        }
    }
}

impl Clock {
    /// Set the speed, clamped to the allowed range (a non-finite value is ignored).
    pub fn set_speed(&mut self, speed: f64) {
        if speed.is_finite() {
            self.speed = speed.clamp(MIN_SPEED, MAX_SPEED);
        }
    }

    pub fn toggle_pause(&mut self) {
        self.paused = !self.paused;
        self.accumulator_s = 0.0;
    }

    /// Pause and run exactly one step at the next frame.
    pub fn single_step(&mut self) {
        self.paused = true;
        self.accumulator_s = 0.0;
        self.pending_single_steps += 1;
    }

    /// Number of fixed steps of `timestep_s` to run for a frame that took `frame_dt_s` of wall time.
    pub fn steps_for_frame(&mut self, frame_dt_s: f64, timestep_s: f64) -> usize {
        if self.paused || timestep_s.is_nan() || timestep_s <= 0.0 {
            self.accumulator_s = 0.0;
            return std::mem::take(&mut self.pending_single_steps);
        }
        let dt = if frame_dt_s.is_finite() {
            frame_dt_s.clamp(0.0, MAX_FRAME_DT_S)
        } else {
            0.0
        };
        self.accumulator_s += dt * self.speed;
        // a tiny tolerance so that 1/60 s frames at 1 kHz do not lose a step to rounding
        let n = ((self.accumulator_s + 1e-9 * timestep_s) / timestep_s).floor() as usize;
        if n > MAX_STEPS_PER_FRAME {
            self.accumulator_s = 0.0;
            MAX_STEPS_PER_FRAME
        } else {
            self.accumulator_s -= n as f64 * timestep_s;
            n
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_second_of_frames_is_one_second_of_steps_at_any_frame_rate() {
        for fps in [30.0, 60.0, 144.0] {
            let mut clock = Clock::default();
            let frames = fps as usize;
            let steps: usize = (0..frames).map(|_| clock.steps_for_frame(1.0 / fps, 1e-3)).sum();
            assert!(steps.abs_diff(1000) <= 1, "{fps} fps: {steps} steps");
        }
    }

    #[test]
    fn speed_scales_and_the_catch_up_is_capped() {
        let mut clock = Clock::default();
        clock.set_speed(0.1);
        let steps: usize = (0..60).map(|_| clock.steps_for_frame(1.0 / 60.0, 1e-3)).sum();
        assert!(steps.abs_diff(100) <= 1, "×0.1: {steps}");
        clock.set_speed(100.0);
        assert_eq!(clock.speed, MAX_SPEED);
        // a 1 s stall counts as 0.25 s, ×10 = 2500 steps wanted, 250 run, the rest dropped
        assert_eq!(clock.steps_for_frame(1.0, 1e-3), MAX_STEPS_PER_FRAME);
        assert_eq!(clock.steps_for_frame(0.0, 1e-3), 0, "nothing carried over");
        // a slow software-rendered frame (0.2 s) at ×1 still advances 0.2 s: real time at 5 fps
        clock.set_speed(1.0);
        let slow = clock.steps_for_frame(0.2, 1e-3);
        assert!(slow.abs_diff(200) <= 1, "{slow}");
    }

    #[test]
    fn paused_runs_only_single_steps() {
        let mut clock = Clock::default();
        clock.toggle_pause();
        assert_eq!(clock.steps_for_frame(1.0 / 60.0, 1e-3), 0);
        clock.single_step();
        clock.single_step();
        assert_eq!(clock.steps_for_frame(1.0 / 60.0, 1e-3), 2);
        assert_eq!(clock.steps_for_frame(1.0 / 60.0, 1e-3), 0);
        assert!(clock.paused);
    }
}
