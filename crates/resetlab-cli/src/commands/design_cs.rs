//! `resetlab design-cs`: the trigger's shaping filter C_s for a phase peak (the toolbox's
//! `design_Cs_maxPhase` problem; docs/conventions.md, "The C_s designer"), with its constraint
//! residuals, and with `--design` or `--preset` that design with its loop's C_s replaced.
//! An infeasible problem is an answer (`feasible: false` and why), not a failure.

use clap::Args;
use serde::Serialize;

use resetlab_core::design::{design_cs, Block, CsDesignSpec, CsVerdict, Design, LoopSpec};
use resetlab_core::units::hz_to_rad_s;

use super::Doc;
use crate::fail::Fail;

#[derive(Args, Debug, Clone)]
pub struct DesignCsArgs {
    /// The order p of A and B (1 … 4).
    #[arg(long, value_name = "P")]
    pub order: usize,
    /// ω_r (Hz): C_s is a function of x = s/ω_r (the reset element's corner).
    #[arg(long = "corner-hz", value_name = "HZ", allow_hyphen_values = true)]
    pub corner_hz: f64,
    /// ω_pk (Hz): where C_s's phase must have its maximum (also `--at-hz`).
    #[arg(
        long = "peak-hz",
        visible_alias = "at-hz",
        value_name = "HZ",
        allow_hyphen_values = true
    )]
    pub peak_hz: f64,
    /// k_∞ = a_p/b_p, C_s's high-frequency gain (> 0).
    #[arg(long = "k-inf", value_name = "K", allow_hyphen_values = true)]
    pub k_inf: f64,
    /// φ_max (degrees): the phase at ω_pk must not exceed it; without it, no cap.
    #[arg(long = "phase-cap-deg", value_name = "DEG", allow_hyphen_values = true)]
    pub phase_cap_deg: Option<f64>,
    /// A design JSON file whose loop gets the result as its C_s (printed as `design`).
    #[arg(long, value_name = "FILE", conflicts_with = "preset")]
    pub design: Option<String>,
    /// A preset whose loop gets the result as its C_s (printed as `design`).
    #[arg(long, value_name = "NAME")]
    pub preset: Option<String>,
}

/// Every constraint, evaluated from the printed coefficients.
#[derive(Serialize)]
pub struct Residuals {
    pub eq: Vec<f64>,
    pub k_inf: f64,
    pub slope: f64,
    pub curvature: f64,
    pub band_excess_deg: f64,
    pub min_damping: f64,
    pub root_decades: f64,
    pub cap_excess_deg: Option<f64>,
    pub max_violation: f64,
}

#[derive(Serialize)]
pub struct DesignCsOutput {
    pub feasible: bool,
    pub note: Option<String>,
    pub a: Option<Vec<f64>>,
    pub b: Option<Vec<f64>>,
    pub phase_at_peak_deg: Option<f64>,
    pub phase_peak_hz: Option<f64>,
    pub residuals: Option<Residuals>,
    pub c_s: Option<Block>,
    pub design: Option<Design>,
    pub design_note: Option<String>,
}

pub fn run(a: DesignCsArgs) -> Result<DesignCsOutput, Fail> {
    let cap = a.phase_cap_deg.map(f64::to_radians);
    if let Some(c) = a.phase_cap_deg.filter(|c| !c.is_finite()) {
        return Err(Fail::flag(
            "--phase-cap-deg",
            format!("must be a finite number, got {c}"),
        ));
    }
    let spec = CsDesignSpec {
        order: a.order,
        w_r: hz_to_rad_s(a.corner_hz),
        w_pk: hz_to_rad_s(a.peak_hz),
        k_inf: a.k_inf,
        phase_cap: cap,
    };
    let base = load(&a)?;
    let d = design_cs(&spec).map_err(|e| Fail::flag(flag_of(&e.to_string()), e))?;
    let note = match &d.verdict {
        CsVerdict::Feasible => None,
        CsVerdict::Infeasible { message, .. } => Some(message.clone()),
    };
    let c_s = d.block().ok();
    let residuals = d.residuals.as_ref().map(|r| Residuals {
        eq: r.eq.clone(),
        k_inf: r.k_inf,
        slope: r.slope,
        curvature: r.curvature,
        band_excess_deg: r.band_excess.to_degrees(),
        min_damping: r.min_damping,
        root_decades: r.root_decades,
        cap_excess_deg: r.cap_excess.map(f64::to_degrees),
        max_violation: r.max_violation(),
    });
    let (design, design_note) = match (base, &c_s) {
        (None, _) => (None, None),
        (Some(_), None) => (
            None,
            Some("the design is not printed: the problem has no solution".to_string()),
        ),
        (Some(base), Some(block)) => {
            let (d, n) = with_c_s(base, block.clone())?;
            (Some(d), Some(n))
        }
    };
    Ok(DesignCsOutput {
        feasible: d.feasible(),
        note,
        a: d.filter.as_ref().map(|f| f.a.clone()),
        b: d.filter.as_ref().map(|f| f.b.clone()),
        phase_at_peak_deg: d.phase_at_peak.map(f64::to_degrees),
        phase_peak_hz: d.peak_w.map(resetlab_core::units::rad_s_to_hz),
        residuals,
        c_s,
        design,
        design_note,
    })
}

/// The flag a core error is about, by the quantity its message names.
fn flag_of(message: &str) -> &'static str {
    if message.starts_with("C_s order") {
        "--order"
    } else if message.starts_with("ω_r") {
        "--corner-hz"
    } else if message.starts_with("ω_pk") {
        "--peak-hz"
    } else if message.starts_with("k_∞") {
        "--k-inf"
    } else {
        "--phase-cap-deg"
    }
}

fn load(a: &DesignCsArgs) -> Result<Option<Design>, Fail> {
    if let Some(name) = &a.preset {
        return resetlab_core::presets::preset(name)
            .map(Some)
            .map_err(|e| Fail::flag("--preset", e));
    }
    let Some(path) = &a.design else {
        return Ok(None);
    };
    let flag = format!("--design {path}");
    let text = std::fs::read_to_string(path).map_err(|e| Fail::flag(&flag, e))?;
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| Fail::flag(&flag, e))
}

/// The design with its loop's C_s replaced by `block` (a version-1 design becomes its general
/// loop first), and what was done, in words.
fn with_c_s(base: Design, block: Block) -> Result<(Design, String), Fail> {
    let converted = base.loop_.is_none();
    let mut d = base.to_general()?;
    let had = d.loop_.as_ref().and_then(|l| l.c_s.as_ref()).is_some();
    let loop_: &mut LoopSpec = d
        .loop_
        .as_mut()
        .ok_or_else(|| Fail::Internal("a general design without a loop".into()))?;
    loop_.c_s = Some(block);
    let what = match (converted, had) {
        (true, _) => {
            "the version-1 design was converted to its general loop (C_pre = C_s = 1) \
                      and its loop.c_s set to the result"
        }
        (false, true) => "the design's loop.c_s was replaced by the result",
        (false, false) => "the design's loop had no C_s; loop.c_s set to the result",
    };
    Ok((d, what.to_string()))
}

pub const DOC: Doc = Doc {
    example: "design-cs --order 2 --corner-hz 10 --peak-hz 95 --k-inf 0.3 --phase-cap-deg 15",
    keys: &[
        ("feasible", "whether a C_s meets every constraint (to 1e-6)"),
        (
            "note",
            "why not, when infeasible: the constraint that cannot be met and the k_∞ reached (null when feasible)",
        ),
        (
            "a",
            "A's coefficients a₀ … a_p, ascending in x = s/ω_r (a₀ = 1); for an infeasible problem its least-infeasible point; null where there is none",
        ),
        ("b", "B's coefficients b₀ … b_p, as `a`"),
        (
            "phase_at_peak_deg",
            "∠C_s at ω_pk (degrees, unwrapped from 0 at ω = 0); null with `a`",
        ),
        (
            "phase_peak_hz",
            "where ∠C_s is highest over ω_pk·10^{±3} (Hz): ω_pk for a solution; null where the highest is at an end of that range",
        ),
        ("residuals", "every constraint, evaluated from `a` and `b` (null with them)"),
        ("residuals.eq", "Eq_1 … Eq_p: c_{2m−2} + c_{2m−1} of A(x)B(−x) (0)"),
        ("residuals.k_inf", "a_p/(b_p k_∞) − 1 (0)"),
        ("residuals.slope", "d∠C_s/d ln ω at ω_pk (rad; 0)"),
        ("residuals.curvature", "d²∠C_s/d(ln ω)² at ω_pk (rad; < 0, a maximum)"),
        (
            "residuals.band_excess_deg",
            "max ∠C_s(ω) − ∠C_s(ω_pk) over ω_pk·10^{±0.6} (degrees; ≤ 0)",
        ),
        ("residuals.min_damping", "the smallest −Re r/|r| of A's and B's roots (≥ 0.02)"),
        ("residuals.root_decades", "the farthest root from ω_pk (decades; ≤ 4)"),
        ("residuals.cap_excess_deg", "∠C_s(ω_pk) − φ_max (degrees; ≤ 0); null without a cap"),
        ("residuals.max_violation", "the largest violation of any of them (0 when all hold)"),
        (
            "c_s",
            "the result as a block for a design's `loop.c_s` (one `tf` factor in s, rad/s); null when infeasible",
        ),
        ("c_s.*", "the block (`{\"factors\": [{\"kind\": \"tf\", \"num\": […], \"den\": […]}]}`)"),
        (
            "design",
            "with --design or --preset and a solution: that design with loop.c_s replaced by `c_s` (null otherwise)",
        ),
        ("design.*", "the design, in the schema of `resetlab preset`"),
        ("design_note", "what was done to the design, or why it is not printed (null without one)"),
    ],
};
