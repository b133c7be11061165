//! A session: the run loop with the health pipeline running beside the twin, and the outputs
//! that read them both (the summary, features, the monitor's report, the time-series CSV, the
//! recording, expectations, the dashboard's history). `run`, `check` and the dashboard each
//! build one, so the drive's alarms and the pipeline are evaluated once per control period for
//! all of their outputs, the same way in every front end.

use crate::health::monitor::pipeline::HealthPipeline;
use crate::health::monitor::report::MonitorReport;
use crate::twin::alarms::AlarmFlags;
use crate::twin::run::Observer;
use crate::twin::{Sample, Twin};

/// What a session's outputs see beside each sample.
#[derive(Debug, Clone)]
pub struct Context {
    /// Session time of the sample, s (the run's own time, offset by the cycles before it in
    /// the dashboard).
    pub t_s: f64,
    /// Session time the twin has reached past the sample, s.
    pub now_s: f64,
    /// The health pipeline, fed the sample, when the session runs one.
    pub health: Option<HealthPipeline>,
    /// Session time at the twin's start, s.
    offset_s: f64,
}

/// The health pipeline (if any) and the outputs of a session.
#[derive(Debug, Clone)]
pub struct Session<O> {
    ctx: Context,
    /// What the session feeds, in order.
    pub outputs: O,
}

impl<O> Session<O> {
    /// A session running `health` (none: no pipeline) into `outputs`.
    pub fn new(health: Option<HealthPipeline>, outputs: O) -> Self {
        Self { ctx: Context { t_s: 0.0, now_s: 0.0, health, offset_s: 0.0 }, outputs }
    }

    /// What the outputs saw last.
    pub fn context(&self) -> &Context {
        &self.ctx
    }

    /// The health pipeline, if the session runs one.
    pub fn health(&self) -> Option<&HealthPipeline> {
        self.ctx.health.as_ref()
    }

    /// Runs `health` from now on (a restart with a fresh pipeline).
    pub fn set_health(&mut self, health: Option<HealthPipeline>) {
        self.ctx.health = health;
    }

    /// The outputs, once the session is over.
    pub fn into_outputs(self) -> O {
        self.outputs
    }

    /// Counts the twin's time from `offset_s` (s) of session time (a new cycle).
    pub fn set_offset(&mut self, offset_s: f64) {
        self.ctx.offset_s = offset_s;
    }
}

impl<O: Observer<Context>> Observer for Session<O> {
    #[inline(always)]
    fn observe(&mut self, s: &Sample, alarms: &AlarmFlags, twin: &Twin) {
        self.ctx.t_s = self.ctx.offset_s + s.t_s;
        self.ctx.now_s = self.ctx.offset_s + twin.time_s();
        if let Some(h) = &mut self.ctx.health {
            h.push_sample(s);
        }
        self.outputs.observe(s, alarms, &self.ctx);
    }
}

impl Observer<Context> for MonitorReport {
    #[inline(always)]
    fn observe(&mut self, _: &Sample, _: &AlarmFlags, ctx: &Context) {
        if let Some(h) = &ctx.health {
            self.push(ctx.t_s, h.monitor(), &h.verdict());
        }
    }
}
