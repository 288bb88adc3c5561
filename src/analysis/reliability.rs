//! The data analyses beside the closed-loop prediction (docs/conventions.md, "Stability and
//! reliability from data"): σ₂, σ_t and σ_d of the predicted reset trigger over the prediction's
//! grid, the bands where the trigger is unreliable, and the Ψ bound of nonlinearity shaping with
//! the loop's C_pre taken as the filter F of a complementary pair (F⁻¹ in C_pos).

use resetlab_core::design::BuiltDesign;
use resetlab_core::hosisf::{hosisf, psi_bound, reliability, shaping_weight, HosisfResponse};
use resetlab_core::hosisf::{LoopChains, LureForm};
use resetlab_core::units::{db, rad_s_list_to_hz};

/// The target σ₂,max of the Ψ bound the view draws (the toolbox's example: 15 %).
pub const PSI_SIGMA2_MAX: f64 = 0.15;

/// σ_t, σ_d and Ψ over the prediction's grid.
#[derive(Clone, Debug)]
pub struct Reliability {
    pub f_hz: Vec<f64>,
    /// σ₂ (%) of the loop as it is.
    pub sigma2: Vec<f64>,
    /// σ_t, σ_d (%), `None` where absent (`absent` says why).
    pub sigma_t: Vec<Option<f64>>,
    pub sigma_d: Vec<Option<f64>>,
    pub absent: Vec<Option<String>>,
    /// The predicted reset instants of each frequency, as offsets (ms) from where the trigger's
    /// first harmonic crosses zero (one half period; the other half repeats them).
    pub offsets_ms: Vec<Vec<f64>>,
    /// The predicted reset instants over one period (ms after a zero of r = sin ωt, ascending),
    /// to set beside the simulated ones.
    pub predicted_ms: Vec<Vec<f64>>,
    /// Frequency intervals (Hz) where σ_d > 100 %: extra crossings, the trigger is unreliable.
    pub unreliable: Vec<(f64, f64)>,
    pub psi: Result<PsiView, String>,
}

/// Ψ and the weight of the pair (dB).
#[derive(Clone, Debug)]
pub struct PsiView {
    /// Ψ (dB) of the loop without the pair; `None` where it is ∞ (no harmonics).
    pub psi_db: Vec<Option<f64>>,
    /// With a C_pre: W = |F(jω)| max_n |F⁻¹(jnω)| (dB), and σ₂ (%) of the loop without the pair.
    pub weight_db: Option<Vec<f64>>,
    pub sigma2_without: Option<Vec<f64>>,
}

/// Intervals (Hz) of consecutive grid points where `flag` holds, with the largest `value` of each;
/// an interval's ends lie halfway (in log f) to the neighbours outside it.
pub fn runs<T: Copy + PartialOrd>(f_hz: &[f64], flag: &[bool], value: &[T]) -> Vec<(f64, f64, T)> {
    let mid = |i: usize| (f_hz[i] * f_hz[i + 1]).sqrt();
    let mut out = Vec::new();
    let mut open: Option<(f64, T)> = None;
    for (i, (&on, &v)) in flag.iter().zip(value).enumerate() {
        open = match (on, open) {
            (true, None) => Some((if i == 0 { f_hz[0] } else { mid(i - 1) }, v)),
            (true, Some((s, m))) => Some((s, if v > m { v } else { m })),
            (false, Some((s, m))) => {
                out.push((s, mid(i - 1), m));
                None
            }
            (false, None) => None,
        };
    }
    if let (Some((s, m)), Some(&last)) = (open, f_hz.last()) {
        out.push((s, last, m));
    }
    out
}

/// The analyses of `built`'s prediction `r` (its Lur'e form's harmonics up to `r.max_harmonic`).
pub fn of(built: &BuiltDesign, r: &HosisfResponse) -> Result<Reliability, String> {
    let lure = LureForm::from_design(built).map_err(|e| e.to_string())?;
    let rel = reliability(&lure, r);
    let f_hz = rad_s_list_to_hz(&r.freq);
    let sigma_d: Vec<Option<f64>> = rel.iter().map(|x| x.sigma_d_percent.ok()).collect();
    let flag: Vec<bool> = sigma_d
        .iter()
        .map(|d| d.is_some_and(|d| d > 100.0))
        .collect();
    let unreliable = runs(&f_hz, &flag, &vec![0u8; flag.len()])
        .into_iter()
        .map(|(a, b, _)| (a, b))
        .collect();
    Ok(Reliability {
        sigma2: r.sigma2_percent.clone(),
        sigma_t: rel.iter().map(|x| x.sigma_t_percent.ok()).collect(),
        absent: rel
            .iter()
            .map(|x| {
                (x.sigma_t_percent.and(x.sigma_d_percent))
                    .err()
                    .map(|e| e.to_string())
            })
            .collect(),
        offsets_ms: rel
            .iter()
            .zip(&r.freq)
            .map(|(x, &w)| x.crossing_offsets.iter().map(|o| o / w * 1e3).collect())
            .collect(),
        predicted_ms: rel
            .iter()
            .zip(&r.freq)
            .map(|(x, &w)| {
                let period = std::f64::consts::TAU;
                let mut t: Vec<f64> = x
                    .crossing_offsets
                    .iter()
                    .flat_map(|o| [0.0, std::f64::consts::PI].map(|h| x.first_zero_phase + o + h))
                    .map(|th| th.rem_euclid(period) / w * 1e3)
                    .collect();
                t.sort_by(f64::total_cmp);
                t
            })
            .collect(),
        sigma_d,
        unreliable,
        psi: psi_view(built, r),
        f_hz,
    })
}

/// Ψ of the loop without the pair: with a C_pre = F, the loop whose C_pos is multiplied by F
/// (F⁻¹ removed from it) and whose C_pre is 1; without one, the loop as it is.
fn psi_view(built: &BuiltDesign, r: &HosisfResponse) -> Result<PsiView, String> {
    let to_db = |v: Vec<f64>| -> Vec<Option<f64>> {
        v.into_iter()
            .map(|x| x.is_finite().then(|| db(x)))
            .collect()
    };
    let chains = built.loop_chains().map_err(|e| e.to_string())?;
    if chains.pre.is_unit() {
        let psi = psi_bound(r, PSI_SIGMA2_MAX).map_err(|e| e.to_string())?;
        return Ok(PsiView {
            psi_db: to_db(psi),
            weight_db: None,
            sigma2_without: None,
        });
    }
    let mut post = chains.post.clone();
    post.append(&chains.pre);
    let without = LoopChains {
        pre: resetlab_core::lti::Chain::unit(),
        trigger: chains.trigger.clone(),
        parallel: chains.parallel.clone(),
        post,
    };
    let lure = LureForm::new(built.element.clone(), without).map_err(|e| e.to_string())?;
    let base = hosisf(&lure, &r.freq, r.max_harmonic).map_err(|e| e.to_string())?;
    let psi = psi_bound(&base, PSI_SIGMA2_MAX).map_err(|e| e.to_string())?;
    let weight = shaping_weight(&chains.pre, &r.freq, r.max_harmonic).map_err(|e| e.to_string())?;
    Ok(PsiView {
        psi_db: to_db(psi),
        weight_db: Some(weight.into_iter().map(db).collect()),
        sigma2_without: Some(base.sigma2_percent),
    })
}
