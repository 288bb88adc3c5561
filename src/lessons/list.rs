//! The eight lessons, in the paper's order: the Clegg integrator, FORE and γ, CgLp, higher
//! harmonics, ψ and ω_lb, FOSRE, the closed loop and its reset law, the tuning guideline.

use resetlab_core::design::{ElementSpec, HosidfOf};
use resetlab_core::presets::preset;
use resetlab_core::sim::ResetLaw;
use resetlab_core::units::{hz_to_rad_s, rad_s_to_hz};

use super::checks as c;
use super::{Knob, Lesson};
use crate::state::{SharedState, Tab};

/// Load a preset into the scene (a constant name from the preset table, tested to exist).
fn load(s: &mut SharedState, name: &str) {
    if let Ok(d) = preset(name) {
        s.preset_name = name.into();
        s.design = d;
    }
}

fn gamma_of(s: &SharedState) -> Option<f64> {
    match s.design.element.as_ref()? {
        ElementSpec::Gci { gamma }
        | ElementSpec::Fore { gamma, .. }
        | ElementSpec::Sore { gamma, .. }
        | ElementSpec::Sosre { gamma, .. }
        | ElementSpec::Fosre { gamma, .. } => Some(*gamma),
        _ => None,
    }
}

fn set_gamma(s: &mut SharedState, v: f64) {
    if let Some(
        ElementSpec::Gci { gamma }
        | ElementSpec::Fore { gamma, .. }
        | ElementSpec::Sore { gamma, .. }
        | ElementSpec::Sosre { gamma, .. }
        | ElementSpec::Fosre { gamma, .. },
    ) = s.design.element.as_mut()
    {
        *gamma = v;
    }
}

fn set_w_ra(s: &mut SharedState, v: f64) {
    if let Some(
        ElementSpec::Fore { w_ra_hz, .. }
        | ElementSpec::Sore { w_ra_hz, .. }
        | ElementSpec::Sosre { w_ra_hz, .. }
        | ElementSpec::Fosre { w_ra_hz, .. },
    ) = s.design.element.as_mut()
    {
        *w_ra_hz = v;
    }
}

fn beta_of(s: &SharedState) -> Option<f64> {
    match s.design.element.as_ref()? {
        ElementSpec::Sore { beta, .. }
        | ElementSpec::Sosre { beta, .. }
        | ElementSpec::Fosre { beta, .. } => Some(*beta),
        _ => None,
    }
}

fn set_beta(s: &mut SharedState, v: f64) {
    if let Some(
        ElementSpec::Sore { beta, .. }
        | ElementSpec::Sosre { beta, .. }
        | ElementSpec::Fosre { beta, .. },
    ) = s.design.element.as_mut()
    {
        *beta = v;
    }
}

/// Step 4 of the guideline done: ω_rα solved (closed form of eq:w_lb) for ω_lb = `w_lb_hz`.
fn solve_w_ra(s: &mut SharedState, w_lb_hz: f64) {
    if let Some(ElementSpec::Fosre {
        w_ra_hz,
        lambda,
        w_l_hz,
        ..
    }) = s.design.element.as_mut()
    {
        let w =
            resetlab_core::psi::w_ra_for_w_lb(hz_to_rad_s(w_lb_hz), *lambda, hz_to_rad_s(*w_l_hz));
        if let Ok(w) = w {
            *w_ra_hz = rad_s_to_hz(w);
        }
    }
}

fn lambda_of(s: &SharedState) -> Option<f64> {
    match s.design.element.as_ref()? {
        ElementSpec::Fosre { lambda, .. } => Some(*lambda),
        _ => None,
    }
}

fn set_lambda(s: &mut SharedState, v: f64) {
    if let Some(ElementSpec::Fosre { lambda, .. }) = s.design.element.as_mut() {
        *lambda = v;
    }
}

fn tau_of(s: &SharedState) -> Option<f64> {
    Some(match s.sim.law {
        ResetLaw::Dwell { tau_s } => tau_s,
        // The literal law is the limit τ → 0: the slider starts at its left end.
        _ => 1e-4,
    })
}

const FREQ: Knob = Knob {
    label: "Lesson: input frequency f (Hz)",
    range: (0.05, 5.0),
    log: true,
    get: |s| Some(s.sim.freq_hz),
    set: |s, v| s.sim.freq_hz = v,
    tip: "The frequency of the sine e = sin(2πft) driving the element",
};

const GAMMA: Knob = Knob {
    label: "Lesson: γ",
    range: (-1.0, 1.0),
    log: false,
    get: gamma_of,
    set: set_gamma,
    tip: "γ: what is left of the resetting state after a reset (γ = 1: no reset, linear)",
};

const W_RA: Knob = Knob {
    label: "Lesson: ω_rα (Hz)",
    range: (0.3, 30.0),
    log: true,
    get: |s| c::w_ra_hz(&s.design),
    set: set_w_ra,
    tip: "ω_rα: the corner of the reset lag",
};

const LAMBDA: Knob = Knob {
    label: "Lesson: λ",
    range: (-0.99, -0.01),
    log: false,
    get: lambda_of,
    set: set_lambda,
    tip: "λ: the fractional order of (s/ω_l + 1)^λ",
};

const BETA: Knob = Knob {
    label: "Lesson: β",
    range: (0.0, 2.0),
    log: false,
    get: beta_of,
    set: set_beta,
    tip: "β: damping of the base-linear element; it does not move ω_lb",
};

const TAU: Knob = Knob {
    label: "Lesson: dwell time τ (s)",
    range: (1e-4, 0.2),
    log: true,
    get: tau_of,
    set: |s, v| s.sim.law = ResetLaw::Dwell { tau_s: v },
    tip: "Crossings within τ of the last reset are ignored (time regularisation)",
};

pub const LESSONS: [Lesson; 8] = [
    Lesson {
        title: "The Clegg integrator",
        text: "An integrator whose state is set to zero whenever its input e crosses zero (A = 0, B = C = 1, A_ρ = 0). \
A sine goes in; the output jumps back to 0 at every zero crossing, while the integrator (A_ρ = I) would give −cos ωt/ω. \
Its describing function is G₁ = (4/π − j)/ω: the gain is 1.619/ω and the phase is −38.1° at every frequency, 51.9° of phase lead over the integrator's −90°. \
Move the frequency until |G₁| = 1 and see that the phase does not move.",
        setup: |s| {
            load(s, "clegg");
            s.tab = Tab::Element;
            s.sim.freq_hz = 1.0;
        },
        knobs: &[FREQ],
        check: c::clegg_unit_gain,
        needs_time: false,
    },
    Lesson {
        title: "FORE and γ: partial reset",
        text: "A first-order reset element 1/(s/ω_rα + 1) whose state is multiplied by γ at each reset. \
γ = 1 is the linear low-pass (−45° at ω_rα); lowering γ makes the jumps larger and the phase lag smaller. \
Watch the output jump while you move γ, and bring the phase at ω_rα above −20°.",
        setup: |s| {
            load(s, "fore");
            if let Some(ElementSpec::Fore { gamma, .. }) = s.design.element.as_mut() {
                *gamma = 1.0;
            }
            s.tab = Tab::Element;
            s.sim.freq_hz = 10.0;
        },
        knobs: &[GAMMA],
        check: c::fore_lead,
        needs_time: false,
    },
    Lesson {
        title: "CgLp: phase lead without gain",
        text: "A CgLp is the reset lag followed by a linear lead D(s) with the same corner (ω_r = α ω_rα). \
The lead cancels the lag's gain, so the first harmonic has ≈ 0 dB over the band, but the reset removes part of the lag's phase: what is left is phase lead. \
With γ = 1 the pair is linear and gives almost nothing; lower γ until the CgLp leads by 40° at ω_c = 150 Hz (α is chosen for 0 dB at ω_c).",
        setup: |s| {
            load(s, "fore");
            if let Some(ElementSpec::Fore { gamma, .. }) = s.design.element.as_mut() {
                *gamma = 1.0;
            }
            s.tab = Tab::Bode;
            s.of = HosidfOf::Cglp;
        },
        knobs: &[GAMMA],
        check: c::cglp_lead,
        needs_time: false,
    },
    Lesson {
        title: "Higher harmonics and the −40 dB rule",
        text: "The jumps are not free: a sine in gives odd harmonics 3ω, 5ω, … out. \
The view shows |L_n|/|L₁| of the open loop; a rule of thumb says the harmonics do little harm when they stay about 40 dB under the first. \
More lead (γ → −1) means larger harmonics. Raise γ until |L₃|/|L₁| ≤ −40 dB at 10 Hz, and note the lead you give up.",
        setup: |s| {
            load(s, "fore");
            if let Some(ElementSpec::Fore { gamma, .. }) = s.design.element.as_mut() {
                *gamma = 0.0;
            }
            s.tab = Tab::Normalised;
        },
        knobs: &[GAMMA],
        check: c::minus_40_db,
        needs_time: false,
    },
    Lesson {
        title: "ψ(ω) and ω_lb: where the reset does nothing",
        text: "ψ(ω) = ∠X₂(jω)/E(jω) is the phase between the resetting state and the input without reset. \
Where ψ = 0 the state crosses zero together with e, so the reset finds it at zero and does nothing: the harmonics vanish there (ω_lb). \
For a SOSRE, X₂/E = s/(s² + 2βω_rα s + ω_rα²), so ω_lb = ω_rα. Move ω_rα until ω_lb = 4 Hz.",
        setup: |s| {
            load(s, "set1-sosre");
            s.tab = Tab::Psi;
        },
        knobs: &[W_RA],
        check: c::sosre_w_lb,
        needs_time: false,
    },
    Lesson {
        title: "FOSRE: λ and ω_l move ω_lb",
        text: "The FOSRE puts a fractional operator in the loop of the resetting state: X₂/E = 1/(s + 2βω_rα + ω_rα² (s/ω_l + 1)^λ). \
Now ω_lb depends on ω_rα, λ and ω_l (β drops out), and ψ stays closer to 0 below ω_lb. \
The paper's Table 1 prints parameters that give ω_lb ≈ 7.6 Hz although its text says 2 Hz: move ω_rα (or λ) until ω_lb = 2 Hz.",
        setup: |s| {
            load(s, "set1-fosre");
            s.tab = Tab::Psi;
        },
        knobs: &[W_RA, LAMBDA],
        check: c::fosre_w_lb,
        needs_time: false,
    },
    Lesson {
        title: "The closed loop: chattering and a dwell time",
        text: "In the loop, e is the tracking error of a lightly damped stage. With the literal law (reset at every zero crossing) the loop chatters: hundreds of resets per period at 2 Hz, and the error is larger than the paper's table says. \
The paper's numbers (Results tab, “Set 1”) are close to the ideal orbit with two resets per period. \
A dwell time τ ignores crossings within τ of the last reset: raise τ until only two resets per period are left.",
        setup: |s| {
            load(s, "set1-fosre");
            s.tab = Tab::Time;
            s.sim.freq_hz = 2.0;
            s.sim.law = ResetLaw::Exact;
        },
        knobs: &[TAU],
        check: c::two_resets,
        needs_time: true,
    },
    Lesson {
        title: "The tuning guideline",
        text: "Sec. 5 of the paper: 1. choose ω_lb (a working frequency, here 2 Hz); 2. λ = −0.1; 3. β = 1; 4. move ω_l and ω_rα so that |ψ| is small below ω_lb with ψ(ω_lb) = 0 (done here: ω_rα solved for ω_lb = 2 Hz); \
5. is ψ(ω_c) < −85°? If not, lower β by 0.1 (β does not move ω_lb); 7. choose γ in [−1, 1) for the phase margin. \
Here ψ(ω_c) ≈ −84.5°: lower β until ψ(ω_c) < −85°. The Tune tab runs the whole guideline for you.",
        setup: |s| {
            load(s, "fig-fosre");
            solve_w_ra(s, 2.0);
            s.tab = Tab::Psi;
        },
        knobs: &[BETA],
        check: c::guideline,
        needs_time: false,
    },
];
