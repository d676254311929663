//! Wall-clock time per stage of the step, for run.json and `pcsph bench`.

use std::collections::BTreeMap;
use std::time::Instant;

/// Accumulated seconds per stage and the number of steps.
#[derive(Debug, Clone, Default)]
pub struct StageTimes {
    seconds: BTreeMap<&'static str, f64>,
    iterations: u64,
    steps: u64,
}

impl StageTimes {
    /// Add the time since `since` to `stage`.
    pub fn add(&mut self, stage: &'static str, since: Instant) {
        *self.seconds.entry(stage).or_default() += since.elapsed().as_secs_f64();
    }

    /// Add a loop's time and its iteration count (for the per-iteration mean).
    pub fn add_iterations(&mut self, stage: &'static str, since: Instant, iterations: u32) {
        self.add(stage, since);
        self.iterations += iterations as u64;
    }

    /// One more step completed.
    pub fn count_step(&mut self) {
        self.steps += 1;
    }

    /// Mean seconds per step for each stage, plus `correction_per_iteration`.
    pub fn per_step(&self) -> BTreeMap<String, f64> {
        let n = self.steps.max(1) as f64;
        let mut out: BTreeMap<String, f64> = self
            .seconds
            .iter()
            .map(|(k, v)| (k.to_string(), v / n))
            .collect();
        if let Some(c) = self.seconds.get("correction") {
            out.insert(
                "correction_per_iteration".into(),
                c / self.iterations.max(1) as f64,
            );
        }
        out
    }
}
