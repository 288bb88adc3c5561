//! Random designs and options, extreme magnitudes included, driven through every public entry
//! point of the core. Shared by the `fuzz` test (a few thousand cases in CI) and the `fuzz`
//! example (`cargo run --release -p resetlab-core --example fuzz -- 100000`).
//!
//! A case passes when nothing panics, every `Ok` result is finite (no NaN or infinity anywhere a
//! number is reported), and every `Err` has a message a user can act on.

use std::f64::consts::TAU;

use resetlab_core::design::{Design, HosidfOf, Override};
use resetlab_core::presets::{preset, PRESETS};
use resetlab_core::psi::{psi_response, PsiMethod};
use resetlab_core::sim::{
    simulate_closed_loop, simulate_open_loop, Reference, ResetLaw, SimOptions,
};
use resetlab_core::stability::lemma1;

/// SplitMix64: small, deterministic, good enough to spread cases.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    pub fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.unit()).exp()
    }

    /// Mostly a plausible value from `typical`, sometimes an extreme or invalid one.
    pub fn value(&mut self, typical: (f64, f64), log: bool) -> f64 {
        match self.below(20) {
            0 => f64::NAN,
            1 => [f64::INFINITY, f64::NEG_INFINITY][self.below(2)],
            2 => 0.0,
            3 => -self.log_uniform(1e-300, 1e300),
            4 => self.log_uniform(1e-300, 1e300),
            5 => [1e-80, 1e-9, 1e9, 1e80, f64::MIN_POSITIVE, f64::MAX][self.below(6)],
            _ if log => self.log_uniform(typical.0, typical.1),
            _ => self.uniform(typical.0, typical.1),
        }
    }
}

/// What went wrong in a case (a panic is caught by the caller).
#[derive(Debug)]
pub struct Failure(pub String);

fn finite(what: &str, xs: impl IntoIterator<Item = f64>) -> Result<(), Failure> {
    for x in xs {
        if !x.is_finite() {
            return Err(Failure(format!("{what}: non-finite value {x}")));
        }
    }
    Ok(())
}

fn message(e: &resetlab_core::Error) -> Result<(), Failure> {
    let m = e.to_string();
    if m.trim().len() < 8 {
        return Err(Failure(format!("unhelpful error message '{m}'")));
    }
    Ok(())
}

fn random_override(rng: &mut Rng) -> Override {
    match rng.below(9) {
        0 => Override::Lambda(rng.value((-0.99, 0.0), false)),
        1 => Override::WlHz(rng.value((0.01, 100.0), true)),
        2 => Override::WhHz(rng.value((10.0, 1e6), true)),
        3 => Override::CroneN([0, 1, 3, 8, 64, 65, 1000][rng.below(7)]),
        4 => Override::WraHz(rng.value((0.1, 100.0), true)),
        5 => Override::Beta(rng.value((0.0, 3.0), false)),
        6 => Override::Gamma(rng.value((-1.0, 1.0), false)),
        7 => Override::Alpha(rng.value((0.5, 2.0), false)),
        _ => Override::Kp(rng.value((0.1, 100.0), true)),
    }
}

/// A random design: a preset with 0–4 random overrides (each may be refused).
pub fn random_design(rng: &mut Rng) -> Result<Design, Failure> {
    let (name, _) = PRESETS[rng.below(PRESETS.len())];
    let mut d = preset(name).map_err(|e| Failure(format!("preset {name}: {e}")))?;
    for _ in 0..rng.below(5) {
        if let Err(e) = d.apply(random_override(rng)) {
            message(&e)?;
        }
    }
    Ok(d)
}

/// A design JSON with one number mutated (or the text damaged): an error with a message, or a
/// design that builds or is refused with a message.
pub fn mutated_json(rng: &mut Rng, d: &Design) -> Result<(), Failure> {
    let mut v = serde_json::to_value(d).map_err(|e| Failure(e.to_string()))?;
    let mut numbers = Vec::new();
    collect_numbers(&v, &mut String::new(), &mut numbers);
    let text = if numbers.is_empty() || rng.below(4) == 0 {
        let s = v.to_string();
        let mut cut = rng.below(s.len().max(1));
        while !s.is_char_boundary(cut) {
            cut -= 1;
        }
        s[..cut].to_string()
    } else {
        let path = &numbers[rng.below(numbers.len())];
        let x = rng.value((-10.0, 10.0), false);
        if let Some(slot) = v.pointer_mut(path) {
            // JSON has no NaN: an extreme finite value or a string stands in for it.
            *slot = match serde_json::Number::from_f64(x) {
                Some(n) => serde_json::Value::Number(n),
                None => serde_json::Value::String("NaN".into()),
            };
        }
        v.to_string()
    };
    match serde_json::from_str::<Design>(&text) {
        Ok(d) => {
            if let Err(e) = d.build() {
                message(&e)?;
            }
        }
        Err(e) if e.to_string().is_empty() => return Err(Failure("empty JSON error".into())),
        Err(_) => {}
    }
    Ok(())
}

fn collect_numbers(v: &serde_json::Value, path: &mut String, out: &mut Vec<String>) {
    match v {
        serde_json::Value::Number(_) => out.push(path.clone()),
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                let len = path.len();
                path.push_str(&format!("/{i}"));
                collect_numbers(x, path, out);
                path.truncate(len);
            }
        }
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                let len = path.len();
                path.push('/');
                path.push_str(k);
                collect_numbers(x, path, out);
                path.truncate(len);
            }
        }
        _ => {}
    }
}

fn random_freqs_rad(rng: &mut Rng) -> Vec<f64> {
    let n = [0, 1, 3, 17][rng.below(4)];
    (0..n).map(|_| TAU * rng.value((1e-3, 1e5), true)).collect()
}

fn random_law(rng: &mut Rng) -> ResetLaw {
    match rng.below(5) {
        0 | 1 => ResetLaw::Exact,
        2 => ResetLaw::Dwell {
            tau_s: rng.value((1e-5, 1e-1), true),
        },
        3 => ResetLaw::Sampled {
            f_s_hz: rng.value((100.0, 1e5), true),
        },
        _ => ResetLaw::TwoReset,
    }
}

/// Short simulations only (the fuzz is about inputs, the budgets bound the rest): a reference of
/// 0.3–300 Hz over 0.5–3 periods, or an extreme one that must be refused quickly.
fn random_sim(rng: &mut Rng) -> (SimOptions, bool) {
    let extreme = rng.below(8) == 0;
    let f = if extreme {
        rng.value((0.3, 300.0), true)
    } else {
        rng.log_uniform(0.3, 300.0)
    };
    let reference = if rng.below(5) == 0 {
        Reference::step(rng.value((0.1, 10.0), false))
    } else {
        Reference::sine(rng.value((0.1, 10.0), false), TAU * f)
    };
    let reference = reference.unwrap_or_else(|_| Reference {
        sines: vec![(1.0, TAU * f, 0.0)],
        constant: 0.0,
    });
    let periods = if extreme {
        rng.value((0.5, 3.0), false)
    } else {
        rng.uniform(0.5, 3.0)
    };
    let mut o = SimOptions::new(reference, periods / f, random_law(rng));
    o.samples = [2, 50, 400][rng.below(3)];
    o.max_resets = 2_000;
    o.harmonics = rng.below(4);
    (o, extreme)
}

/// One case through every entry point.
pub fn run_case(rng: &mut Rng) -> Result<(), Failure> {
    let d = random_design(rng)?;
    let trace = std::env::var_os("RESETLAB_FUZZ_TRACE").is_some();
    if trace {
        eprintln!("design {d:?}");
    }
    mutated_json(rng, &d)?;
    let b = match d.build() {
        Ok(b) => b,
        Err(e) => return message(&e),
    };
    let freqs = random_freqs_rad(rng);
    for of in [HosidfOf::Element, HosidfOf::Cglp, HosidfOf::OpenLoop] {
        match b.hosidf(of, &freqs, &[1, 3, 5]) {
            Ok(r) => {
                for h in &r.harmonics {
                    finite("hosidf", h.values.iter().flat_map(|g| [g.re, g.im]))?;
                }
            }
            Err(e) => message(&e)?,
        }
    }
    if let Some(el) = &b.element {
        for method in [PsiMethod::Exact, PsiMethod::Crone] {
            match psi_response(el, &freqs, method) {
                Ok(p) => finite("psi", p.psi.iter().chain(&p.w_lb).copied())?,
                Err(e) => message(&e)?,
            }
        }
    }
    // The sweeps of margins, H_β and Lemma 1 (and a simulation) cost 10–1000× the rest: every
    // case builds, sweeps and mutates; one in four also runs them, so 10⁵ cases stay minutes.
    if rng.below(4) != 0 {
        return Ok(());
    }
    match b.margins() {
        Ok(m) => finite(
            "margins",
            [
                m.crossover_hz,
                m.phase_margin_deg,
                m.base_linear_phase_margin_deg,
            ],
        )?,
        Err(e) => message(&e)?,
    }
    match b.h_beta() {
        Ok(h) => {
            if let Some((lo, hi)) = h.beta_interval {
                if lo.is_nan() || hi.is_nan() {
                    return Err(Failure("NaN β interval".into()));
                }
            }
            finite("h_beta certificate", h.certificate_freq)?;
        }
        Err(e) => message(&e)?,
    }
    // θ_N: NaN only in the samples where N is not finite (and then "not proven"), never in the
    // summary.
    match b.theta_n() {
        Ok(t) => {
            if let Some(s) = &t.summary {
                finite(
                    "theta_n",
                    [s.min_deg, s.max_deg, s.spread_deg, s.arc_deg, s.worst_freq],
                )?;
            }
        }
        Err(e) => message(&e)?,
    }
    // The closed-loop prediction and its data analyses: σ_t, σ_d finite or absent with a
    // reason, Ψ finite or ∞ (no harmonics), never NaN.
    match resetlab_core::hosisf::LureForm::from_design(&b)
        .and_then(|l| resetlab_core::hosisf::hosisf(&l, &freqs, 15).map(|r| (l, r)))
    {
        Ok((lure, r)) => {
            finite(
                "closed-loop prediction",
                r.pseudo_sensitivity
                    .iter()
                    .chain(&r.sigma2_percent)
                    .chain(&r.df_sensitivity_abs)
                    .copied(),
            )?;
            for rel in resetlab_core::hosisf::reliability(&lure, &r) {
                finite(
                    "σ_t, σ_d",
                    [rel.sigma_t_percent, rel.sigma_d_percent]
                        .into_iter()
                        .flatten()
                        .chain(rel.crossing_offsets.iter().copied()),
                )?;
            }
            match resetlab_core::hosisf::psi_bound(&r, 0.15) {
                Ok(p) => {
                    if p.iter().any(|x| x.is_nan()) {
                        return Err(Failure("NaN Ψ".into()));
                    }
                }
                Err(e) => message(&e)?,
            }
        }
        Err(e) => message(&e)?,
    }
    if let Some(el) = &b.element {
        match lemma1(el) {
            Ok(r) => {
                if r.max_spectral_radius.is_nan() {
                    return Err(Failure("NaN spectral radius".into()));
                }
            }
            Err(e) => message(&e)?,
        }
    }
    let (opts, _) = random_sim(rng);
    let open = rng.below(4) == 0;
    if trace {
        eprintln!("opts {opts:?}\nopen {open}");
    }
    let res = match (&b.element, open) {
        (Some(el), true) => simulate_open_loop(el, &opts),
        _ => simulate_closed_loop(&b, &opts),
    };
    match res {
        Ok(r) => {
            finite(
                "simulation samples",
                r.signals
                    .t
                    .iter()
                    .chain(&r.signals.e)
                    .chain(&r.signals.u)
                    .chain(&r.signals.y)
                    .chain(&r.signals.r)
                    .copied(),
            )?;
            finite("reset instants", r.signals.resets_s.iter().copied())?;
            if let Some(ss) = &r.steady_state {
                if r.stopped.is_some() {
                    return Err(Failure("steady state reported from a stopped run".into()));
                }
                finite(
                    "steady state",
                    [ss.rms, ss.iae_per_period, ss.max_abs, ss.resets_per_period],
                )?;
                finite(
                    "harmonics of e",
                    ss.harmonics.iter().flat_map(|h| [h.re, h.im]),
                )?;
            }
        }
        Err(e) => message(&e)?,
    }
    Ok(())
}
