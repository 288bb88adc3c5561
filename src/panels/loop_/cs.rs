//! The C_s designer in the trigger's editor: the toolbox's problem (the phase of C_s as high as
//! possible at a chosen frequency, with its peak there, a given high-frequency gain k_∞ and the
//! coefficient conditions that keep the element's first harmonic), solved by the core
//! (`design::design_cs`, a job) and set as the loop's C_s in one click.

use resetlab_core::design::{BuiltDesign, CsDesignSpec};
use resetlab_core::units::{hz_to_rad_s, rad_s_to_hz};

use crate::action::Action;

/// What the designer's job did last, and whether it runs.
#[derive(Clone, Copy)]
pub struct CsInfo<'a> {
    pub status: Option<&'a Result<String, String>>,
    pub running: bool,
}

/// The form's values between frames (not part of the design).
#[derive(Clone)]
struct Form {
    order: usize,
    corner_hz: Option<f64>,
    peak_hz: Option<f64>,
    k_inf: f64,
    cap_deg: Option<f64>,
}

impl Default for Form {
    fn default() -> Self {
        Self {
            order: 2,
            corner_hz: None,
            peak_hz: None,
            k_inf: 0.3,
            cap_deg: None,
        }
    }
}

/// The highest order offered: in the browser a design runs in one frame's piece, and orders 3
/// and 4 take seconds (a grid search), so only order 2 (milliseconds) is offered there.
const MAX_ORDER: usize = if cfg!(target_arch = "wasm32") { 2 } else { 4 };

/// The element's corner ω_r when it has one state (A = −ω_r), in Hz.
fn element_corner_hz(built: Option<&BuiltDesign>) -> Option<f64> {
    let el = built?.element.as_ref()?;
    (el.order() == 1)
        .then(|| -el.sys.a[(0, 0)])
        .filter(|w| *w > 0.0)
        .map(rad_s_to_hz)
}

pub fn show(
    ui: &mut egui::Ui,
    built: Option<&BuiltDesign>,
    info: CsInfo<'_>,
    actions: &mut Vec<Action>,
) {
    egui::CollapsingHeader::new("Design C_s for maximum phase (the toolbox's problem)")
        .default_open(false)
        .show(ui, |ui| form(ui, built, info, actions));
}

fn form(
    ui: &mut egui::Ui,
    built: Option<&BuiltDesign>,
    info: CsInfo<'_>,
    actions: &mut Vec<Action>,
) {
    let id = egui::Id::unique("cs-designer-form");
    let mut f: Form = ui.ctx().data(|d| d.get_temp(id)).unwrap_or_default();
    let corner = f.corner_hz.or(element_corner_hz(built)).unwrap_or(10.0);
    let peak = f
        .peak_hz
        .or(built.map(|b| rad_s_to_hz(b.w_c)).filter(|w| w.is_finite()))
        .unwrap_or(3.0 * corner);
    ui.label(
        "C_s = A(x)/B(x), x = s/ω_r: its phase at the chosen frequency as high as possible, with its \
phase peak there, C_s(∞) = k_∞, and the conditions on A(x)B(−x) that keep the first-order element's \
first harmonic (docs/conventions.md, \"The C_s designer\"). An infeasible problem says so.",
    );
    let (mut c, mut p) = (corner, peak);
    egui::Grid::new("cs-designer").show(ui, |ui| {
        ui.label("order p");
        ui.add(egui::Slider::new(&mut f.order, 1..=MAX_ORDER).text("p"));
        ui.end_row();
        let l = ui.label("element corner ω_r (Hz)");
        ui.add(egui::DragValue::new(&mut c).speed(0.1).range(1e-3..=1e6))
            .labelled_by(l.id);
        ui.end_row();
        let l = ui.label("phase peak at (Hz)");
        ui.add(egui::DragValue::new(&mut p).speed(0.1).range(1e-3..=1e6))
            .labelled_by(l.id);
        ui.end_row();
        let l = ui.label("k_∞ = C_s(∞)");
        ui.add(
            egui::DragValue::new(&mut f.k_inf)
                .speed(0.01)
                .range(1e-3..=1e3),
        )
        .labelled_by(l.id);
        ui.end_row();
        let l = ui.label("phase cap (°)");
        let mut capped = f.cap_deg.is_some();
        ui.horizontal(|ui| {
            ui.checkbox(&mut capped, "cap");
            let mut v = f.cap_deg.unwrap_or(40.0);
            if capped {
                ui.add(egui::DragValue::new(&mut v).speed(0.5).range(0.1..=89.0))
                    .labelled_by(l.id);
            }
            f.cap_deg = capped.then_some(v);
        });
        ui.end_row();
    });
    if c != corner {
        f.corner_hz = Some(c);
    }
    if p != peak {
        f.peak_hz = Some(p);
    }
    if MAX_ORDER < 4 {
        ui.weak("Orders 3 and 4 take seconds: in the desktop app or `resetlab design-cs`.");
    }
    ui.horizontal(|ui| {
        let go = ui
            .add_enabled(!info.running, egui::Button::new("Design and use as C_s"))
            .clicked();
        if go {
            actions.push(Action::DesignCs(CsDesignSpec {
                order: f.order,
                w_r: hz_to_rad_s(c),
                w_pk: hz_to_rad_s(p),
                k_inf: f.k_inf,
                phase_cap: f.cap_deg.map(f64::to_radians),
            }));
        }
        if info.running {
            ui.spinner();
        }
    });
    match info.status {
        Some(Ok(msg)) => {
            ui.label(msg);
        }
        Some(Err(e)) => {
            ui.colored_label(egui::Color32::from_rgb(220, 120, 60), e);
        }
        None => {}
    }
    ui.ctx().data_mut(|d| d.insert_temp(id, f));
}
