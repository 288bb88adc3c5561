//! What a map shows: one scalar result of a design, computed by exactly the calls the CLI's
//! single-design commands make (`design`, `psi`, `closed-loop`, `check`), so that a cell equals
//! that command's number to the last bit. A three-valued verdict is a number: 1 holds, 0 not
//! checked / not proven, −1 fails / not applicable.

use crate::design::Design;
use crate::error::{Error, Result};
use crate::hosisf::SimulatedOptions;
use crate::psi::{psi_as_in_response, w_lb_roots, PsiMethod, ROOT_RANGE};
use crate::sim::{ResetLaw, MAX_HARMONICS};
use crate::stability::{ThetaVerdict, Verdict};
use crate::units::{checked_hz_list, log_point, rad_s_to_hz};

/// The kinds of result a map can show; [`MetricKind::name`] is the CLI's `--metric`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MetricKind {
    /// DF phase margin (°), `design`'s `phase_margin_deg`.
    PhaseMarginDeg,
    /// Base-linear phase margin (°).
    BaseLinearPhaseMarginDeg,
    /// DF crossover (Hz).
    CrossoverHz,
    /// The lowest ω_lb (Hz) in 10⁻³ … 10⁵ Hz, `psi`'s `w_lb_hz[0]`.
    WLbHz,
    /// ψ at a frequency (°).
    PsiDeg,
    /// |S_1| at a frequency or its peak over a band.
    DfSensitivityAbs,
    /// The pseudo-sensitivity at a frequency or its peak over a band.
    PseudoSensitivity,
    /// σ₂ (%) at a frequency or its peak over a band.
    Sigma2Percent,
    /// Predicted zero crossings of the reset input per period (resets per period).
    PredictedCrossingsPerPeriod,
    /// `check`'s H_β verdict: 1 holds, 0 not checked, −1 fails.
    HBeta,
    /// `check`'s θ_N verdict: 1 holds, 0 not proven, −1 not applicable.
    ThetaN,
    /// RMS of e in the simulated steady state at a frequency under a reset law (slow: one
    /// whole simulation per cell).
    SimulatedRms,
}

/// Every metric, in the order of docs/conventions.md.
pub const METRICS: [MetricKind; 12] = [
    MetricKind::PhaseMarginDeg,
    MetricKind::BaseLinearPhaseMarginDeg,
    MetricKind::CrossoverHz,
    MetricKind::WLbHz,
    MetricKind::PsiDeg,
    MetricKind::DfSensitivityAbs,
    MetricKind::PseudoSensitivity,
    MetricKind::Sigma2Percent,
    MetricKind::PredictedCrossingsPerPeriod,
    MetricKind::HBeta,
    MetricKind::ThetaN,
    MetricKind::SimulatedRms,
];

/// Where a metric of frequency is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Needs {
    Nothing,
    /// One frequency.
    Frequency,
    /// One frequency, or the peak over a band.
    FrequencyOrBand,
}

impl MetricKind {
    /// The machine name (the CLI's `--metric`, the JSON key of the single-design command).
    pub fn name(self) -> &'static str {
        match self {
            Self::PhaseMarginDeg => "phase_margin_deg",
            Self::BaseLinearPhaseMarginDeg => "base_linear_phase_margin_deg",
            Self::CrossoverHz => "crossover_hz",
            Self::WLbHz => "w_lb_hz",
            Self::PsiDeg => "psi_deg",
            Self::DfSensitivityAbs => "df_sensitivity_abs",
            Self::PseudoSensitivity => "pseudo_sensitivity",
            Self::Sigma2Percent => "sigma2_percent",
            Self::PredictedCrossingsPerPeriod => "predicted_crossings_per_period",
            Self::HBeta => "h_beta",
            Self::ThetaN => "theta_n",
            Self::SimulatedRms => "simulated_rms",
        }
    }

    /// The unit of the value (`°`, `Hz`, `%`, empty for a ratio, `verdict` for 1/0/−1).
    pub fn unit(self) -> &'static str {
        match self {
            Self::PhaseMarginDeg | Self::BaseLinearPhaseMarginDeg | Self::PsiDeg => "deg",
            Self::CrossoverHz | Self::WLbHz => "Hz",
            Self::Sigma2Percent => "%",
            Self::PredictedCrossingsPerPeriod => "per period",
            Self::HBeta | Self::ThetaN => "verdict",
            Self::DfSensitivityAbs | Self::PseudoSensitivity | Self::SimulatedRms => "",
        }
    }

    /// What the metric needs besides the design.
    pub fn needs(self) -> Needs {
        match self {
            Self::PsiDeg | Self::SimulatedRms => Needs::Frequency,
            Self::DfSensitivityAbs
            | Self::PseudoSensitivity
            | Self::Sigma2Percent
            | Self::PredictedCrossingsPerPeriod => Needs::FrequencyOrBand,
            _ => Needs::Nothing,
        }
    }

    /// A cell is a whole simulation (seconds, not milliseconds).
    pub fn slow(self) -> bool {
        self == Self::SimulatedRms
    }

    /// The metric of a name; an unknown name is an error listing them.
    pub fn from_name(name: &str) -> Result<Self> {
        METRICS
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| {
                Error::Infeasible(format!(
                    "unknown metric '{name}' (one of: {})",
                    METRICS.map(MetricKind::name).join(", ")
                ))
            })
    }
}

/// A frequency (Hz), or the peak over `points` log-spaced frequencies lo … hi (Hz), the grid of
/// [`log_point`], the same as an axis's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Place {
    At {
        hz: f64,
    },
    Peak {
        lo_hz: f64,
        hi_hz: f64,
        points: usize,
    },
}

/// Most frequencies of a band (each one a closed-loop prediction per cell).
pub const BAND_MAX_POINTS: usize = 10_000;

impl Place {
    /// The frequencies in Hz, in order.
    pub fn hz(&self) -> Vec<f64> {
        match *self {
            Place::At { hz } => vec![hz],
            Place::Peak {
                lo_hz,
                hi_hz,
                points,
            } => (0..points)
                .map(|k| log_point(lo_hz, hi_hz, k, points))
                .collect(),
        }
    }
}

/// A metric ready to evaluate: its kind, where it is read, the prediction's highest harmonic,
/// the simulated law.
#[derive(Debug, Clone, PartialEq)]
pub struct Metric {
    pub kind: MetricKind,
    pub place: Option<Place>,
    /// N of the closed-loop prediction (and of the simulated harmonics, capped at 99), as
    /// `closed-loop --max-harmonic`.
    pub max_harmonic: usize,
    pub law: ResetLaw,
    /// The place's frequencies in rad/s, checked once.
    freqs: Vec<f64>,
}

impl Metric {
    /// A checked metric: a place where the kind needs one (and none where it needs none), a
    /// band with lo < hi and 2 … [`BAND_MAX_POINTS`] points, frequencies in the core's range.
    /// `law` is used by [`MetricKind::SimulatedRms`] only.
    pub fn new(
        kind: MetricKind,
        place: Option<Place>,
        max_harmonic: usize,
        law: ResetLaw,
    ) -> Result<Self> {
        let name = kind.name();
        match (kind.needs(), place) {
            (Needs::Nothing, Some(_)) => {
                return Err(Error::Infeasible(format!(
                    "the metric {name} is not read at a frequency"
                )))
            }
            (Needs::Frequency | Needs::FrequencyOrBand, None) => {
                return Err(Error::Infeasible(format!(
                    "the metric {name} needs a frequency (or a band, where it takes the peak)"
                )))
            }
            (Needs::Frequency, Some(Place::Peak { .. })) => {
                return Err(Error::Infeasible(format!(
                    "the metric {name} is read at one frequency, not over a band"
                )))
            }
            _ => {}
        }
        if let Some(Place::Peak {
            lo_hz,
            hi_hz,
            points,
        }) = place
        {
            if lo_hz.partial_cmp(&hi_hz) != Some(std::cmp::Ordering::Less)
                || !(2..=BAND_MAX_POINTS).contains(&points)
            {
                return Err(Error::Infeasible(format!(
                    "a band needs lo < hi and 2 … {BAND_MAX_POINTS} points, got {lo_hz} .. {hi_hz} Hz with {points}"
                )));
            }
        }
        let freqs = match &place {
            Some(p) => checked_hz_list("frequency", &p.hz())?,
            None => Vec::new(),
        };
        law.validated()?;
        Ok(Self {
            kind,
            place,
            max_harmonic,
            law,
            freqs,
        })
    }

    /// The metric on one design, or why it has none; never a non-finite number.
    pub fn eval(&self, design: &Design) -> Result<f64> {
        let v = self.value(design)?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(Error::NotFinite {
                what: "the metric",
                context: format!(" ({} = {v})", self.kind.name()),
            })
        }
    }

    fn value(&self, design: &Design) -> Result<f64> {
        use MetricKind as K;
        let peak = |xs: &[f64]| xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        match self.kind {
            K::PhaseMarginDeg => Ok(design.build()?.margins()?.phase_margin_deg),
            K::BaseLinearPhaseMarginDeg => {
                Ok(design.build()?.margins()?.base_linear_phase_margin_deg)
            }
            K::CrossoverHz => Ok(design.build()?.margins()?.crossover_hz),
            K::WLbHz => {
                let el = design.build_element_only()?;
                let roots = w_lb_roots(&el, PsiMethod::Exact, ROOT_RANGE.0, ROOT_RANGE.1)?;
                roots
                    .first()
                    .map(|&w| rad_s_to_hz(w))
                    .ok_or_else(|| Error::Infeasible("no ω_lb (ψ = 0) in 1e-3 … 1e5 Hz".into()))
            }
            K::PsiDeg => {
                let el = design.build_element_only()?;
                Ok(psi_as_in_response(&el, self.freqs[0], PsiMethod::Exact)?.to_degrees())
            }
            K::DfSensitivityAbs
            | K::PseudoSensitivity
            | K::Sigma2Percent
            | K::PredictedCrossingsPerPeriod => {
                let p = design
                    .build()?
                    .closed_loop_hosisf(&self.freqs, self.max_harmonic)?;
                Ok(match self.kind {
                    K::DfSensitivityAbs => peak(&p.df_sensitivity_abs),
                    K::PseudoSensitivity => peak(&p.pseudo_sensitivity),
                    K::Sigma2Percent => peak(&p.sigma2_percent),
                    _ => p
                        .predicted_crossings_per_period
                        .iter()
                        .max()
                        .map_or(f64::NAN, |&c| c as f64),
                })
            }
            K::HBeta => Ok(match design.build()?.h_beta()?.verdict {
                Verdict::Holds => 1.0,
                Verdict::NotChecked => 0.0,
                Verdict::Fails => -1.0,
            }),
            K::ThetaN => {
                let built = design.build()?;
                let theta = built.theta_n()?;
                // As `check`: θ_N presumes a stable base-linear loop, unknown without a state
                // space (measured data).
                let stable = match built.base_linear_closed_loop() {
                    Ok(cl) => Some(cl.is_hurwitz()?),
                    Err(_) => None,
                };
                Ok(match theta.with_base_linear(stable).verdict {
                    ThetaVerdict::Holds => 1.0,
                    ThetaVerdict::NotProven => 0.0,
                    ThetaVerdict::NotApplicable => -1.0,
                })
            }
            K::SimulatedRms => {
                let opts = SimulatedOptions::new(self.law, self.max_harmonic.min(MAX_HARMONICS));
                let sim = design.build()?.closed_loop_simulated(&self.freqs, &opts)?;
                let point = sim
                    .points
                    .first()
                    .ok_or_else(|| Error::Infeasible("no simulated point".into()))?;
                match (&point.steady, &point.stopped) {
                    (Some(s), _) => Ok(s.rms),
                    (None, Some(why)) => Err(Error::Infeasible(format!("no steady state: {why}"))),
                    (None, None) => Err(Error::Infeasible("no steady state".into())),
                }
            }
        }
    }
}
