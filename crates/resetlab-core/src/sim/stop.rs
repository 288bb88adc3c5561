//! Why a run stopped or gave no steady state, as data: callers match the case (an unstable loop,
//! chattering, a budget …) instead of the message's first words. `Display` is the message the
//! CLI prints and the views show; serde writes that same text, so saved and printed JSON read as
//! before, and reads any text back as [`StopReason::Other`].

use std::fmt;

use num_complex::Complex64;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::engine::{GROWTH_LIMIT, LOCATE_COST, ZENO_RESETS};
use crate::error::{Error, Num};

/// Why a run stopped early, or why a simulated point has no steady state.
#[derive(Debug, Clone, PartialEq)]
pub enum StopReason {
    /// The run's work (flow steps, a located crossing counting `LOCATE_COST` of them) passed its limit
    /// at `t_s`.
    WorkBudget { work: f64, t_s: f64, limit: f64 },
    /// The loop state grew beyond [`GROWTH_LIMIT`] times its initial size by `t_s`; `pole` is the
    /// base-linear loop's right-half-plane pole (rad/s) when it has one.
    Unstable { t_s: f64, pole: Option<Complex64> },
    /// [`ZENO_RESETS`] consecutive resets less than 1 ns apart, the last at `t_s`.
    Zeno { t_s: f64 },
    /// The reset cap `limit` was reached: `resets` resets by `t_s`.
    Chattering {
        resets: usize,
        t_s: f64,
        limit: usize,
    },
    /// 20 times the reset cap in zero crossings (most ignored, as the dwell law does) by `t_s`.
    Crossings { crossings: usize, t_s: f64 },
    /// Another stop while the base-linear loop has a right-half-plane pole (rad/s): the reason
    /// with a note of the pole.
    WithUnstablePole {
        reason: Box<StopReason>,
        pole: Complex64,
    },
    /// The two-reset law's orbit of a loop whose base-linear part has a right-half-plane pole
    /// (rad/s): found by shooting, it need not attract anything.
    UnstableOrbit { pole: Complex64 },
    /// The run stayed bounded, but the base-linear loop has a right-half-plane pole (rad/s): no
    /// steady state is claimed.
    UnstableBaseLinear { pole: Complex64 },
    /// A simulated sweep's run stopped at its reset cap, which stands for `per_period` resets per
    /// period on average over `periods` periods.
    ResetRate {
        reason: Box<StopReason>,
        per_period: usize,
        periods: usize,
    },
    /// The run ended without a steady state (and without stopping).
    NoSteadyState,
    /// The simulation refused the run (a sweep's point, said so).
    NotSimulated(Error),
    /// The run could not start or went on (the two-reset law found no orbit …): the error alone.
    Failed(Error),
    /// A reason known only by its text (read back from a saved result).
    Other(String),
}

impl StopReason {
    /// The loop is unstable: its state grew without bound, or its base-linear part (no resets)
    /// has a right-half-plane pole.
    pub fn is_unstable(&self) -> bool {
        match self {
            Self::Unstable { .. }
            | Self::WithUnstablePole { .. }
            | Self::UnstableOrbit { .. }
            | Self::UnstableBaseLinear { .. } => true,
            Self::ResetRate { reason, .. } => reason.is_unstable(),
            _ => false,
        }
    }
}

/// Where the base-linear loop's unstable pole is, as the stop messages say it.
struct PoleAt(Complex64);

impl fmt::Display for PoleAt {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = self.0;
        write!(
            f,
            "the base-linear loop (no resets) has a pole at s = {:.4e} {} {:.4e}j rad/s",
            p.re,
            if p.im < 0.0 { '-' } else { '+' },
            p.im.abs()
        )
    }
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::WorkBudget { work, t_s, limit } => write!(
                f,
                "work budget: {} step-equivalents by t = {} s (a located crossing costs {LOCATE_COST}; limit {}); run stopped",
                Num(*work),
                Num(*t_s),
                Num(*limit)
            ),
            Self::Unstable { t_s, pole } => {
                write!(
                    f,
                    "unstable: the loop state grew beyond {GROWTH_LIMIT:.0e} times its initial size by t = {} s",
                    Num(*t_s)
                )?;
                match pole {
                    Some(p) => write!(f, "; {}", PoleAt(*p)),
                    None => Ok(()),
                }
            }
            Self::Zeno { t_s } => write!(
                f,
                "Zeno behaviour: {ZENO_RESETS} consecutive resets less than 1 ns apart at t = {t_s:.9} s; run stopped"
            ),
            Self::Chattering { resets, t_s, limit } => write!(
                f,
                "chattering: {resets} resets by t = {t_s:.6} s (limit {limit}); run stopped"
            ),
            Self::Crossings { crossings, t_s } => {
                write!(f, "{crossings} zero crossings by t = {t_s:.6} s; run stopped")
            }
            Self::WithUnstablePole { reason, pole } => {
                write!(f, "{reason}; note: {}", PoleAt(*pole))
            }
            Self::UnstableOrbit { pole } => write!(
                f,
                "unstable: {}, so the two-reset orbit found by shooting need not attract anything",
                PoleAt(*pole)
            ),
            Self::UnstableBaseLinear { pole } => write!(
                f,
                "unstable base-linear loop: {}; the state stayed bounded over this run, but no steady state is claimed",
                PoleAt(*pole)
            ),
            Self::ResetRate {
                reason,
                per_period,
                periods,
            } => write!(
                f,
                "{reason} (more than {per_period} resets per period on average over {periods} periods)"
            ),
            Self::NoSteadyState => f.write_str("the run gave no steady state"),
            Self::NotSimulated(e) => write!(f, "not simulated: {e}"),
            Self::Failed(e) => write!(f, "{e}"),
            Self::Other(text) => f.write_str(text),
        }
    }
}

/// The message, as a string: JSON reads as it did when the reason was one.
impl Serialize for StopReason {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// Any string, kept as its text: the case behind a saved message is not recovered.
impl<'de> Deserialize<'de> for StopReason {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        String::deserialize(d).map(Self::Other)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_and_json_are_the_text() {
        let pole = Complex64::new(2.5, -1.0);
        let chat = StopReason::Chattering {
            resets: 500,
            t_s: 0.25,
            limit: 500,
        };
        assert_eq!(
            chat.to_string(),
            "chattering: 500 resets by t = 0.250000 s (limit 500); run stopped"
        );
        let noted = StopReason::WithUnstablePole {
            reason: Box::new(chat),
            pole,
        };
        assert_eq!(
            noted.to_string(),
            "chattering: 500 resets by t = 0.250000 s (limit 500); run stopped; note: the base-linear loop (no resets) has a pole at s = 2.5000e0 - 1.0000e0j rad/s"
        );
        assert!(noted.is_unstable());
        let grew = StopReason::Unstable {
            t_s: 0.5,
            pole: None,
        };
        assert_eq!(
            grew.to_string(),
            "unstable: the loop state grew beyond 1e9 times its initial size by t = 0.5 s"
        );
        let json = serde_json::to_string(&Some(grew.clone())).unwrap();
        assert_eq!(json, format!("\"{grew}\""));
        let back: Option<StopReason> = serde_json::from_str(&json).unwrap();
        assert_eq!(back, Some(StopReason::Other(grew.to_string())));
        let budget = StopReason::WorkBudget {
            work: 1.5e7,
            t_s: 2.0,
            limit: 1e7,
        };
        assert_eq!(
            budget.to_string(),
            "work budget: 1.5e7 step-equivalents by t = 2 s (a located crossing costs 48; limit 1e7); run stopped"
        );
        assert!(!budget.is_unstable());
    }
}
