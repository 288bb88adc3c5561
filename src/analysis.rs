//! What the views show, computed from **one** built design per edit.
//!
//! An edit drops the cached [`BuiltDesign`]; the next frame builds it once (the α and k_p rules
//! with it) and every analysis reads that one: the ψ/HOSIDF sweeps (in the frame, about a
//! millisecond), the margins and stability checks (Results tab only, never while dragging), and
//! the time simulations (handed to a job, which shares the same build).

use std::sync::Arc;

use resetlab_core::design::{BuiltDesign, Design, HosidfOf, Margins};
use resetlab_core::element::ResetElement;
use resetlab_core::hosidf::{hosidf, HosidfResponse};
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
    /// The Bode view's curves, of the part `of_used`: (n, magnitude dB, phase deg); empty when
    /// `harmonics_error` says why.
    pub harmonics: Vec<(usize, Vec<f64>, Vec<f64>)>,
    pub harmonics_error: Option<String>,
    /// The normalised view's curves, of the part `normalised_of`: (n, |X_n|/|X_1| in dB), n > 1;
    /// empty when `normalised_error` says why.
    pub normalised_db: Vec<(usize, Vec<f64>)>,
    pub normalised_error: Option<String>,
    pub of_used: HosidfOf,
    pub normalised_of: HosidfOf,
    /// Why the whole design does not build (the α or k_p rule, the loop's blocks): the views of
    /// the element alone (ψ, the element's HOSIDF) still draw, the others show this.
    pub build_error: Option<String>,
    /// The element is realised with a CRONE cascade (a FOSRE): its HOSIDF is of that realisation.
    pub crone_realised: bool,
    /// The design has a reset element (a PID has none).
    pub has_element: bool,
}

impl FreqAnalysis {
    /// What the Bode view's curves are: title, axis, legend and CSV names from one place.
    pub fn bode_labels(&self) -> Labels {
        Labels::hosidf(self.of_used, self.crone_realised, self.has_element)
    }

    /// What the normalised view's curves are.
    pub fn normalised_labels(&self) -> Labels {
        Labels::hosidf(self.normalised_of, self.crone_realised, self.has_element)
    }

    /// Every plotted value finite (a curve is never NaN: the UI fuzz checks this).
    pub fn all_finite(&self) -> bool {
        let fin = |v: &[f64]| v.iter().all(|x| x.is_finite());
        fin(&self.f_hz)
            && fin(&self.psi_exact_deg)
            && fin(&self.psi_crone_deg)
            && fin(&self.w_lb_hz)
            && fin(&self.w_lb_crone_hz)
            && self.harmonics.iter().all(|(_, m, p)| fin(m) && fin(p))
            && self.normalised_db.iter().all(|(_, v)| fin(v))
    }
}

/// The part of the loop a HOSIDF is of: its name and the symbol its harmonics are written with.
pub fn part_name(of: HosidfOf) -> (&'static str, &'static str) {
    match of {
        HosidfOf::Element => ("reset element", "G"),
        HosidfOf::Cglp => ("CgLp (element · lead D)", "C"),
        HosidfOf::OpenLoop => ("open loop", "L"),
    }
}

/// The names of one frequency view's quantity (the single source of its title, axis label,
/// legend and CSV header, so that they cannot drift apart).
#[derive(Debug, Clone, PartialEq)]
pub struct Labels {
    /// What is plotted, the part and the basis, e.g. "HOSIDF |L_n| of the open loop (exact
    /// HOSIDF of the CRONE-realised element; n = 1 is the DF)".
    pub title: String,
    /// The symbol of the n-th curve without its index, e.g. "L".
    pub symbol: &'static str,
    pub part: &'static str,
    pub basis: &'static str,
}

impl Labels {
    fn hosidf(of: HosidfOf, crone: bool, has_element: bool) -> Self {
        let (part, symbol) = part_name(of);
        let basis = match (has_element, crone) {
            (false, _) => "linear loop: exact frequency response",
            (true, true) => "exact HOSIDF of the CRONE-realised element; n = 1 is the DF",
            (true, false) => "exact HOSIDF; n = 1 is the DF",
        };
        Labels {
            title: format!("{symbol}_n(jω) of the {part} ({basis})"),
            symbol,
            part,
            basis,
        }
    }

    /// The n-th curve's name.
    pub fn series(&self, n: usize) -> String {
        format!("{}_{n}", self.symbol)
    }

    /// The normalised quantity of the n-th curve, e.g. "|L_3|/|L_1|".
    pub fn ratio(&self, n: usize) -> String {
        format!("|{s}_{n}|/|{s}_1|", s = self.symbol)
    }

    /// The normalised view's axis, e.g. "|L_n|/|L_1| (dB)".
    pub fn ratio_axis(&self) -> String {
        format!("|{s}_n|/|{s}_1| (dB)", s = self.symbol)
    }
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
    /// The step response's window and why that long.
    pub step_window: StepWindow,
}

/// The app's simulation settings domain: the side panel's slider ranges. A link or a saved state
/// outside it is refused, so a slider never shows a value other than the one simulated.
pub const SIM_FREQ_HZ: std::ops::RangeInclusive<f64> = 0.05..=200.0;
pub const SIM_AMPLITUDE: std::ops::RangeInclusive<f64> = 0.01..=10.0;
pub const SIM_PERIODS: std::ops::RangeInclusive<f64> = 1.0..=50.0;

/// The closed-loop run of the time views, exactly as it is simulated.
pub fn closed_options(sim: &SimSettings, has_element: bool) -> resetlab_core::Result<SimOptions> {
    // A PID has no reset: its run is the linear loop whatever the law.
    let law = if has_element {
        sim.law
    } else {
        ResetLaw::Exact
    };
    let reference = Reference::sine(sim.amplitude, hz_to_rad_s(sim.freq_hz))?;
    let mut opts = SimOptions::new(reference, sim.periods / sim.freq_hz, law.validated()?);
    opts.samples = 3000;
    opts.max_resets = 50_000;
    opts.validate()?;
    Ok(opts)
}

/// Whether settings may be used as they are: within the sliders' ranges and valid for the core.
pub fn check_settings(sim: &SimSettings) -> Result<(), String> {
    for (name, v, range) in [
        ("reference frequency (Hz)", sim.freq_hz, SIM_FREQ_HZ),
        ("amplitude", sim.amplitude, SIM_AMPLITUDE),
        ("periods simulated", sim.periods, SIM_PERIODS),
    ] {
        if !range.contains(&v) {
            return Err(format!(
                "{name} must lie in {} … {}, got {v:e}",
                range.start(),
                range.end()
            ));
        }
    }
    closed_options(sim, true)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// How long the step response runs, under which law, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct StepWindow {
    pub t_end_s: f64,
    pub law: ResetLaw,
    /// How the window was chosen (and a law substituted), for the view's caption.
    pub why: String,
}

/// The step window bounds (s): a window follows the design but stays drawable and cheap.
pub const STEP_WINDOW_S: (f64, f64) = (2e-3, 2.0);

/// Five 2 % settling times (4/|σ| of the slowest base-linear closed-loop pole), bounded by
/// [`STEP_WINDOW_S`]; under the chosen law, except two-reset, which needs a sine.
pub fn step_window(built: &BuiltDesign, law: ResetLaw) -> StepWindow {
    let (lo, hi) = STEP_WINDOW_S;
    let slowest = built
        .base_linear_closed_loop()
        .and_then(|c| c.poles())
        .ok()
        .and_then(|p| p.iter().map(|p| p.re).reduce(f64::max));
    let (t_end_s, mut why) = match slowest {
        Some(s) if s < 0.0 && s.is_finite() => {
            let ts = 4.0 / -s;
            let t = (5.0 * ts).clamp(lo, hi);
            let bound = if t == hi || t == lo { ", bounded" } else { "" };
            (
                t,
                format!("5 settling times of the base-linear loop (4/|σ| = {ts:.3e} s{bound})"),
            )
        }
        _ => (
            0.05,
            "0.05 s: the base-linear loop has no stable slowest pole to size the window".into(),
        ),
    };
    let law = match (built.element.as_ref(), law) {
        (None, _) => ResetLaw::Exact,
        (Some(_), ResetLaw::TwoReset) => {
            why.push_str("; the exact law: two-reset needs a sine reference");
            ResetLaw::Exact
        }
        (Some(_), l) => l,
    };
    StepWindow { t_end_s, law, why }
}

/// Where a design's frequency curves come from: its whole build, or only its element when the
/// whole build failed (ψ and the element's HOSIDF need neither the α nor the k_p rule).
pub enum Source<'a> {
    Built(&'a BuiltDesign),
    ElementOnly(&'a ResetElement, &'a str),
}

/// The harmonics of one part, (n, values) per harmonic, or why there are none.
fn part_hosidf(source: &Source<'_>, of: HosidfOf, w: &[f64]) -> Result<HosidfResponse, String> {
    match source {
        Source::Built(b) => b.hosidf(of, w, &HARMONICS).map_err(|e| e.to_string()),
        Source::ElementOnly(el, _) if of == HosidfOf::Element => {
            hosidf(el, w, &HARMONICS).map_err(|e| e.to_string())
        }
        Source::ElementOnly(_, err) => Err(format!(
            "the {} needs the whole design, which does not build: {err}",
            part_name(of).0
        )),
    }
}

/// ψ and the HOSIDF curves of a design (what the plots need). `of` is the Bode view's part,
/// `norm_of` the normalised view's.
pub fn analyse(
    source: Source<'_>,
    of: HosidfOf,
    norm_of: HosidfOf,
) -> Result<FreqAnalysis, String> {
    let f_hz = log_space(0.1, 1000.0, 400);
    let w = hz_list_to_rad_s(&f_hz);
    let element = match &source {
        Source::Built(b) => b.element.as_ref(),
        Source::ElementOnly(el, _) => Some(*el),
    };
    let mut a = FreqAnalysis {
        f_hz,
        psi_exact_deg: Vec::new(),
        psi_crone_deg: Vec::new(),
        w_lb_hz: Vec::new(),
        w_lb_crone_hz: Vec::new(),
        harmonics: Vec::new(),
        harmonics_error: None,
        normalised_db: Vec::new(),
        normalised_error: None,
        of_used: of,
        normalised_of: norm_of,
        build_error: match &source {
            Source::ElementOnly(_, e) => Some(e.to_string()),
            Source::Built(_) => None,
        },
        crone_realised: element.is_some_and(|el| el.crone.is_some()),
        has_element: element.is_some(),
    };
    let Some(el) = element else {
        // A PID: its open loop is linear, the first harmonic is all there is.
        let Source::Built(built) = source else {
            return Err("no element and no build".into());
        };
        let l = built.linear_open_loop(&w).map_err(|e| e.to_string())?;
        a.harmonics = vec![(
            1,
            l.iter().map(|g| db(g.norm())).collect(),
            l.iter().map(|g| g.arg().to_degrees()).collect(),
        )];
        a.of_used = HosidfOf::OpenLoop;
        a.normalised_of = HosidfOf::OpenLoop;
        a.normalised_error = Some(
            "a linear loop (no reset element) has no higher harmonics: |L_n| = 0 for n > 1".into(),
        );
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
    // A lag without a CgLp lead (Clegg, GCI): its "CgLp" is the element itself, and the labels
    // say so (they follow the part computed, not the part asked for).
    let no_lead = match &source {
        Source::Built(b) => b.lead.is_none(),
        Source::ElementOnly(..) => false,
    };
    for part in [&mut a.of_used, &mut a.normalised_of] {
        if no_lead && *part == HosidfOf::Cglp {
            *part = HosidfOf::Element;
        }
    }
    let bode = part_hosidf(&source, a.of_used, &w);
    let norm = if a.normalised_of == a.of_used {
        bode.clone()
    } else {
        part_hosidf(&source, a.normalised_of, &w)
    };
    match bode {
        Ok(h) => {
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
        }
        Err(e) => a.harmonics_error = Some(e),
    }
    match norm.and_then(|h| h.normalised().map_err(|e| e.to_string())) {
        Ok(n) => {
            a.normalised_db = n
                .into_iter()
                .filter(|(n, _)| *n > 1)
                .map(|(n, v)| (n, v.into_iter().map(db).collect()))
                .collect();
        }
        Err(e) => a.normalised_error = Some(e),
    }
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
    step_window: Option<StepWindow>,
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
            step_window: None,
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
                SimJob::closed_loop(&built, &closed_options(sim, built.element.is_some())?)
            })?;
            return Ok(None);
        }
        let window = self
            .step_window
            .get_or_insert_with(|| step_window(&built, self.sim.law))
            .clone();
        let step = advance(&mut self.step_job, || {
            let mut opts = SimOptions::new(Reference::step(1.0)?, window.t_end_s, window.law);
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
            step_window: window,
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

/// A core message in the app's fonts (they lack the modifier letter ᴿ of G₁ᴿ).
pub fn displayable(msg: &str) -> String {
    msg.replace('ᴿ', "^R")
}

/// The curves of `design` from its build, or from its element alone when the build failed.
fn analyse_design(
    design: &Design,
    built: Result<Arc<BuiltDesign>, String>,
    shared: &crate::state::SharedState,
) -> Result<FreqAnalysis, String> {
    let (of, norm_of) = (shared.of, shared.norm_of);
    match built {
        Ok(b) => analyse(Source::Built(&b), of, norm_of),
        Err(e) => match design.build_element_only() {
            Ok(el) => analyse(Source::ElementOnly(&el, &e), of, norm_of),
            Err(_) => Err(e),
        },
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
        design.build().map_err(|e| displayable(&e.to_string()))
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
            let built = self.built(&shared.design);
            self.freq = Some(analyse_design(&shared.design, built, shared));
        }
        if checks && self.checks.is_none() {
            if let Ok(b) = self.built(&shared.design) {
                self.checks = Some(self::checks(&b));
            }
        }
        if self.pinned.is_none() {
            let pins = (state.pinned.iter())
                .map(|(_, d)| {
                    let built = self.build(d).map(Arc::new);
                    analyse_design(d, built, shared).ok()
                })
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
