//! The search of the C_s designer (p = 2 … 4, checked by the caller): the remaining equation
//! ln k(u) = ln k_∞ scanned along the top free coefficient (densely over the window where the
//! phase at ω_pk is positive, in asinh steps beyond it), every sign change bisected, every root
//! checked against every inequality; for p = 3, 4 a maximisation over the other coefficients (a
//! grid, then Nelder–Mead from its three best points).

use super::candidate::{
    band_excess, phase, slope_curvature, split, Split, CS_MIN_DAMPING, CS_ROOT_SPAN,
};
use super::CsDesignSpec;

/// Scan range of the top coefficient beyond the positive-phase window, in asinh.
const SCAN_T: f64 = 12.0;
/// Grid range of the other coefficients, in t = asinh u.
const OUTER_T: f64 = 6.0;
/// A root of the k-equation is accepted when |ln k − ln k_∞| is below this.
const ROOT_TOL: f64 = 1e-9;

/// What the search found: the best solution's free coefficients, or the point nearest to k_∞
/// among those meeting the inequalities checked during the scan (damping, span, a maximum,
/// the cap), with what the message needs.
pub struct Found {
    pub best: Option<Vec<f64>>,
    pub nearest: Option<Vec<f64>>,
    nearest_gap: f64,
    best_phase: f64,
    k_range: Option<(f64, f64)>,
    rejected: Rejected,
    nu: f64,
}

/// Why roots of the k-equation were rejected.
#[derive(Default)]
struct Rejected {
    damping: bool,
    minimum: bool,
    lowest_above_cap: Option<f64>,
    band: bool,
}

impl Found {
    /// The reason for an infeasible verdict, on one line.
    pub fn message(&self, spec: &CsDesignSpec) -> String {
        let (p, k) = (spec.order, spec.k_inf);
        let cap = if spec.phase_cap.is_some() {
            ", below the cap"
        } else {
            ""
        };
        let head = format!(
            "no order-{p} C_s has its phase maximum at ω_pk = {:.6} ω_r with k_∞ = {k}",
            self.nu
        );
        let rej = &self.rejected;
        let mut why = Vec::new();
        if rej.damping {
            why.push(format!(
                "unstable, damped below {CS_MIN_DAMPING} or with a root beyond {CS_ROOT_SPAN:e} \
                 of ω_pk"
            ));
        }
        if rej.minimum {
            why.push("a phase minimum there, not a maximum".to_string());
        }
        if let Some(low) = rej.lowest_above_cap {
            why.push(format!(
                "a phase above the cap (the lowest {:.3}°)",
                low.to_degrees()
            ));
        }
        if rej.band {
            why.push("a higher phase elsewhere within 0.6 decades of ω_pk".to_string());
        }
        let mut parts = Vec::new();
        if !why.is_empty() {
            parts.push(format!(
                "those that reach k_∞ with a stationary phase at ω_pk have {}",
                why.join("; or ")
            ));
        }
        if let Some((lo, hi)) = self.k_range {
            let reach = if k < lo || k > hi {
                format!("only k_∞ = {lo:.6} … {hi:.6}")
            } else {
                format!("values of k_∞ in {lo:.6} … {hi:.6}, but not k_∞ itself")
            };
            parts.push(format!(
                "those with a maximum there (stable, damping ≥ {CS_MIN_DAMPING}{cap}) reach \
                 {reach} (least-infeasible: k_∞ = {:.6})",
                k * self.nearest_gap.exp()
            ));
        }
        if parts.is_empty() {
            parts.push(format!(
                "none with a phase maximum there is stable with damping ≥ {CS_MIN_DAMPING}{cap} \
                 and its roots within {CS_ROOT_SPAN:e} of ω_pk"
            ));
        }
        format!("{head}: {}", parts.join("; "))
    }
}

struct Search {
    p: usize,
    nu: f64,
    ln_k: f64,
    cap: Option<f64>,
    found: Found,
}

/// Run the search for order p ≥ 2, ν = ω_pk/ω_r.
pub fn run(p: usize, nu: f64, ln_k: f64, cap: Option<f64>) -> Found {
    let mut s = Search {
        p,
        nu,
        ln_k,
        cap,
        found: Found {
            best: None,
            nearest: None,
            nearest_gap: f64::INFINITY,
            best_phase: f64::NEG_INFINITY,
            k_range: None,
            rejected: Rejected::default(),
            nu,
        },
    };
    if p == 2 {
        s.inner(&[], 4001);
        return s.found;
    }
    // p = 3: one outer coefficient u₁ (in asinh); its solutions form a narrow window (the best
    // phase sits on the damping bound, a lightly damped zero pair), hence the fine grid.
    // p = 4: u₁ (in asinh) and δ = D₀ − R₀ = 6 − 4u₁ + 2u₂ > 0 (in log₁₀), the width of the
    // window where the phase can be positive: in (u₁, u₂) the solutions are a thin band along
    // δ ≈ 0, in these coordinates 15 % of the plane.
    let (grid, polish): (Vec<Vec<f64>>, usize) = if p == 3 {
        let n = 601;
        let step = 2.0 * OUTER_T / (n - 1) as f64;
        (
            (0..n).map(|i| vec![-OUTER_T + step * i as f64]).collect(),
            401,
        )
    } else {
        let n = 31;
        let (st, sl) = (2.0 * OUTER_T / (n - 1) as f64, 12.0 / (n - 1) as f64);
        let g = (0..n * n)
            .map(|i| vec![-OUTER_T + st * (i % n) as f64, -8.0 + sl * (i / n) as f64])
            .collect();
        (g, 301)
    };
    let to_u = |t: &[f64]| -> Vec<f64> {
        let u1 = t[0].sinh();
        match t.get(1) {
            None => vec![u1],
            Some(l) => vec![u1, (10f64.powf(*l) - 6.0 + 4.0 * u1) / 2.0],
        }
    };
    let step = if p == 3 {
        2.0 * OUTER_T / 600.0
    } else {
        2.0 * OUTER_T / 30.0
    };
    let mut starts: Vec<(f64, Vec<f64>)> = Vec::new();
    for t in grid {
        if let Some(ph) = s.inner(&to_u(&t), 201) {
            starts.push((ph, t));
        }
    }
    starts.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (_, t0) in starts.iter().take(3) {
        let mut f = |t: &[f64]| s.inner(&to_u(t), polish).map_or(f64::INFINITY, |ph| -ph);
        nelder_mead(&mut f, t0, 0.5 * step, 50 * t0.len());
    }
    s.found
}

impl Search {
    /// ln k(u) − ln k_∞ where P splits; the nearest point and the k_∞ reached are tracked over
    /// the points meeting the scan's inequalities.
    fn eval(&mut self, u: &[f64]) -> Option<f64> {
        let sp = split(self.p, self.nu, u)?;
        let g = sp.ln_k - self.ln_k;
        if self.scan_ok(&sp).is_some() {
            let k = sp.ln_k.exp();
            let f = &mut self.found;
            f.k_range = Some(f.k_range.map_or((k, k), |(lo, hi)| (lo.min(k), hi.max(k))));
            if g.abs() < f.nearest_gap.abs() {
                f.nearest_gap = g;
                f.nearest = Some(u.to_vec());
            }
        }
        Some(g)
    }

    /// The inequalities cheap enough for every scan point: damping, span, a maximum (not a
    /// minimum) at ω_pk, the cap. The phase at ω_pk where they hold.
    fn scan_ok(&self, sp: &Split) -> Option<f64> {
        if sp.damping() < CS_MIN_DAMPING || !sp.in_span() {
            return None;
        }
        let (z, q) = sp.zeros_poles(self.nu);
        let (_, curvature) = slope_curvature(&z, &q, self.nu);
        let ph = phase(&z, &q, self.nu);
        (curvature < 0.0 && self.cap.is_none_or(|c| ph <= c)).then_some(ph)
    }

    /// A root of the k-equation: every constraint checked (what fails is counted for the
    /// message); its phase if it holds them all.
    fn accept(&mut self, u: &[f64]) -> Option<f64> {
        let sp = split(self.p, self.nu, u)?;
        if (sp.ln_k - self.ln_k).abs() > ROOT_TOL {
            return None;
        }
        let rej = &mut self.found.rejected;
        if sp.damping() < CS_MIN_DAMPING || !sp.in_span() {
            rej.damping = true;
            return None;
        }
        let (z, q) = sp.zeros_poles(self.nu);
        if slope_curvature(&z, &q, self.nu).1 >= 0.0 {
            rej.minimum = true;
            return None;
        }
        let ph = phase(&z, &q, self.nu);
        if let Some(cap) = self.cap {
            if ph > cap {
                rej.lowest_above_cap = Some(rej.lowest_above_cap.map_or(ph, |l: f64| l.min(ph)));
                return None;
            }
        }
        if band_excess(&z, &q, self.nu).0 > 1e-12 {
            rej.band = true;
            return None;
        }
        Some(ph)
    }

    /// Scan the top coefficient with the others fixed at `outer` (n points where the phase at
    /// ω_pk is positive, n/2 where it is not, n/4 for p ≥ 3); the best phase of the solutions found (also kept
    /// in `found` when it is the best so far). With w = (−1)^{p−1} u_{p−1}, R = R₀ + w and the
    /// peak condition's denominator (2p − 1)R − νR′ = D₀ + w: the phase is positive for
    /// −D₀ < w < −R₀ (R < 0 < D), negative for w > max(−R₀, −D₀); elsewhere h ≤ 0.
    fn inner(&mut self, outer: &[f64], n: usize) -> Option<f64> {
        let p = self.p;
        let sign = |j: usize| if j.is_multiple_of(2) { 1.0 } else { -1.0 };
        let mut even = vec![1.0];
        even.extend_from_slice(outer);
        let r0: f64 = even.iter().enumerate().map(|(j, v)| sign(j) * v).sum();
        let d0: f64 = even
            .iter()
            .enumerate()
            .map(|(j, v)| sign(j) * (2 * p - 1 - 2 * j) as f64 * v)
            .sum();
        let mut ws = Vec::with_capacity(n + n / 2);
        if d0 > r0 {
            for i in 1..=n {
                let s = 0.5 * (1.0 - (std::f64::consts::PI * i as f64 / (n + 1) as f64).cos());
                ws.push(-d0 + (d0 - r0) * s);
            }
        }
        let edge = (-r0).max(-d0);
        let m = if p == 2 { n / 2 } else { n / 4 };
        for i in 1..=m {
            ws.push(edge + (SCAN_T * i as f64 / m as f64).sinh());
        }
        let mut u = outer.to_vec();
        u.push(0.0);
        let last = u.len() - 1;
        let to_u = sign(p - 1);
        let mut prev: Option<(f64, f64)> = None;
        let mut best: Option<f64> = None;
        for w in ws {
            u[last] = to_u * w;
            let g = self.eval(&u);
            if let (Some((wp, gp)), Some(gc)) = (prev, g) {
                if (gp < 0.0) != (gc < 0.0) {
                    if let Some(wr) = self.bisect(&mut u, to_u, (wp, gp), (w, gc)) {
                        u[last] = to_u * wr;
                        if let Some(ph) = self.accept(&u) {
                            best = Some(best.map_or(ph, |b: f64| b.max(ph)));
                            if ph > self.found.best_phase {
                                self.found.best_phase = ph;
                                self.found.best = Some(u.clone());
                            }
                        }
                    }
                }
            }
            prev = g.map(|g| (w, g));
        }
        best
    }

    /// Bisection in w between a sign change; `None` if P stops splitting inside. Returns the
    /// end with the smaller |g|.
    fn bisect(&mut self, u: &mut [f64], to_u: f64, lo: (f64, f64), hi: (f64, f64)) -> Option<f64> {
        let last = u.len() - 1;
        let ((mut a, mut ga), (mut b, mut gb)) = (lo, hi);
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if m <= a.min(b) || m >= a.max(b) {
                break;
            }
            u[last] = to_u * m;
            let gm = self.eval(u)?;
            if gm.abs() < 1e-14 {
                return Some(m);
            }
            if (gm < 0.0) == (ga < 0.0) {
                (a, ga) = (m, gm);
            } else {
                (b, gb) = (m, gm);
            }
        }
        Some(if ga.abs() <= gb.abs() { a } else { b })
    }
}

/// Nelder–Mead minimisation of f (values may be +∞: worse than any finite one) from x0 with
/// initial steps `step`, at most `max_eval` evaluations; standard coefficients (1, 2, ½, ½).
fn nelder_mead(f: &mut impl FnMut(&[f64]) -> f64, x0: &[f64], step: f64, max_eval: usize) {
    let n = x0.len();
    let mut pts: Vec<(Vec<f64>, f64)> = Vec::with_capacity(n + 1);
    pts.push((x0.to_vec(), f(x0)));
    for i in 0..n {
        let mut x = x0.to_vec();
        x[i] += step;
        let v = f(&x);
        pts.push((x, v));
    }
    let mut evals = n + 1;
    let along = |c: &[f64], w: &[f64], s: f64| -> Vec<f64> {
        c.iter().zip(w).map(|(c, w)| c + s * (c - w)).collect()
    };
    while evals < max_eval {
        pts.sort_by(|a, b| a.1.total_cmp(&b.1));
        let size = pts[1..]
            .iter()
            .flat_map(|(x, _)| x.iter().zip(&pts[0].0).map(|(a, b)| (a - b).abs()))
            .fold(0.0, f64::max);
        if size < 1e-10 {
            break;
        }
        let mut c = vec![0.0; n];
        for (x, _) in &pts[..n] {
            for (ci, xi) in c.iter_mut().zip(x) {
                *ci += xi / n as f64;
            }
        }
        let worst = pts[n].clone();
        let xr = along(&c, &worst.0, 1.0);
        let fr = f(&xr);
        evals += 1;
        if fr < pts[0].1 {
            let xe = along(&c, &worst.0, 2.0);
            let fe = f(&xe);
            evals += 1;
            pts[n] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < pts[n - 1].1 {
            pts[n] = (xr, fr);
        } else {
            let xc = if fr < worst.1 {
                along(&c, &worst.0, 0.5)
            } else {
                along(&c, &worst.0, -0.5)
            };
            let fc = f(&xc);
            evals += 1;
            if fc < fr.min(worst.1) {
                pts[n] = (xc, fc);
            } else {
                let best = pts[0].0.clone();
                for (x, v) in pts.iter_mut().skip(1) {
                    for (xi, bi) in x.iter_mut().zip(&best) {
                        *xi = bi + 0.5 * (*xi - bi);
                    }
                    *v = f(x);
                    evals += 1;
                }
            }
        }
    }
}
