//! What the views show, computed from **one** built design per edit.
//!
//! An edit drops the cached [`BuiltDesign`]; the next frame builds it once (the α and k_p rules
//! with it) and every analysis reads that one: the ψ/HOSIDF sweeps (in the frame, about a
//! millisecond), the margins and stability checks (Results tab only, never while dragging), and
//! the time simulations (handed to a job, which shares the same build).

use std::sync::Arc;

use resetlab_core::design::{BuiltDesign, Design, HosidfOf, Margins};
use resetlab_core::psi::{psi_response, PsiMethod};
use resetlab_core::sim::{
    open_loop_orbit, orbit_samples, Budget, OrbitSamples, Reference, ResetLaw, SimJob, SimOptions,
    SimResult, StepMetrics,
};
use resetlab_core::stability::{lemma1, HBetaReport, Lemma1Report};
use resetlab_core::units::{db, hz_list_to_rad_s, hz_to_rad_s, log_space, rad_s_list_to_hz};

use crate::state::{AppState, SimSettings};

/// The harmonics the Bode view offers.
pub const HARMONICS: [usize; 4] = [1, 3, 5, 7];

/// Frequency-domain results of one design.
#[derive(Clone)]
pub struct FreqAnalysis {
    pub f_hz: Vec<f64>,
    pub psi_exact_deg: Vec<f64>,
    pub psi_crone_deg: Vec<f64>,
    pub w_lb_hz: Vec<f64>,
    pub w_lb_crone_hz: Vec<f64>,
    /// (n, magnitude dB, phase deg)
    pub harmonics: Vec<(usize, Vec<f64>, Vec<f64>)>,
    /// (n, |L_n|/|L_1| in dB)
    pub normalised_db: Vec<(usize, Vec<f64>)>,
    pub of_used: HosidfOf,
}

/// What the Results tab shows beyond the plots' data.
#[derive(Clone)]
pub struct Checks {
    pub margins: Result<Margins, String>,
    pub lemma1: Option<Lemma1Report>,
    pub h_beta: Option<HBetaReport>,
    pub base_linear_stable: Option<bool>,
}

/// Time-domain results.
pub struct TimeAnalysis {
    pub orbit: Option<OrbitSamples>,
    pub closed: SimResult,
    pub step: SimResult,
    pub step_metrics: StepMetrics,
}

/// ψ and the HOSIDF of a built design (what the plots need).
pub fn analyse(built: &BuiltDesign, of: HosidfOf) -> Result<FreqAnalysis, String> {
    let f_hz = log_space(0.1, 1000.0, 400);
    let w = hz_list_to_rad_s(&f_hz);
    let mut a = FreqAnalysis {
        f_hz,
        psi_exact_deg: Vec::new(),
        psi_crone_deg: Vec::new(),
        w_lb_hz: Vec::new(),
        w_lb_crone_hz: Vec::new(),
        harmonics: Vec::new(),
        normalised_db: Vec::new(),
        of_used: of,
    };
    let Some(el) = &built.element else {
        // A PID: its open loop is linear, the first harmonic is all there is.
        let l = built.linear_open_loop(&w).map_err(|e| e.to_string())?;
        a.harmonics = vec![(
            1,
            l.iter().map(|g| db(g.norm())).collect(),
            l.iter().map(|g| g.arg().to_degrees()).collect(),
        )];
        a.of_used = HosidfOf::OpenLoop;
        return Ok(a);
    };
    if el.reset_state.is_some() {
        let ex = psi_response(el, &w, PsiMethod::Exact).map_err(|e| e.to_string())?;
        let cr = psi_response(el, &w, PsiMethod::Crone).map_err(|e| e.to_string())?;
        a.psi_exact_deg = ex.psi.iter().map(|p| p.to_degrees()).collect();
        a.psi_crone_deg = cr.psi.iter().map(|p| p.to_degrees()).collect();
        a.w_lb_hz = rad_s_list_to_hz(&ex.w_lb);
        a.w_lb_crone_hz = rad_s_list_to_hz(&cr.w_lb);
    }
    if built.lead.is_none() && of == HosidfOf::Cglp {
        a.of_used = HosidfOf::Element;
    }
    let h = built
        .hosidf(a.of_used, &w, &HARMONICS)
        .map_err(|e| e.to_string())?;
    a.harmonics = h
        .harmonics
        .iter()
        .map(|hn| {
            (
                hn.n,
                hn.values.iter().map(|g| db(g.norm())).collect(),
                hn.values.iter().map(|g| g.arg().to_degrees()).collect(),
            )
        })
        .collect();
    a.normalised_db = h
        .normalised()
        .map_err(|e| e.to_string())?
        .into_iter()
        .filter(|(n, _)| *n > 1)
        .map(|(n, v)| (n, v.into_iter().map(db).collect()))
        .collect();
    Ok(a)
}

/// Margins and stability checks of a built design (the Results tab).
pub fn checks(built: &BuiltDesign) -> Checks {
    Checks {
        margins: built.margins().map_err(|e| e.to_string()),
        h_beta: built.h_beta().ok(),
        base_linear_stable: built
            .base_linear_closed_loop()
            .and_then(|c| c.is_hurwitz())
            .ok(),
        lemma1: built.element.as_ref().and_then(|el| lemma1(el).ok()),
    }
}

/// Units of simulation work (flow steps, ~0.1 µs to a few µs each) in one piece.
const STEPS_PER_PIECE: u64 = 2000;

/// The time responses in pieces: the element's orbit, then the closed loop under the chosen
/// law and the step response in slices of [`STEPS_PER_PIECE`], so that the browser draws
/// frames in between and a worker can be cancelled within a piece.
pub struct TimeRun {
    built: Arc<BuiltDesign>,
    sim: SimSettings,
    orbit: Option<Option<OrbitSamples>>,
    closed_job: Option<SimJob>,
    closed: Option<SimResult>,
    step_job: Option<SimJob>,
}

impl TimeRun {
    pub fn new(built: Arc<BuiltDesign>, sim: SimSettings) -> Self {
        Self {
            built,
            sim,
            orbit: None,
            closed_job: None,
            closed: None,
            step_job: None,
        }
    }

    /// Do the next piece; the analysis once all are done.
    pub fn step(&mut self) -> Option<Result<TimeAnalysis, String>> {
        match self.piece() {
            Ok(done) => done.map(Ok),
            Err(e) => Some(Err(e.to_string())),
        }
    }

    /// What the next piece is doing.
    pub fn stage(&self) -> &'static str {
        match (&self.orbit, &self.closed) {
            (None, _) => "the element's steady state",
            (Some(_), None) => "the closed loop",
            _ => "the step response",
        }
    }

    fn piece(&mut self) -> resetlab_core::Result<Option<TimeAnalysis>> {
        let built = self.built.clone();
        let w = hz_to_rad_s(self.sim.freq_hz);
        if self.orbit.is_none() {
            self.orbit = Some(match &built.element {
                Some(el) => Some(orbit_samples(el, &open_loop_orbit(el, w)?, 600)?),
                None => None,
            });
            return Ok(None);
        }
        if self.closed.is_none() {
            let sim = &self.sim;
            self.closed = advance(&mut self.closed_job, || {
                let periods = sim.periods.clamp(1.0, 50.0);
                // A PID has no reset: its run is the linear loop whatever the law.
                let law = match built.element {
                    Some(_) => sim.law,
                    None => ResetLaw::Exact,
                };
                let reference = Reference::sine(sim.amplitude, w)?;
                let mut opts = SimOptions::new(reference, periods / sim.freq_hz, law);
                opts.samples = 3000;
                opts.max_resets = 50_000;
                SimJob::closed_loop(&built, &opts)
            })?;
            return Ok(None);
        }
        let step = advance(&mut self.step_job, || {
            let mut opts = SimOptions::new(Reference::step(1.0)?, 0.05, ResetLaw::Exact);
            opts.samples = 2000;
            opts.max_resets = 50_000;
            SimJob::closed_loop(&built, &opts)
        })?;
        // Taken only once the step response is done too (until then the run goes on).
        let Some(step) = step else {
            return Ok(None);
        };
        let Some(closed) = self.closed.take() else {
            return Ok(None);
        };
        Ok(Some(TimeAnalysis {
            orbit: self.orbit.take().flatten(),
            closed,
            step_metrics: step.step_metrics(),
            step,
        }))
    }
}

/// Advance a simulation (started by `start` on the first call) by one piece; its result once
/// it is done.
fn advance(
    job: &mut Option<SimJob>,
    start: impl FnOnce() -> resetlab_core::Result<SimJob>,
) -> resetlab_core::Result<Option<SimResult>> {
    let run = match job {
        Some(run) => run,
        None => job.insert(start()?),
    };
    run.advance(Budget::Steps(STEPS_PER_PIECE))?;
    if run.is_done() {
        job.take().map(SimJob::finish).transpose()
    } else {
        Ok(None)
    }
}

/// The time responses at once (benches; the app runs a [`TimeRun`] as a job).
pub fn simulate(built: Arc<BuiltDesign>, sim: &SimSettings) -> Result<TimeAnalysis, String> {
    let mut run = TimeRun::new(built, sim.clone());
    loop {
        if let Some(done) = run.step() {
            return done;
        }
    }
}

/// The cached analyses of the current design and the pinned ones.
#[derive(Default)]
pub struct Analysis {
    built: Option<Result<Arc<BuiltDesign>, String>>,
    freq: Option<Result<FreqAnalysis, String>>,
    checks: Option<Checks>,
    pinned: Option<Vec<Option<FreqAnalysis>>>,
    time: Option<Result<TimeAnalysis, String>>,
    time_stale: bool,
    builds: usize,
}

impl Analysis {
    /// Build a design (counted: an edit must cost one build, whatever the views show).
    pub fn build(&mut self, design: &Design) -> Result<BuiltDesign, String> {
        self.builds += 1;
        design.build().map_err(|e| e.to_string())
    }

    /// How many designs were built so far.
    pub fn builds(&self) -> usize {
        self.builds
    }

    /// The design was edited (or replaced): everything derived from it is stale.
    pub fn design_changed(&mut self) {
        self.built = None;
        self.freq = None;
        self.checks = None;
        self.time_stale = true;
    }

    /// A design (or a whole state) just built and checked by whoever loaded it: use that build.
    pub fn adopt(&mut self, built: BuiltDesign) {
        self.design_changed();
        self.view_changed();
        self.built = Some(Ok(Arc::new(built)));
    }

    /// Which part of the loop the HOSIDF is of changed: the sweeps are stale, the build is not.
    pub fn view_changed(&mut self) {
        self.freq = None;
        self.pinned = None;
    }

    /// The pinned designs changed.
    pub fn pins_changed(&mut self) {
        self.pinned = None;
    }

    /// The simulation settings changed.
    pub fn sim_changed(&mut self) {
        self.time_stale = true;
    }

    /// The current design, built once per edit.
    pub fn built(&mut self, design: &Design) -> Result<Arc<BuiltDesign>, String> {
        if self.built.is_none() {
            self.built = Some(self.build(design).map(Arc::new));
        }
        self.built
            .clone()
            .unwrap_or_else(|| Err("not built".into()))
    }

    /// Bring the frequency analyses up to date (and the checks, when asked for).
    pub fn update(&mut self, state: &AppState, checks: bool) {
        let shared = &state.shared;
        if self.freq.is_none() {
            let freq = self
                .built(&shared.design)
                .and_then(|b| analyse(&b, shared.of));
            self.freq = Some(freq);
        }
        if checks && self.checks.is_none() {
            if let Ok(b) = self.built(&shared.design) {
                self.checks = Some(self::checks(&b));
            }
        }
        if self.pinned.is_none() {
            let pins = (state.pinned.iter())
                .map(|(_, d)| self.build(d).and_then(|b| analyse(&b, shared.of)).ok())
                .collect();
            self.pinned = Some(pins);
        }
    }

    /// The frequency analysis of the current design, or why there is none yet.
    pub fn freq_result(&self) -> &Result<FreqAnalysis, String> {
        static NOT_COMPUTED: Result<FreqAnalysis, String> = Err(String::new());
        self.freq.as_ref().unwrap_or(&NOT_COMPUTED)
    }

    /// The frequency analysis of the current design, once computed.
    pub fn freq(&self) -> Option<&Result<FreqAnalysis, String>> {
        self.freq.as_ref()
    }

    /// The checks, once computed.
    pub fn checks(&self) -> Option<&Checks> {
        self.checks.as_ref()
    }

    /// The pinned designs' analyses (`None` for one that does not build), in pin order.
    pub fn pinned(&self) -> &[Option<FreqAnalysis>] {
        self.pinned.as_deref().unwrap_or_default()
    }

    /// The time responses last computed.
    pub fn time(&self) -> Option<&Result<TimeAnalysis, String>> {
        self.time.as_ref()
    }

    /// Whether the time responses belong to an older design or older settings.
    pub fn time_stale(&self) -> bool {
        self.time_stale
    }

    /// Whether a simulation should start (given whether one is running already).
    pub fn needs_time(&self, running: bool) -> bool {
        self.time_stale || (self.time.is_none() && !running)
    }

    /// The closed-loop prediction (HOSISFs, pseudo-sensitivity, crossings) of the current design's
    /// one build over `w` (rad/s), harmonics up to `max_harmonic`.
    pub fn closed_loop(
        &mut self,
        design: &Design,
        w: &[f64],
        max_harmonic: usize,
    ) -> Result<resetlab_core::hosisf::HosisfResponse, String> {
        (self.built(design)?)
            .closed_loop_hosisf(w, max_harmonic)
            .map_err(|e| e.to_string())
    }

    /// A simulation of the current state was started: it is no longer stale.
    pub fn time_started(&mut self) {
        self.time_stale = false;
    }

    /// A simulation finished.
    pub fn set_time(&mut self, time: Result<TimeAnalysis, String>) {
        self.time = Some(time);
    }
}
