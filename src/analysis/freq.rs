//! The frequency-domain analyses: ψ(ω) and the HOSIDF curves of the part each view shows, the
//! names those curves carry, and the margins and stability checks of the Results tab.

use resetlab_core::design::{BuiltDesign, HosidfOf, Margins};
use resetlab_core::element::ResetElement;
use resetlab_core::hosidf::{hosidf, HosidfResponse};
use resetlab_core::psi::{psi_response, PsiMethod};
use resetlab_core::stability::{lemma1, HBetaReport, Lemma1Report, ThetaReport};
use resetlab_core::units::{db, hz_list_to_rad_s, log_space, rad_s_list_to_hz, rad_s_to_hz};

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
    /// The band (Hz) of the loop's measured data, when a block holds some: the sweeps then span
    /// only the part of 0.1 … 1000 Hz where every harmonic they show lies inside it.
    pub data_band_hz: Option<(f64, f64)>,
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
    /// Why H_β was not checked (a measured plant has no state space: fit a model).
    pub h_beta_error: Option<String>,
    pub base_linear_stable: Option<bool>,
    /// θ_N on the loop's analysis grid (its verdict already judged against the base-linear
    /// loop's stability), or why it could not be evaluated.
    pub theta: Result<ThetaReport, String>,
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
    let data_band = match &source {
        Source::Built(b) => b.general().map(|g| (g.w_min(), g.w_max())),
        Source::ElementOnly(..) => None,
    }
    .filter(|(_, hi)| hi.is_finite())
    .map(|(lo, hi)| (rad_s_to_hz(lo), rad_s_to_hz(hi)));
    let f_hz = match data_band {
        None => log_space(0.1, 1000.0, 400),
        Some(band) => data_grid(band)?,
    };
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
        data_band_hz: data_band,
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

/// The sweeps' grid for a loop whose data spans `lo … hi` Hz: 400 points over the part of
/// 0.1 … 1000 Hz where every harmonic up to the highest shown lies inside the data (a hair
/// inside, so that no conversion rounds a point out).
fn data_grid((lo, hi): (f64, f64)) -> Result<Vec<f64>, String> {
    let n_max = HARMONICS[HARMONICS.len() - 1] as f64;
    let (a, b) = (
        (lo * (1.0 + 1e-9)).max(0.1),
        (hi / n_max * (1.0 - 1e-9)).min(1000.0),
    );
    if a >= b {
        return Err(format!(
            "the loop's measured data spans {lo:.4} … {hi:.4} Hz: too narrow for the sweeps, whose harmonics up to n = {n_max} must lie inside it (nothing is extrapolated)"
        ));
    }
    Ok(log_space(a, b, 400))
}

/// Margins and stability checks of a built design (the Results tab).
pub fn checks(built: &BuiltDesign) -> Checks {
    let h_beta = built
        .h_beta()
        .map_err(|e| super::displayable(&e.to_string()));
    let base_linear_stable = built
        .base_linear_closed_loop()
        .and_then(|c| c.is_hurwitz())
        .ok();
    Checks {
        margins: built.margins().map_err(|e| e.to_string()),
        h_beta_error: h_beta.as_ref().err().cloned(),
        h_beta: h_beta.ok(),
        base_linear_stable,
        lemma1: built.element.as_ref().and_then(|el| lemma1(el).ok()),
        theta: built
            .theta_n()
            .map(|t| t.with_base_linear(base_linear_stable))
            .map_err(|e| super::displayable(&e.to_string())),
    }
}
