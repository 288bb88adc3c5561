//! The app under ≥ 1000 random actions (presets, slider values including extreme ones, pastes of
//! mutated design JSON and links, tabs, parts): no panic, no NaN curve, and a refused input
//! leaves the design as it was. Seeded, so a failure replays.

use egui_kittest::Harness;
use resetlab::app::ResetLabApp;
use resetlab::state::Tab;
use resetlab_core::design::{ElementSpec, HosidfOf};

/// xorshift64*: small, seeded, enough for choosing actions.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// A value from the usual range, or now and then an extreme one.
    fn value(&mut self, lo: f64, hi: f64) -> f64 {
        const EXTREME: [f64; 8] = [0.0, -1.0, 1e-80, 1e80, 1e300, -1e300, 1e-300, 7.5];
        if self.below(8) == 0 {
            EXTREME[self.below(EXTREME.len())]
        } else {
            lo + (hi - lo) * self.unit()
        }
    }
}

const TABS: [Tab; 5] = [
    Tab::Psi,
    Tab::Bode,
    Tab::Normalised,
    Tab::Results,
    Tab::Time,
];

/// Damage text: cut it, flip a character, or change a digit.
fn mutate(rng: &mut Rng, text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    if chars.is_empty() {
        return String::new();
    }
    let i = rng.below(chars.len());
    let mut out = chars.clone();
    match rng.below(4) {
        0 => out.truncate(i),
        1 => out[i] = ['{', '"', '9', 'e', '-', ',', 'x'][rng.below(7)],
        2 => {
            out.insert(i, '9');
            out.insert(i, 'e');
        }
        _ => {
            out.remove(i);
        }
    }
    out.into_iter().collect()
}

fn check(h: &mut Harness<'static, ResetLabApp>, step: usize, what: &str) {
    let app = h.state_mut();
    if let Ok(a) = app.analysis() {
        assert!(a.all_finite(), "step {step} ({what}): a NaN curve");
    }
    if let Some(Ok(t)) = app.store.time() {
        let c = &t.closed;
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        assert!(
            finite(&c.signals.e)
                && finite(&c.signals.u)
                && finite(&c.signals.y)
                && finite(&t.step.signals.y),
            "step {step} ({what}): a NaN time curve"
        );
        if c.stopped.is_some() {
            assert!(
                c.steady_state.is_none(),
                "step {step}: stopped with metrics"
            );
        }
    }
}

#[test]
fn a_thousand_random_actions_no_panic_no_nan() {
    let mut rng = Rng(0x5EED_1234_ABCD_0011);
    let mut app = ResetLabApp::default();
    app.state.shared.sim.periods = 2.0;
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 900.0))
        .build_ui_state(|ui, app: &mut ResetLabApp| app.show(ui), app);
    h.run();
    let presets = resetlab_core::presets::PRESETS;
    let (mut refused, mut loaded) = (0, 0);
    for step in 0..1000 {
        let what;
        match rng.below(7) {
            0 => {
                let (name, _) = presets[rng.below(presets.len())];
                h.state_mut().load_preset(name);
                h.state_mut().state.shared.sim.periods = 2.0;
                what = "preset";
            }
            1 => {
                let tab = TABS[rng.below(TABS.len())];
                // The time views simulate in the frame here: visit them less often.
                if tab != Tab::Time || rng.below(4) == 0 {
                    h.state_mut().state.shared.tab = tab;
                }
                what = "tab";
            }
            2 => {
                let of = [HosidfOf::Element, HosidfOf::Cglp, HosidfOf::OpenLoop][rng.below(3)];
                let s = &mut h.state_mut().state.shared;
                if rng.below(2) == 0 {
                    s.of = of;
                } else {
                    s.norm_of = of;
                }
                what = "part";
            }
            3 => {
                // A slider edit (as the side panel makes it), sometimes extreme.
                let app = h.state_mut();
                let d = &mut app.state.shared.design;
                match &mut d.element {
                    Some(ElementSpec::Fosre {
                        lambda,
                        w_l_hz,
                        gamma,
                        ..
                    }) => match rng.below(3) {
                        0 => *lambda = rng.value(-0.99, 0.0),
                        1 => *w_l_hz = rng.value(0.001, 100.0),
                        _ => *gamma = rng.value(-1.0, 1.0),
                    },
                    Some(ElementSpec::Sosre { w_ra_hz, beta, .. }) => match rng.below(2) {
                        0 => *w_ra_hz = rng.value(0.01, 1000.0),
                        _ => *beta = rng.value(0.0, 2.0),
                    },
                    _ => d.controller.w_c_hz = rng.value(1.0, 1e4),
                }
                what = "slider";
            }
            4 | 5 => {
                // A pasted design JSON or link, damaged: a message and the design unchanged,
                // or (if the damage left a valid input) loaded.
                let app = h.state_mut();
                let text = if rng.below(2) == 0 {
                    serde_json::to_string(&app.state.shared.design).unwrap_or_default()
                } else {
                    let mut s = app.state.shared.clone();
                    s.sim.freq_hz = rng.value(0.05, 200.0);
                    format!("http://h/#{}", resetlab::share::encode(&s))
                };
                let text = if rng.below(5) == 0 {
                    text
                } else {
                    mutate(&mut rng, &text)
                };
                let before = app.state.shared.clone();
                if app.load_text("pasted text", &text) {
                    loaded += 1;
                } else {
                    refused += 1;
                    assert_eq!(
                        app.state.shared, before,
                        "step {step}: a refused paste changed the state"
                    );
                    assert!(app.notice.as_deref().unwrap_or("").starts_with("Error"));
                }
                what = "paste";
            }
            _ => {
                let app = h.state_mut();
                let s = &mut app.state.shared.sim;
                s.freq_hz = rng.value(0.05, 200.0).clamp(0.05, 200.0);
                s.amplitude = rng.value(0.01, 10.0).clamp(0.01, 10.0);
                what = "settings";
            }
        }
        h.run();
        check(&mut h, step, what);
    }
    assert!(
        refused > 50 && loaded > 20,
        "refused {refused}, loaded {loaded}"
    );
}
