//! The timeline: the last [`TIMELINE_SPAN`] of a run kept as full states
//! in a bounded ring, so that a paused run can be scrubbed back, replayed,
//! resumed from a recorded instant (a new branch) or saved as CSV.
//!
//! A record holds what a step changes: the physics [`State`], the time and
//! the step count, and the mouse's spring (it changes every frame of a
//! drag). Everything else a run carries (the model, the controller with its
//! latched state such as the flexible law's `y_d` start and switch time,
//! the step, a disturbance) changes only on a command; it is kept once per
//! command, as a clone of the whole [`Simulation`] that the records after
//! it share ([`Branch`]). So a record restores the simulation exactly as it
//! was at its instant, and a run resumed from it goes on bit for bit as the
//! recorded one did. Instants between two records are not kept: resume is
//! exact from recorded instants only, one every [`RECORD_INTERVAL`].

use crate::physics::sim::{Pull, Sample, Simulation};
use crate::physics::state::State;
use std::collections::VecDeque;
use std::sync::Arc;

/// Simulated time the timeline keeps, s.
pub const TIMELINE_SPAN: f64 = 60.0;

/// Simulated time between two records, s: the plot interval, so that the
/// records fall on the instants of the plot points and of `simulate
/// --record-every` (the first step at or past each multiple).
pub const RECORD_INTERVAL: f64 = super::physics_thread::PLOT_INTERVAL;

/// The most memory the records' states may take, bytes: 60 s is kept up to
/// about 200 links; beyond, the span shrinks so that memory stays bounded.
pub const TIMELINE_BYTES: usize = 128 << 20;

/// The most memory the branches may take, bytes (estimated by
/// [`branch_bytes`]): a gain slider dragged for a minute makes a branch a
/// frame; beyond the budget the oldest records go, so the span shrinks
/// rather than the memory grows.
pub const BRANCH_BYTES: usize = 256 << 20;

/// An estimate of one [`Branch`]'s memory for `n` links: the simulation's
/// scratch (its sweeps, the controller's feedforward, the RK4 stages) is
/// about 4 KB a link.
pub fn branch_bytes(n: usize) -> usize {
    4096 * n + 16384
}

/// What a run carries besides its state, as a command left it: the whole
/// simulation then, and the window's own choice of step.
#[derive(Clone, Debug)]
pub struct Branch {
    pub sim: Simulation,
    pub scenario_dt: f64,
    pub dt_by_hand: Option<f64>,
}

/// One recorded instant.
#[derive(Clone, Debug)]
pub struct Record {
    pub t: f64,
    pub steps: u64,
    pub state: State,
    pub pull: Option<Pull>,
    branch: Arc<Branch>,
}

impl Record {
    /// What the run carried at this instant besides its state.
    pub fn branch(&self) -> &Branch {
        &self.branch
    }

    /// The simulation at this instant, exactly as it ran.
    pub fn simulation(&self) -> Simulation {
        let mut sim = self.branch.sim.clone();
        self.restore_state(&mut sim);
        sim
    }

    /// Puts this instant's state into `sim`, a simulation of the same
    /// branch (see [`Record::same_branch`]).
    fn restore_state(&self, sim: &mut Simulation) {
        sim.state.clone_from(&self.state);
        sim.t = self.t;
        sim.steps = self.steps;
        sim.set_pull(self.pull);
        // A latency's past states and a held command are not in the record.
        sim.reset_sensors();
    }

    /// Whether two records share what is not state.
    pub fn same_branch(&self, other: &Record) -> bool {
        Arc::ptr_eq(&self.branch, &other.branch)
    }
}

/// The records of a run, oldest first, bounded in count and memory.
#[derive(Debug)]
pub struct Timeline {
    records: VecDeque<Record>,
    capacity: usize,
    /// The branch the next record shares, unless a command changed it.
    branch: Option<Arc<Branch>>,
    /// Distinct branches among the records, and the most kept.
    branches: usize,
    max_branches: usize,
}

/// Records kept for `n` links: [`TIMELINE_SPAN`] at [`RECORD_INTERVAL`],
/// or fewer where their states would pass [`TIMELINE_BYTES`].
pub fn capacity_for(n: usize) -> usize {
    let span = (TIMELINE_SPAN / RECORD_INTERVAL).round() as usize + 1;
    let state =
        2 * n * std::mem::size_of::<crate::physics::so3::V3>() + std::mem::size_of::<Record>() + 64;
    span.min(TIMELINE_BYTES / state).max(2)
}

impl Timeline {
    pub fn new(n: usize) -> Self {
        let capacity = capacity_for(n);
        Self {
            records: VecDeque::with_capacity(capacity.min(1024)),
            capacity,
            branch: None,
            branches: 0,
            max_branches: (BRANCH_BYTES / branch_bytes(n)).max(2),
        }
    }

    /// Drops the oldest record.
    fn pop_oldest(&mut self) {
        if let Some(r) = self.records.pop_front()
            && self.records.front().is_none_or(|f| !f.same_branch(&r))
        {
            self.branches -= 1;
        }
    }

    /// Distinct branches among the records now.
    pub fn branches(&self) -> usize {
        self.branches
    }

    /// A command changed what the run carries besides its state: the next
    /// record starts a new [`Branch`].
    pub fn invalidate(&mut self) {
        self.branch = None;
    }

    /// Records the instant `sim` is at.
    pub fn record(&mut self, sim: &Simulation, scenario_dt: f64, dt_by_hand: Option<f64>) {
        let branch = match &self.branch {
            Some(b) => b.clone(),
            None => {
                let b = Arc::new(Branch {
                    sim: sim.clone(),
                    scenario_dt,
                    dt_by_hand,
                });
                self.branch = Some(b.clone());
                self.branches += 1;
                while self.branches > self.max_branches && !self.records.is_empty() {
                    self.pop_oldest();
                }
                b
            }
        };
        if self.records.len() == self.capacity {
            self.pop_oldest();
        }
        self.records.push_back(Record {
            t: sim.t,
            steps: sim.steps,
            state: sim.state.clone(),
            pull: sim.pull(),
            branch,
        });
    }

    pub fn len(&self) -> usize {
        self.records.len()
    }

    pub fn is_empty(&self) -> bool {
        self.records.is_empty()
    }

    pub fn capacity(&self) -> usize {
        self.capacity
    }

    pub fn get(&self, i: usize) -> Option<&Record> {
        self.records.get(i)
    }

    /// The first and the last recorded time.
    pub fn span(&self) -> Option<(f64, f64)> {
        Some((self.records.front()?.t, self.records.back()?.t))
    }

    /// The index of the record nearest to `t`.
    pub fn nearest(&self, t: f64) -> Option<usize> {
        if self.records.is_empty() || !t.is_finite() {
            return None;
        }
        let k = self.records.partition_point(|r| r.t < t);
        [k.saturating_sub(1), k.min(self.records.len() - 1)]
            .into_iter()
            .min_by(|a, b| {
                let da = (self.records[*a].t - t).abs();
                let db = (self.records[*b].t - t).abs();
                da.total_cmp(&db)
            })
    }

    /// Drops every record after index `i` (a new branch starts there); the
    /// next record shares record `i`'s branch.
    pub fn truncate_after(&mut self, i: usize) {
        self.records.truncate(i + 1);
        self.branch = self.records.back().map(|r| r.branch.clone());
        self.branches = self.records.len()
            - self
                .records
                .iter()
                .zip(self.records.iter().skip(1))
                .filter(|(a, b)| a.same_branch(b))
                .count();
    }

    pub fn clear(&mut self) {
        self.records.clear();
        self.branch = None;
        self.branches = 0;
    }

    /// Calls `f` on the sample of every record, oldest first: exactly what
    /// the run's own sample was at that instant (one clone of the
    /// simulation per branch, not per record).
    pub fn for_each_sample(&self, mut f: impl FnMut(&Sample)) {
        let mut current: Option<(&Record, Simulation)> = None;
        let mut sample: Option<Sample> = None;
        for r in &self.records {
            match &mut current {
                Some((base, sim)) if base.same_branch(r) => r.restore_state(sim),
                _ => current = Some((r, r.simulation())),
            }
            if let Some((_, sim)) = &mut current {
                match &mut sample {
                    Some(s) => sim.sample_into(s),
                    None => sample = Some(sim.sample()),
                }
            }
            if let Some(s) = &sample {
                f(s);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::controller::{Controller, ControllerConfig, Mode, ModelKind};
    use crate::physics::model::Model;

    fn sim(n: usize) -> Simulation {
        let m = Model::uniform(0.755, [0.0043, 0.0043, 0.0103], n, 0.3, 5.0).unwrap();
        let s = State::upright(n);
        let c = Controller::new(
            ControllerConfig::new(Mode::None, ModelKind::Simplified),
            &m,
            &s,
        )
        .unwrap();
        Simulation::new(m, c, s, 1e-3)
    }

    #[test]
    fn the_ring_is_bounded_in_records_and_in_branches() {
        // 60 s at 10 ms up to 200 links; fewer beyond.
        assert_eq!(capacity_for(5), 6001);
        assert_eq!(capacity_for(200), 6001);
        assert!(capacity_for(2000) < 6001);
        let mut sim = sim(2);
        let mut t = Timeline::new(2);
        t.capacity = 5;
        t.max_branches = 3;
        for k in 0..10 {
            sim.step().unwrap();
            if k % 2 == 0 {
                t.invalidate();
            }
            t.record(&sim, 1e-3, None);
            assert!(t.len() <= 5 && t.branches() <= 3, "{k}");
        }
        // Records 6..10 in branches {6}, {7, 8}, {9, 10}.
        assert_eq!((t.len(), t.branches()), (5, 3));
        assert_eq!(t.get(0).map(|r| r.steps), Some(6));
        // Three branches at most: a new one drops the oldest records.
        t.invalidate();
        sim.step().unwrap();
        t.record(&sim, 1e-3, None);
        assert_eq!(t.branches(), 3);
        assert_eq!(t.get(0).map(|r| r.steps), Some(7));
        t.truncate_after(1);
        assert_eq!((t.len(), t.branches()), (2, 1));
        assert_eq!(t.nearest(0.0075), Some(0));
        assert_eq!(t.nearest(1.0), Some(1));
    }
}
